<?xml version="1.0"?>
<!-- Two robots in one file with no joint between them (a common mistake when composing). -->
<robot name="two_roots">
  <link name="arm_base"/>
  <link name="arm_tip"/>
  <link name="table"/>
  <joint name="arm_joint" type="revolute">
    <parent link="arm_base"/>
    <child link="arm_tip"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
