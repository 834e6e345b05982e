<?xml version="1.0"?>
<!-- joint-quat-ignored: a joint's quat_xyzw (URDF 1.1) in a file that declares no version: ignored -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <origin quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/> <!-- HERE -->
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
