<?xml version="1.0"?>
<!-- tests/lsp: hover and go to definition. Poses at q = 0 by hand: l1 at (0 0 1) turned 90 deg
     about z; l2 one metre along l1's x, which is the root's y: (0 1 1); l3 mimics j1 (2 q + 0.5),
     so at q = 0 it turns 0.5 rad more about z: yaw 1.5708 + 0.5 = 2.0708. -->
<robot name="chain">
  <material name="red">
    <color rgba="1 0 0 1"/>
  </material>
  <link name="base"/>
  <link name="l1">
    <visual>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="red"/>
    </visual>
  </link>
  <link name="l2"/>
  <link name="l3"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="1 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="5" velocity="2"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="5" velocity="2"/>
    <mimic joint="j1" multiplier="2" offset="0.5"/>
  </joint>
</robot>
