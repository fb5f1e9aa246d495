<?xml version="1.0"?>
<robot name="mimic_gripper">
  <link name="base_link"/>
  <link name="arm"/>
  <link name="hand"/>
  <link name="left_finger"/>
  <link name="right_finger"/>
  <joint name="arm_joint" type="revolute">
    <parent link="base_link"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" velocity="2.6" effort="12"/>
  </joint>
  <joint name="hand_joint" type="fixed">
    <parent link="arm"/>
    <child link="hand"/>
    <origin xyz="0 0 0.4" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="hand"/>
    <child link="left_finger"/>
    <origin xyz="0 0 0.0584"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
  </joint>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="hand"/>
    <child link="right_finger"/>
    <origin xyz="0 0 0.0584"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
    <mimic joint="left_finger_joint" multiplier="1" offset="0"/>
  </joint>
</robot>
