<?xml version="0.0" ?> <!-- HERE -->
<!-- xml-declaration: the XML declaration says version 0.0 (a simulator's bundled robots start so) -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
