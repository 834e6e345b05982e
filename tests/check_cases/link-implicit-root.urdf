<?xml version="1.0"?>
<!-- link-implicit-root: the root 'world' is used as a parent but never defined (Drake's convention) -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="fixed"> <!-- HERE -->
    <parent link="world"/>
    <child link="a"/>
  </joint>
  <joint name="k" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
