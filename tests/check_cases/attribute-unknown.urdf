<?xml version="1.0"?>
<!-- attribute-unknown: rpY, a misspelt rpy on a visual's origin (the poses do not depend on it) -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <visual>
      <origin xyz="0 0 0.1" rpY="0 0 1.57"/> <!-- HERE -->
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </visual>
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
