<?xml version="1.0"?>
<!-- element-unknown: <visaul>, a misspelt <visual> in a link -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <visaul><geometry><box size="0.1 0.1 0.1"/></geometry></visaul> <!-- HERE -->
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
