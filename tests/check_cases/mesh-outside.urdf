<?xml version="1.0"?>
<!-- mesh-outside: an absolute path out of the robot's tree; refused whether or not it exists -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <visual>
      <geometry>
        <mesh filename="/etc/passwd"/> <!-- HERE -->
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
