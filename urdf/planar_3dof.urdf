<?xml version='1.0' encoding='utf-8'?>
<!-- planar arm emitted by urdfdyn: x-z plane, joint axes (0,-1,0), gravity -z (9.81 m/s^2 is not stored in URDF) -->
<robot name="planar_3dof">
  <link name="base_link">
    <visual name="base_visual">
      <geometry>
        <box size="0.07700000000000001 0.07700000000000001 0.07700000000000001"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.038500000000000006" rpy="0.0 -0.0 0.0"/>
      <material name="base_grey">
        <color rgba="0.35 0.35 0.38 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0025000000000000005" ixy="0.0" ixz="0.0" iyy="0.025" iyz="0.0" izz="0.025"/>
    </inertial>
    <visual name="link1_body">
      <geometry>
        <box size="0.5 0.05600000000000001 0.07"/>
      </geometry>
      <origin xyz="0.25 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="link1_colour">
        <color rgba="0.9 0.35 0.2 1.0"/>
      </material>
    </visual>
    <visual name="joint1_ball">
      <geometry>
        <sphere radius="0.043750000000000004"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="joint_grey">
        <color rgba="0.15 0.15 0.18 1.0"/>
      </material>
    </visual>
    <collision name="link1_collision">
      <geometry>
        <box size="0.5 0.05600000000000001 0.07"/>
      </geometry>
      <origin xyz="0.25 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.225 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.96"/>
      <inertia ixx="0.00162" ixy="0.0" ixz="0.0" iyy="0.0162" iyz="0.0" izz="0.0162"/>
    </inertial>
    <visual name="link2_body">
      <geometry>
        <box size="0.45 0.0504 0.063"/>
      </geometry>
      <origin xyz="0.225 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="link2_colour">
        <color rgba="0.2 0.55 0.9 1.0"/>
      </material>
    </visual>
    <visual name="joint2_ball">
      <geometry>
        <sphere radius="0.039375"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="joint_grey">
        <color rgba="0.15 0.15 0.18 1.0"/>
      </material>
    </visual>
    <collision name="link2_collision">
      <geometry>
        <box size="0.45 0.0504 0.063"/>
      </geometry>
      <origin xyz="0.225 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.2025 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.768"/>
      <inertia ixx="0.00104976" ixy="0.0" ixz="0.0" iyy="0.0104976" iyz="0.0" izz="0.0104976"/>
    </inertial>
    <visual name="link3_body">
      <geometry>
        <box size="0.405 0.045360000000000004 0.0567"/>
      </geometry>
      <origin xyz="0.2025 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="link3_colour">
        <color rgba="0.3 0.75 0.35 1.0"/>
      </material>
    </visual>
    <visual name="joint3_ball">
      <geometry>
        <sphere radius="0.0354375"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="joint_grey">
        <color rgba="0.15 0.15 0.18 1.0"/>
      </material>
    </visual>
    <collision name="link3_collision">
      <geometry>
        <box size="0.405 0.045360000000000004 0.0567"/>
      </geometry>
      <origin xyz="0.2025 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="40.0" velocity="10.0"/>
  </joint>
  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="28.0" velocity="10.0"/>
  </joint>
  <joint name="joint3" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.45 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="19.6" velocity="10.0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="0.405 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <material name="base_grey">
    <color rgba="0.35 0.35 0.38 1.0"/>
  </material>
  <material name="joint_grey">
    <color rgba="0.15 0.15 0.18 1.0"/>
  </material>
  <material name="link1_colour">
    <color rgba="0.9 0.35 0.2 1.0"/>
  </material>
  <material name="link2_colour">
    <color rgba="0.2 0.55 0.9 1.0"/>
  </material>
  <material name="link3_colour">
    <color rgba="0.3 0.75 0.35 1.0"/>
  </material>
</robot>
