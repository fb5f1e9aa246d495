<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:property name="reach" value="0.6"/>
  <link name="$(arg prefix)base_link"/>
  <link name="$(arg prefix)tool0"/>
  <joint name="$(arg prefix)j1" type="revolute">
    <parent link="$(arg prefix)base_link"/>
    <child link="$(arg prefix)tool0"/>
    <origin xyz="0 0 ${reach}"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-pi}" upper="${pi}" velocity="1" effort="1"/>
  </joint>
</robot>
