<?xml version="1.0"?>
<!-- afford_humanoid: the humanoid used by afford's reachability, execution planning and reach
     planner. Our own description: a 1.63 m, 57 kg biped with a 2-DOF torso, 2-DOF neck, two
     7-DOF arms and two 6-DOF legs. Hands follow ARMAR-III's body-scaled parameters (hierarchy
     paper, Table I): hand length 17 cm, breadth 10 cm, span 13 cm, shoulder length 40 cm
     (shoulder joints 0.40 m apart). x forward, y left, z up; all joints zero = standing upright,
     arms hanging. Tool frames follow afford's end-effector convention (hierarchy paper Fig. 6):
     z into the grasp or contact, y along the longest extent (fingers, foot length).
     Masses and inertias are those of solid boxes, cylinders and spheres of the collision shapes. -->
<robot name="afford_humanoid">
  <!-- root link: the floating base -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.061867" ixy="0" ixz="0" iyy="0.036267" iyz="0" izz="0.078933"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.28 0.12"/></geometry>
    </collision>
  </link>
  <joint name="torso_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="torso_yaw_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="150" velocity="1.5"/>
  </joint>
  <link name="torso_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="torso_pitch" type="revolute">
    <parent link="torso_yaw_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="1.0" effort="150" velocity="1.5"/>
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <mass value="15.0"/>
      <inertia ixx="0.333000" ixy="0" ixz="0" iyy="0.270500" iyz="0" izz="0.162500"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <geometry><box size="0.20 0.30 0.42"/></geometry>
    </collision>
  </link>
  <joint name="neck_yaw" type="revolute">
    <parent link="torso"/>
    <child link="neck_yaw_link"/>
    <origin xyz="0 0 0.47" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="20" velocity="2.0"/>
  </joint>
  <link name="neck_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="neck_pitch" type="revolute">
    <parent link="neck_yaw_link"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.8" effort="20" velocity="2.0"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.012000" ixy="0" ixz="0" iyy="0.012000" iyz="0" izz="0.012000"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><sphere radius="0.10"/></geometry>
    </collision>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="head"/>
    <child link="camera_link"/>
    <origin xyz="0.09 0 0.10" rpy="0 0 0"/>
  </joint>
  <!-- RGB-D camera (optical axes are a driver's concern) -->
  <link name="camera_link">
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0 0.20 0.40" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1.0" effort="60" velocity="2.0"/>
  </joint>
  <link name="l_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="2.8" effort="60" velocity="2.0"/>
  </joint>
  <link name="l_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="40" velocity="2.0"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.007679" ixy="0" ixz="0" iyy="0.007679" iyz="0" izz="0.002025"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.20"/></geometry>
    </collision>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.0" effort="40" velocity="2.5"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004213" ixy="0" ixz="0" iyy="0.004213" iyz="0" izz="0.001200"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.17"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist_yaw" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_wrist_yaw_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="3.0"/>
  </joint>
  <link name="l_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="l_wrist_pitch" type="revolute">
    <parent link="l_wrist_yaw_link"/>
    <child link="l_wrist_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="10" velocity="3.0"/>
  </joint>
  <link name="l_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="l_wrist_roll" type="revolute">
    <parent link="l_wrist_pitch_link"/>
    <child link="l_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10" velocity="3.0"/>
  </joint>
  <!-- left hand: length 0.17 (beta_L) along -z, breadth 0.10 (beta_B) along x, palm facing -y -->
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.095" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.001779" ixy="0" ixz="0" iyy="0.002269" iyz="0" izz="0.000677"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.095" rpy="0 0 0"/>
      <geometry><box size="0.10 0.04 0.17"/></geometry>
    </collision>
  </link>
  <joint name="l_hand_tcp_joint" type="fixed">
    <parent link="l_hand"/>
    <child link="l_hand_tcp"/>
    <origin xyz="0 -0.02 -0.095" rpy="-1.5707963267948966 0 3.141592653589793"/>
  </joint>
  <link name="l_hand_tcp">
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.10 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="100" velocity="2.0"/>
  </joint>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.6" effort="150" velocity="2.0"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.5" effort="150" velocity="2.0"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.032667" ixy="0" ixz="0" iyy="0.032667" iyz="0" izz="0.009000"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.3" effort="150" velocity="2.5"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.021475" ixy="0" ixz="0" iyy="0.021475" iyz="0" izz="0.003750"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_pitch_link"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="2.5"/>
  </joint>
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="2.5"/>
  </joint>
  <!-- left foot: sole 0.22 x 0.11 m, 0.06 m below the ankle -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0.03 0 -0.035" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001217" ixy="0" ixz="0" iyy="0.004242" iyz="0" izz="0.005042"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.05"/></geometry>
    </collision>
  </link>
  <joint name="l_sole_joint" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.06" rpy="3.141592653589793 0 1.5707963267948966"/>
  </joint>
  <link name="l_sole">
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.20 0.40" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1.0" effort="60" velocity="2.0"/>
  </joint>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.8" upper="0.3" effort="60" velocity="2.0"/>
  </joint>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="40" velocity="2.0"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.007679" ixy="0" ixz="0" iyy="0.007679" iyz="0" izz="0.002025"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.20"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.0" effort="40" velocity="2.5"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004213" ixy="0" ixz="0" iyy="0.004213" iyz="0" izz="0.001200"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.17"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_yaw_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="3.0"/>
  </joint>
  <link name="r_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_yaw_link"/>
    <child link="r_wrist_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="10" velocity="3.0"/>
  </joint>
  <link name="r_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="r_wrist_roll" type="revolute">
    <parent link="r_wrist_pitch_link"/>
    <child link="r_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10" velocity="3.0"/>
  </joint>
  <!-- right hand: length 0.17 (beta_L) along -z, breadth 0.10 (beta_B) along x, palm facing +y -->
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.095" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.001779" ixy="0" ixz="0" iyy="0.002269" iyz="0" izz="0.000677"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.095" rpy="0 0 0"/>
      <geometry><box size="0.10 0.04 0.17"/></geometry>
    </collision>
  </link>
  <joint name="r_hand_tcp_joint" type="fixed">
    <parent link="r_hand"/>
    <child link="r_hand_tcp"/>
    <origin xyz="0 0.02 -0.095" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="r_hand_tcp">
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.10 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="100" velocity="2.0"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.4" effort="150" velocity="2.0"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.5" effort="150" velocity="2.0"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.032667" ixy="0" ixz="0" iyy="0.032667" iyz="0" izz="0.009000"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.3" effort="150" velocity="2.5"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.021475" ixy="0" ixz="0" iyy="0.021475" iyz="0" izz="0.003750"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_pitch_link"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="2.5"/>
  </joint>
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000400" ixy="0" ixz="0" iyy="0.000400" iyz="0" izz="0.000400"/>
    </inertial>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="2.5"/>
  </joint>
  <!-- right foot: sole 0.22 x 0.11 m, 0.06 m below the ankle -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0.03 0 -0.035" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001217" ixy="0" ixz="0" iyy="0.004242" iyz="0" izz="0.005042"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_sole_joint" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.06" rpy="3.141592653589793 0 1.5707963267948966"/>
  </joint>
  <link name="r_sole">
  </link>
</robot>
