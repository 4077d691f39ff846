<?xml version="1.0"?>
<!-- arm.urdf.xacro expanded by hand with prefix:=left_ upper_mass:=3 (the xacro test compares
     the two models) -->
<robot name="xacro_arm">
  <link name="left_base">
    <inertial>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>

  <link name="left_upper">
    <visual>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.5"/></geometry>
    </visual>
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0628" iyz="0" izz="0.0628"/>
    </inertial>
  </link>
  <joint name="left_shoulder" type="revolute">
    <parent link="left_base"/>
    <child link="left_upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="50" velocity="3"/>
  </joint>

  <link name="left_lower">
    <visual>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </visual>
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.02015" iyz="0" izz="0.02015"/>
    </inertial>
  </link>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper"/>
    <child link="left_lower"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="50" velocity="3"/>
  </joint>

  <link name="left_wrist">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00013333333333333334" ixy="0" ixz="0" iyy="0.00021666666666666666" iyz="0"
               izz="0.00021666666666666666"/>
    </inertial>
  </link>
  <joint name="left_wrist_roll" type="revolute">
    <parent link="left_lower"/>
    <child link="left_wrist"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
</robot>
