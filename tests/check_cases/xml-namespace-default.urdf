<?xml version="1.0"?>
<!-- xml-namespace-default: a default namespace on <robot> (urdfdom reads it as plain URDF) -->
<robot xmlns="http://example.com/urdf" name="r"> <!-- HERE -->
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
