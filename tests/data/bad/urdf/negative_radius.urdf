<?xml version="1.0"?>
<!-- arm: a cylinder of negative radius (found by the urdf_load fuzz target) -->
<robot name="bad">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.05 0.05 0.2"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><cylinder radius="-.075" length="0.2"/></geometry></collision>
  </link>
  <joint name="ft_joint" type="fixed"><parent link="arm"/><child link="ft"/><origin xyz="0 0 0.2"/></joint>
  <link name="ft"/>
  <joint name="tip_joint" type="fixed"><parent link="ft"/><child link="tip"/><origin xyz="0 0 0.2"/></joint>
  <link name="tip"/>
</robot>
