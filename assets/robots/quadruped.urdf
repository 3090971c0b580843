<?xml version="1.0"?>
<!-- quadruped-file: written as URDF by chaoslab's export command from its robot file. -->
<robot name="quadruped-file">
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="7.6"/>
      <inertia ixx="0.009353846311569214" ixy="-0.000000028137977281517124" ixz="0" iyy="0.4814307391643524" iyz="0" izz="0.4814308285713196"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.8"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.4 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.8"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.4 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="upper_1">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="lower_1">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="upper_2">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="lower_2">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="upper_3">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="lower_3">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="upper_4">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="lower_4">
    <inertial>
      <origin xyz="0.15000000596046448 0 0" rpy="0 0 0"/>
      <mass value="1.44"/>
      <inertia ixx="0.0017345453379675746" ixy="-0.0000000009217044905085459" ixz="0" iyy="0.01719817891716957" iyz="0" izz="0.01719818264245987"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <joint name="upper_1_joint" type="revolute">
    <parent link="torso"/>
    <child link="upper_1"/>
    <origin xyz="0.35 0.05 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47123889803846897" upper="0.47123889803846897" effort="100" velocity="10"/>
  </joint>
  <joint name="lower_1_joint" type="revolute">
    <parent link="upper_1"/>
    <child link="lower_1"/>
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3141592653589793" upper="0.3141592653589793" effort="100" velocity="10"/>
  </joint>
  <joint name="upper_2_joint" type="revolute">
    <parent link="torso"/>
    <child link="upper_2"/>
    <origin xyz="0.35 -0.05 0" rpy="0 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47123889803846897" upper="0.47123889803846897" effort="100" velocity="10"/>
  </joint>
  <joint name="lower_2_joint" type="revolute">
    <parent link="upper_2"/>
    <child link="lower_2"/>
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3141592653589793" upper="0.3141592653589793" effort="100" velocity="10"/>
  </joint>
  <joint name="upper_3_joint" type="revolute">
    <parent link="torso"/>
    <child link="upper_3"/>
    <origin xyz="-0.35 0.05 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47123889803846897" upper="0.47123889803846897" effort="100" velocity="10"/>
  </joint>
  <joint name="lower_3_joint" type="revolute">
    <parent link="upper_3"/>
    <child link="lower_3"/>
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3141592653589793" upper="0.3141592653589793" effort="100" velocity="10"/>
  </joint>
  <joint name="upper_4_joint" type="revolute">
    <parent link="torso"/>
    <child link="upper_4"/>
    <origin xyz="-0.35 -0.05 0" rpy="0 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47123889803846897" upper="0.47123889803846897" effort="100" velocity="10"/>
  </joint>
  <joint name="lower_4_joint" type="revolute">
    <parent link="upper_4"/>
    <child link="lower_4"/>
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3141592653589793" upper="0.3141592653589793" effort="100" velocity="10"/>
  </joint>
</robot>
