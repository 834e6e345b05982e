<?xml version="1.0"?>
<!-- quat-not-unit: a quaternion of length 2 -->
<robot name="r" version="1.1">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <origin quat_xyzw="0 0 0 2"/> <!-- HERE -->
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
