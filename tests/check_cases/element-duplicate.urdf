<?xml version="1.0"?>
<!-- element-duplicate: a second <limit> in a joint (the poses do not depend on it) -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/> <!-- HERE -->
  </joint>
</robot>
