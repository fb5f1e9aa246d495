<?xml version="1.0"?>
<!-- URDF 1.2: omitted velocity and effort limits mean "no limit"; quaternion origins (1.1). -->
<robot name="v12" version="1.2">
  <link name="base"/>
  <link name="upper"/>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.4" quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="tip"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="3"/>
  </joint>
</robot>
