<?xml version="1.0"?>
<!-- UR5e arm with a wrist F/T sensor and a rigid peg in a holder (a peg-in-hole tool).
     Kinematics, joint limits and masses: see README.md beside this file. -->
<robot name="ur5e_peg">
  <!-- Base: mass from UR's ROS description; a cylinder standing on the mounting plane z = 0. -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00895833" ixy="0" ixz="0" iyy="0.00895833" iyz="0" izz="0.01125"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 -0.02561" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.00868164" ixy="0" ixz="0" iyy="0.00868164" iyz="0" izz="0.0067698"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0100725" ixy="0" ixz="0" iyy="0.126326" iyz="0" izz="0.126326"/>
    </inertial>
    <collision>
      <origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.425 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2422 0 0.0265" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.0022768" ixy="0" ixz="0" iyy="0.0376196" iyz="0" izz="0.0376196"/>
    </inertial>
    <collision>
      <origin xyz="-0.196 0 0.007" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00161831" ixy="0" ixz="0" iyy="0.00161831" iyz="0" izz="0.00138713"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00153562" ixy="0" ixz="0" iyy="0.00153562" iyz="0" izz="0.00131625"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0996 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <!-- Wrist 3: its frame is the tool flange (ROS `tool0`), z out of the flange. -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.000194667" ixy="0" ixz="0" iyy="0.000194667" iyz="0" izz="0.000292"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- The tool flange, ISO 9409-1-50-4-M6; identical to ROS tool0. -->
  <link name="flange"/>
  <joint name="ft_sensor_mount_joint" type="fixed">
    <parent link="flange"/>
    <child link="ft_sensor_body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- A 6-axis F/T sensor the size of an 82 mm x 25 mm wrist sensor; robot side of the measurement. -->
  <link name="ft_sensor_body">
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001417" ixy="0" ixz="0" iyy="0.0001417" iyz="0" izz="0.00025215"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.041" length="0.025"/></geometry>
    </collision>
  </link>
  <joint name="ft_sensor_joint" type="fixed">
    <parent link="ft_sensor_body"/>
    <child link="ft_sensor"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <!-- F/T measurement frame: the sensor's tool-side face, axes as the flange's. Everything below it is what the sensor weighs. -->
  <link name="ft_sensor"/>
  <joint name="peg_mount_joint" type="fixed">
    <parent link="ft_sensor"/>
    <child link="peg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- A rigid aluminium peg, 30 mm across and 80 mm long, in a 20 mm holder 40 mm long;
       the bottom face of the peg is the end effector E. -->
  <link name="peg">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00032" ixy="0" ixz="0" iyy="0.00032" iyz="0" izz="0.0000219"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.04"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="peg"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <!-- Tool centre point: the centre of the peg's bottom face, z along the peg, away from the flange. -->
  <link name="tcp"/>
</robot>
