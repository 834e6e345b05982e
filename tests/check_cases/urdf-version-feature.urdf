<?xml version="1.0"?>
<!-- urdf-version-feature: quat_xyzw (URDF 1.1) on a visual's origin in a file that declares no version -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <visual>
      <origin quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/> <!-- HERE -->
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </visual>
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
