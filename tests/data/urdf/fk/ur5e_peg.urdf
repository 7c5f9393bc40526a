<?xml version="1.0"?>
<!-- robots/ur5e_peg/ur5e_peg.urdf, visual, collision, gazebo and transmission elements removed by make_fixtures.py -->
<robot name="ur5e_peg">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0" />
      <mass value="4" />
      <inertia ixx="0.00895833" ixy="0" ixz="0" iyy="0.00895833" iyz="0" izz="0.01125" />
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link" />
    <child link="shoulder_link" />
    <origin xyz="0 0 0.1625" rpy="0 0 3.141592653589793" />
    <axis xyz="0 0 1" />
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793" />
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 -0.02561" rpy="0 0 0" />
      <mass value="3.761" />
      <inertia ixx="0.00868164" ixy="0" ixz="0" iyy="0.00868164" iyz="0" izz="0.0067698" />
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link" />
    <child link="upper_arm_link" />
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793" />
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0" />
      <mass value="8.058" />
      <inertia ixx="0.0100725" ixy="0" ixz="0" iyy="0.126326" iyz="0" izz="0.126326" />
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link" />
    <child link="forearm_link" />
    <origin xyz="-0.425 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793" />
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2422 0 0.0265" rpy="0 0 0" />
      <mass value="2.846" />
      <inertia ixx="0.0022768" ixy="0" ixz="0" iyy="0.0376196" iyz="0" izz="0.0376196" />
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link" />
    <child link="wrist_1_link" />
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793" />
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 -0.0018" rpy="0 0 0" />
      <mass value="1.37" />
      <inertia ixx="0.00161831" ixy="0" ixz="0" iyy="0.00161831" iyz="0" izz="0.00138713" />
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link" />
    <child link="wrist_2_link" />
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793" />
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 -0.0018" rpy="0 0 0" />
      <mass value="1.3" />
      <inertia ixx="0.00153562" ixy="0" ixz="0" iyy="0.00153562" iyz="0" izz="0.00131625" />
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link" />
    <child link="wrist_3_link" />
    <origin xyz="0 0.0996 0" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793" />
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0" />
      <mass value="0.365" />
      <inertia ixx="0.000194667" ixy="0" ixz="0" iyy="0.000194667" iyz="0" izz="0.000292" />
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link" />
    <child link="flange" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="flange" />
  <joint name="ft_sensor_mount_joint" type="fixed">
    <parent link="flange" />
    <child link="ft_sensor_body" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="ft_sensor_body">
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0" />
      <mass value="0.3" />
      <inertia ixx="0.0001417" ixy="0" ixz="0" iyy="0.0001417" iyz="0" izz="0.00025215" />
    </inertial>
  </link>
  <joint name="ft_sensor_joint" type="fixed">
    <parent link="ft_sensor_body" />
    <child link="ft_sensor" />
    <origin xyz="0 0 0.025" rpy="0 0 0" />
  </joint>
  <link name="ft_sensor" />
  <joint name="peg_mount_joint" type="fixed">
    <parent link="ft_sensor" />
    <child link="peg" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="peg">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0" />
      <mass value="0.25" />
      <inertia ixx="0.00032" ixy="0" ixz="0" iyy="0.00032" iyz="0" izz="0.0000219" />
    </inertial>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="peg" />
    <child link="tcp" />
    <origin xyz="0 0 0.12" rpy="0 0 0" />
  </joint>
  <link name="tcp" />
</robot>
