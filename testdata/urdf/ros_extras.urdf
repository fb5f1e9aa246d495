<?xml version="1.0"?>
<robot name="extras_arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1.0"/></material>
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.8" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="4.0"/>
      <inertia ixx="0.0044" ixy="0" ixz="0" iyy="0.0044" iyz="0" izz="0.0072"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://extras_description/meshes/visual/base.dae"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://extras_description/meshes/collision/base.stl" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <visual><geometry><cylinder radius="0.06" length="0.3"/></geometry></visual>
    <collision><geometry><box size="0.1 0.1 0.3"/></geometry></collision>
  </link>
  <link name="link2"><visual><geometry><sphere radius="0.05"/></geometry></visual></link>
  <link name="ee_link"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" velocity="2.1750" effort="87"/>
    <dynamics damping="0.5" friction="0.1"/>
    <safety_controller k_position="100" k_velocity="40" soft_lower_limit="-6.2" soft_upper_limit="6.2"/>
    <calibration rising="0.0"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.3" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.76" upper="1.76" velocity="2.1750" effort="87"/>
  </joint>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee_link"/>
    <origin xyz="0.25 0 0" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <transmission name="joint1_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1"><hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface></joint>
    <actuator name="joint1_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="link1"><material>Gazebo/Grey</material><selfCollide>false</selfCollide></gazebo>
  <gazebo>
    <plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so">
      <robotNamespace>/extras_arm</robotNamespace>
      <ros><remapping>joint_states:=state</remapping></ros>
    </plugin>
  </gazebo>
  <ros2_control name="extras_system" type="system">
    <hardware><plugin>mock_components/GenericSystem</plugin></hardware>
    <joint name="joint1"><command_interface name="position"/><state_interface name="position"/></joint>
  </ros2_control>
</robot>
