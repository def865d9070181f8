<?xml version="1.0" encoding="utf-8"?>
<!-- A Table 1 rig in CASPR's cable-file format (point-mass platform: every
     cable meets the platform at its origin). Import with
     cablespace import assets/import/spidercam_cables.xml -->
<!DOCTYPE cables SYSTEM "../../../templates/cables.dtd">
<cables default_cable_set="stadium">
  <cable_set id="stadium">
    <cable_ideal name="cable 1" attachment_reference="com">
      <properties>
        <force_min>10</force_min>
        <force_max>980</force_max>
      </properties>
      <attachments>
        <attachment><link>0</link><location>25.0 25.0 15.0</location></attachment>
        <attachment><link>1</link><location>0.0 0.0 0.0</location></attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 2" attachment_reference="com">
      <properties>
        <force_min>10</force_min>
        <force_max>980</force_max>
      </properties>
      <attachments>
        <attachment><link>0</link><location>-25.0 25.0 15.0</location></attachment>
        <attachment><link>1</link><location>0.0 0.0 0.0</location></attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 3" attachment_reference="com">
      <properties>
        <force_min>10</force_min>
        <force_max>980</force_max>
      </properties>
      <attachments>
        <attachment><link>0</link><location>-25.0 -25.0 15.0</location></attachment>
        <attachment><link>1</link><location>0.0 0.0 0.0</location></attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 4" attachment_reference="com">
      <properties>
        <force_min>10</force_min>
        <force_max>980</force_max>
      </properties>
      <attachments>
        <attachment><link>0</link><location>25.0 -25.0 15.0</location></attachment>
        <attachment><link>1</link><location>0.0 0.0 0.0</location></attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
</cables>
