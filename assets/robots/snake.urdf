<?xml version="1.0"?>
<!-- A snake written for chaoslab's URDF tests (contrib/make_robot_assets.py): eight
     cylinders in a chain, joints alternating yaw (z) and pitch (y), limits ±0.7 rad. -->
<robot name="snake">
  <link name="seg_1">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="seg_2">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="seg_3">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="seg_4">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="seg_5">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="seg_6">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="seg_7">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="seg_8">
    <inertial>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00035625" ixy="0" ixz="0" iyy="0.00035625" iyz="0" izz="0.0001125"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.065 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="seg_1"/>
    <child link="seg_2"/>
    <origin xyz="-0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="8"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="seg_2"/>
    <child link="seg_3"/>
    <origin xyz="-0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="8"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="seg_3"/>
    <child link="seg_4"/>
    <origin xyz="-0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="8"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="seg_4"/>
    <child link="seg_5"/>
    <origin xyz="-0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="8"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="seg_5"/>
    <child link="seg_6"/>
    <origin xyz="-0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="8"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="seg_6"/>
    <child link="seg_7"/>
    <origin xyz="-0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="8"/>
  </joint>
  <joint name="joint_7" type="revolute">
    <parent link="seg_7"/>
    <child link="seg_8"/>
    <origin xyz="-0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="8"/>
  </joint>
</robot>
