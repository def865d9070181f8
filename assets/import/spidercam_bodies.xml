<?xml version="1.0" encoding="utf-8"?>
<!-- The platform of spidercam_cables.xml in CASPR's bodies-file format. -->
<!DOCTYPE bodies_system SYSTEM "../../../templates/bodies.dtd">
<bodies_system>
  <links display_range="-30 30 -30 30 0 16">
    <link_rigid num="1" name="camera platform">
      <joint type="TRANSLATIONAL_XYZ" />
      <physical>
        <mass>26.5</mass>
        <com_location>0 0 0</com_location>
        <end_location>0 0 0</end_location>
        <inertia ref="com">
          <Ixx>1.0</Ixx><Iyy>1.0</Iyy><Izz>1.0</Izz><Ixy>0.0</Ixy><Ixz>0.0</Ixz><Iyz>0.0</Iyz>
        </inertia>
      </physical>
      <parent><num>0</num><location>0 0 0</location></parent>
    </link_rigid>
  </links>
</bodies_system>
