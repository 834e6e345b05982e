<?xml version="1.0"?>
<!-- robot-version: a URDF version urdfdom does not read -->
<robot name="r" version="2.0"> <!-- HERE -->
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
