<?xml version="1.0"?>
<!-- A hexapod written for chaoslab's URDF tests (contrib/make_robot_assets.py): an STL torso,
     a DAE head and OBJ feet fixed to their links, an empty root frame, three revolute joints
     per leg (hip yaw, femur and tibia pitch). -->
<robot name="hexapod">
  <link name="base_footprint"/>
  <link name="base_link">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0.3"/>
      <mass value="1.5"/>
      <inertia ixx="0.009" ixy="0" ixz="0" iyy="0.0105" iyz="0" izz="0.019"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_torso.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_torso.stl"/></geometry>
    </collision>
  </link>
  <joint name="footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.000133333" ixy="0" ixz="0" iyy="0.000133333" iyz="0" izz="0.000213333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_head.dae"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_head.dae"/></geometry>
    </collision>
  </link>
  <joint name="head_joint" type="fixed">
    <parent link="base_link"/>
    <child link="head"/>
    <origin xyz="0.15 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="coxa_fl">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="2.25e-05" ixy="0" ixz="0" iyy="3.125e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="hip_fl" type="revolute">
    <parent link="base_link"/>
    <child link="coxa_fl"/>
    <origin xyz="0.129904 0.075000 0" rpy="0 0 0.523599"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="20" velocity="8"/>
  </joint>
  <link name="femur_fl">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000222396" ixy="0" ixz="0" iyy="0.000222396" iyz="0" izz="2.8125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="femur_fl_joint" type="revolute">
    <parent link="coxa_fl"/>
    <child link="femur_fl"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="tibia_fl">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002472" ixy="0" ixz="0" iyy="0.0002472" iyz="0" izz="1.44e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="tibia_fl_joint" type="revolute">
    <parent link="femur_fl"/>
    <child link="tibia_fl"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="foot_fl">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </collision>
  </link>
  <joint name="foot_fl_joint" type="fixed">
    <parent link="tibia_fl"/>
    <child link="foot_fl"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="coxa_fr">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="2.25e-05" ixy="0" ixz="0" iyy="3.125e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="hip_fr" type="revolute">
    <parent link="base_link"/>
    <child link="coxa_fr"/>
    <origin xyz="0.129904 -0.075000 0" rpy="0 0 -0.523599"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="20" velocity="8"/>
  </joint>
  <link name="femur_fr">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000222396" ixy="0" ixz="0" iyy="0.000222396" iyz="0" izz="2.8125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="femur_fr_joint" type="revolute">
    <parent link="coxa_fr"/>
    <child link="femur_fr"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="tibia_fr">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002472" ixy="0" ixz="0" iyy="0.0002472" iyz="0" izz="1.44e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="tibia_fr_joint" type="revolute">
    <parent link="femur_fr"/>
    <child link="tibia_fr"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="foot_fr">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </collision>
  </link>
  <joint name="foot_fr_joint" type="fixed">
    <parent link="tibia_fr"/>
    <child link="foot_fr"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="coxa_ml">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="2.25e-05" ixy="0" ixz="0" iyy="3.125e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="hip_ml" type="revolute">
    <parent link="base_link"/>
    <child link="coxa_ml"/>
    <origin xyz="0.000000 0.150000 0" rpy="0 0 1.570796"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="20" velocity="8"/>
  </joint>
  <link name="femur_ml">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000222396" ixy="0" ixz="0" iyy="0.000222396" iyz="0" izz="2.8125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="femur_ml_joint" type="revolute">
    <parent link="coxa_ml"/>
    <child link="femur_ml"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="tibia_ml">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002472" ixy="0" ixz="0" iyy="0.0002472" iyz="0" izz="1.44e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="tibia_ml_joint" type="revolute">
    <parent link="femur_ml"/>
    <child link="tibia_ml"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="foot_ml">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </collision>
  </link>
  <joint name="foot_ml_joint" type="fixed">
    <parent link="tibia_ml"/>
    <child link="foot_ml"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="coxa_mr">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="2.25e-05" ixy="0" ixz="0" iyy="3.125e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="hip_mr" type="revolute">
    <parent link="base_link"/>
    <child link="coxa_mr"/>
    <origin xyz="0.000000 -0.150000 0" rpy="0 0 -1.570796"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="20" velocity="8"/>
  </joint>
  <link name="femur_mr">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000222396" ixy="0" ixz="0" iyy="0.000222396" iyz="0" izz="2.8125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="femur_mr_joint" type="revolute">
    <parent link="coxa_mr"/>
    <child link="femur_mr"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="tibia_mr">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002472" ixy="0" ixz="0" iyy="0.0002472" iyz="0" izz="1.44e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="tibia_mr_joint" type="revolute">
    <parent link="femur_mr"/>
    <child link="tibia_mr"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="foot_mr">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </collision>
  </link>
  <joint name="foot_mr_joint" type="fixed">
    <parent link="tibia_mr"/>
    <child link="foot_mr"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="coxa_rl">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="2.25e-05" ixy="0" ixz="0" iyy="3.125e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="hip_rl" type="revolute">
    <parent link="base_link"/>
    <child link="coxa_rl"/>
    <origin xyz="-0.129904 0.075000 0" rpy="0 0 2.617994"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="20" velocity="8"/>
  </joint>
  <link name="femur_rl">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000222396" ixy="0" ixz="0" iyy="0.000222396" iyz="0" izz="2.8125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="femur_rl_joint" type="revolute">
    <parent link="coxa_rl"/>
    <child link="femur_rl"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="tibia_rl">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002472" ixy="0" ixz="0" iyy="0.0002472" iyz="0" izz="1.44e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="tibia_rl_joint" type="revolute">
    <parent link="femur_rl"/>
    <child link="tibia_rl"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="foot_rl">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </collision>
  </link>
  <joint name="foot_rl_joint" type="fixed">
    <parent link="tibia_rl"/>
    <child link="foot_rl"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="coxa_rr">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="2.25e-05" ixy="0" ixz="0" iyy="3.125e-05" iyz="0" izz="3.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="hip_rr" type="revolute">
    <parent link="base_link"/>
    <child link="coxa_rr"/>
    <origin xyz="-0.129904 -0.075000 0" rpy="0 0 -2.617994"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="20" velocity="8"/>
  </joint>
  <link name="femur_rr">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000222396" ixy="0" ixz="0" iyy="0.000222396" iyz="0" izz="2.8125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="femur_rr_joint" type="revolute">
    <parent link="coxa_rr"/>
    <child link="femur_rr"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="tibia_rr">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002472" ixy="0" ixz="0" iyy="0.0002472" iyz="0" izz="1.44e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="tibia_rr_joint" type="revolute">
    <parent link="femur_rr"/>
    <child link="tibia_rr"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.6" effort="20" velocity="8"/>
  </joint>
  <link name="foot_rr">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://chaoslab_robots/meshes/hexapod_foot.obj"/></geometry>
    </collision>
  </link>
  <joint name="foot_rr_joint" type="fixed">
    <parent link="tibia_rr"/>
    <child link="foot_rr"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <transmission name="hip_fl_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_fl"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
  </transmission>
</robot>
