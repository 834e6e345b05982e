<?xml version="1.0"?>
<!-- origin-rpy-and-quat: rpy and quat_xyzw in one origin -->
<robot name="r" version="1.1">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <origin rpy="0 0 1.5707963267948966" quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/> <!-- HERE -->
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
