<?xml version="1.0"?>
<robot name="bom_crlf">
  <link name="base"/>
  <link name="hand"/>
  <joint name="j" type="revolute">
    <parent link="base"/>
    <child link="hand"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
