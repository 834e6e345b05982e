<?xml version="1.0"?>
<!-- suppression-invalid: a kinfk comment naming a rule that does not exist (axis-not-unt) -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <!-- kinfk: ignore[axis-not-unt] --> <!-- HERE -->
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
