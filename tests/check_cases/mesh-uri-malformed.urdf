<?xml version="1.0"?>
<!-- mesh-uri-malformed: file://meshes/tri.stl, a relative path written as a URI (its host is "meshes") -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <visual>
      <geometry>
        <mesh filename="file://meshes/tri.stl"/> <!-- HERE -->
      </geometry>
    </visual>
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
