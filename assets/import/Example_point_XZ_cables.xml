<?xml version="1.0" encoding="utf-8"?>
<!-- CASPR's point-mass example, verbatim from darwinlau/CASPR,
     data/model_config/models/examples/Example_point_XZ/Example_point_XZ_cables.xml
     (as of commit a6971eeb) but for this comment and default_cable_set, which
     there is "3_cables": the platform is a point in the XZ plane (every cable
     meets it at the origin of link 1). Its "4_cables" set reads as a
     four-cable rig, which cablespace refuses: the pulleys lie in the
     vertical plane y = 0, so no spatial pose holds the platform's weight. The DOCTYPE names CASPR's DTD by
     a relative path that does not exist here; importing never reads it. -->
<!DOCTYPE cables SYSTEM "../../../templates/cables.dtd">
<cables default_cable_set="4_cables">
  <cable_set id="3_cables">
    <cable_ideal name="cable 1" attachment_reference="com">
      <properties>
        <force_min>0.001</force_min>
        <force_max>100</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>0.0 0.0 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0 0 0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 2" attachment_reference="com">
      <properties>
        <force_min>0.001</force_min>
        <force_max>100</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>1.0 0.0 2.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0 0 0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 3" attachment_reference="com">
      <properties>
        <force_min>0.001</force_min>
        <force_max>100</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>2.0 0.0 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0 0 0</location>
        </attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
  <cable_set id="4_cables">
    <cable_ideal name="cable 1" attachment_reference="com">
      <properties>
        <force_min>5.0</force_min>
        <force_max>50</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>0.5 0.0 0.5</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0 0 0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 2" attachment_reference="com">
      <properties>
        <force_min>5.0</force_min>
        <force_max>50</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>-0.5 0.0 0.5</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0 0 0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 3" attachment_reference="com">
      <properties>
        <force_min>5.0</force_min>
        <force_max>50</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>-0.5 0.0 -0.5</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0 0 0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 4" attachment_reference="com">
      <properties>
        <force_min>5.0</force_min>
        <force_max>50</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>0.5 0.0 -0.5</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0 0 0</location>
        </attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
</cables>
