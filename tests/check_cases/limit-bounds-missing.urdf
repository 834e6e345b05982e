<?xml version="1.0"?>
<!-- limit-bounds-missing: a revolute limit without lower and upper -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit effort="1" velocity="1"/> <!-- HERE -->
  </joint>
</robot>
