<?xml version="1.0"?>
<!-- tests/lsp: a child link misspelt by one letter; kinfk lsp offers the close match -->
<robot name="r">
  <link name="base"/>
  <link name="upper_arm"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="uper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
