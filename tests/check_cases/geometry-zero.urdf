<?xml version="1.0"?>
<!-- geometry-zero: a box of zero width (a placeholder) -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <visual>
      <geometry>
        <box size="0 0.1 0.1"/> <!-- HERE -->
      </geometry>
    </visual>
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
