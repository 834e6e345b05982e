<?xml version="1.0"?>
<!-- mimic-portability: 'j' follows 'k', but pinocchio visits 'j' first (siblings by name) and refuses the file -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <link name="c"/>
  <joint name="k" type="revolute">
    <parent link="a"/>
    <child link="c"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="k" multiplier="2"/> <!-- HERE -->
  </joint>
</robot>
