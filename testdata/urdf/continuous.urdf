<?xml version="1.0"?>
<robot name="continuous_wrist">
  <link name="base_link"/>
  <link name="turntable"/>
  <link name="flange"/>
  <link name="spinner"/>
  <link name="wheel"/>
  <joint name="base_turn" type="continuous">
    <parent link="base_link"/>
    <child link="turntable"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="wrist_turn" type="continuous">
    <parent link="turntable"/>
    <child link="flange"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="6.5"/>
  </joint>
  <joint name="spinner_turn" type="continuous">
    <parent link="flange"/>
    <child link="spinner"/>
    <origin xyz="0.1 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0" velocity="0"/>
  </joint>
  <joint name="wheel_turn" type="continuous">
    <parent link="turntable"/>
    <child link="wheel"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
