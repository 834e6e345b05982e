<?xml version="1.0"?>
<!-- joint-element-unknown: <orign>, a misspelt <origin> -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <orign xyz="0 0 0.1"/> <!-- HERE -->
  </joint>
</robot>
