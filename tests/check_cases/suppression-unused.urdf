<?xml version="1.0"?>
<!-- suppression-unused: a kinfk comment silencing a finding that is not there (the axis is a unit vector) -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <!-- kinfk: ignore[axis-not-unit] --> <!-- HERE -->
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
