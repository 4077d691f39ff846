<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- a wrist: a small box turning about the lower arm's axis, reused through $(find) -->
  <xacro:macro name="wrist" params="prefix parent offset mass:=0.5">
    <link name="${prefix}wrist">
      <inertial>
        <origin xyz="0.03 0 0" rpy="0 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass * (0.04**2 + 0.04**2) / 12}" ixy="0" ixz="0"
                 iyy="${mass * (0.06**2 + 0.04**2) / 12}" iyz="0"
                 izz="${mass * (0.06**2 + 0.04**2) / 12}"/>
      </inertial>
    </link>
    <joint name="${prefix}wrist_roll" type="revolute">
      <parent link="${parent}"/>
      <child link="${prefix}wrist"/>
      <origin xyz="${offset} 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="-2" upper="2" effort="10" velocity="5"/>
    </joint>
  </xacro:macro>
</robot>
