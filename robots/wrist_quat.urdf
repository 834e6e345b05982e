<?xml version="1.0"?>
<!-- wrist_quat: a small URDF 1.2 arm whose joint origins are written as quaternions (quat_xyzw, URDF 1.1)
     and whose limits carry URDF 1.2's acceleration, deceleration and jerk; a capsule upper arm.
     kinfk example, our own round numbers. Poses are tested against pinocchio (urdfdom 6). -->
<robot name="wrist_quat" version="1.2">
  <link name="base"/>
  <link name="upper_arm">
    <visual>
      <origin xyz="0 0 0.15" quat_xyzw="0 0 0 1"/>
      <geometry>
        <capsule radius="0.04" length="0.3"/>
      </geometry>
    </visual>
  </link>
  <link name="forearm"/>
  <link name="slider"/>
  <link name="tool"/>
  <!-- 30 degrees about x, then the shoulder turns about its z -->
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.1" quat_xyzw="0.25881904510252074 0.0 0.0 0.9659258262890683"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="2" acceleration="8" deceleration="10" jerk="100"/>
  </joint>
  <!-- 120 degrees about the diagonal (1 1 1): the axes cycle x -> y -> z -->
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.3" quat_xyzw="0.5 0.5 0.5 0.5000000000000001"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="20" velocity="2" acceleration="6"/>
  </joint>
  <!-- a slide along an oblique axis, after -45 degrees about y -->
  <joint name="slide" type="prismatic">
    <parent link="forearm"/>
    <child link="slider"/>
    <origin xyz="0.25 0 0" quat_xyzw="-0.0 -0.3826834323650898 -0.0 0.9238795325112867"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="0" upper="0.1" effort="10" velocity="0.2"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="slider"/>
    <child link="tool"/>
    <origin xyz="0.05 0.02 0" quat_xyzw="0.12557789435649172 -0.18836684153473757 0.5651005246042128 0.7933533402912352"/>
  </joint>
</robot>
