<?xml version="1.0"?>
<!-- mass-zero-visual: a zero mass on a link that is shown but collides with nothing (a marker) -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <inertial>
      <mass value="0"/> <!-- HERE -->
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
    <visual>
      <geometry>
        <sphere radius="0.1"/>
      </geometry>
    </visual>
  </link>
  <joint name="j" type="fixed">
    <parent link="a"/>
    <child link="b"/>
  </joint>
</robot>
