<?xml version="1.0"?>
<!-- A test quadruped with the features of the robots makers ship (issue 31): ball (spherical)
     hips, knees whose limits span more than pi, a continuous tail, mesh feet. Written for the
     tests of this repository. -->
<robot name="ballquad">
  <link name="torso">
    <inertial><mass value="4"/><inertia ixx="0.025" iyy="0.087" izz="0.104" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.5 0.25 0.1"/></geometry></collision>
  </link>
  <link name="thigh_fl">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.4"/><inertia ixx="0.0016" iyy="0.0016" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.1"/><geometry><capsule radius="0.025" length="0.15"/></geometry></collision>
  </link>
  <joint name="hip_fl" type="spherical"><parent link="torso"/><child link="thigh_fl"/><origin xyz="0.22 0.13 -0.04"/></joint>
  <link name="shin_fl">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0007" iyy="0.0007" izz="0.00005" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><cylinder radius="0.02" length="0.18"/></geometry></collision>
    <collision><origin xyz="0 0 -0.2"/><geometry><mesh filename="package://ballquad/meshes/foot.obj"/></geometry></collision>
  </link>
  <joint name="knee_fl" type="revolute"><parent link="thigh_fl"/><child link="shin_fl"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3.6" upper="0.4" effort="10" velocity="10"/></joint>
  <link name="thigh_fr">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.4"/><inertia ixx="0.0016" iyy="0.0016" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.1"/><geometry><capsule radius="0.025" length="0.15"/></geometry></collision>
  </link>
  <joint name="hip_fr" type="spherical"><parent link="torso"/><child link="thigh_fr"/><origin xyz="0.22 -0.13 -0.04"/></joint>
  <link name="shin_fr">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0007" iyy="0.0007" izz="0.00005" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><cylinder radius="0.02" length="0.18"/></geometry></collision>
    <collision><origin xyz="0 0 -0.2"/><geometry><mesh filename="package://ballquad/meshes/foot.obj"/></geometry></collision>
  </link>
  <joint name="knee_fr" type="revolute"><parent link="thigh_fr"/><child link="shin_fr"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3.6" upper="0.4" effort="10" velocity="10"/></joint>
  <link name="thigh_hl">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.4"/><inertia ixx="0.0016" iyy="0.0016" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.1"/><geometry><capsule radius="0.025" length="0.15"/></geometry></collision>
  </link>
  <joint name="hip_hl" type="spherical"><parent link="torso"/><child link="thigh_hl"/><origin xyz="-0.22 0.13 -0.04"/></joint>
  <link name="shin_hl">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0007" iyy="0.0007" izz="0.00005" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><cylinder radius="0.02" length="0.18"/></geometry></collision>
    <collision><origin xyz="0 0 -0.2"/><geometry><mesh filename="package://ballquad/meshes/foot.obj"/></geometry></collision>
  </link>
  <joint name="knee_hl" type="revolute"><parent link="thigh_hl"/><child link="shin_hl"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3.6" upper="0.4" effort="10" velocity="10"/></joint>
  <link name="thigh_hr">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.4"/><inertia ixx="0.0016" iyy="0.0016" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.1"/><geometry><capsule radius="0.025" length="0.15"/></geometry></collision>
  </link>
  <joint name="hip_hr" type="spherical"><parent link="torso"/><child link="thigh_hr"/><origin xyz="-0.22 -0.13 -0.04"/></joint>
  <link name="shin_hr">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0007" iyy="0.0007" izz="0.00005" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><cylinder radius="0.02" length="0.18"/></geometry></collision>
    <collision><origin xyz="0 0 -0.2"/><geometry><mesh filename="package://ballquad/meshes/foot.obj"/></geometry></collision>
  </link>
  <joint name="knee_hr" type="revolute"><parent link="thigh_hr"/><child link="shin_hr"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3.6" upper="0.4" effort="10" velocity="10"/></joint>
  <link name="tail">
    <inertial><origin xyz="-0.08 0 0"/><mass value="0.1"/><inertia ixx="0.00002" iyy="0.0002" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.08 0 0"/><geometry><box size="0.15 0.03 0.03"/></geometry></collision>
  </link>
  <joint name="tail" type="continuous"><parent link="torso"/><child link="tail"/><origin xyz="-0.25 0 0.03"/><axis xyz="0 0 1"/></joint>
</robot>
