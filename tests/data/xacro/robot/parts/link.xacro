<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- a rod along +x of the given mass and length (about its centre) -->
  <xacro:macro name="rod" params="name mass length radius:=0.02">
    <link name="${name}">
      <visual>
        <origin xyz="${length / 2} 0 0" rpy="0 ${pi / 2} 0"/>
        <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      </visual>
      <inertial>
        <origin xyz="${length / 2} 0 0" rpy="0 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass * radius**2 / 2}" ixy="0" ixz="0"
                 iyy="${mass * (3 * radius**2 + length**2) / 12}" iyz="0"
                 izz="${mass * (3 * radius**2 + length**2) / 12}"/>
      </inertial>
    </link>
  </xacro:macro>

  <xacro:macro name="hinge" params="name parent child xyz axis">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <axis xyz="${axis}"/>
      <limit lower="${-pi}" upper="${pi}" effort="50" velocity="3"/>
    </joint>
  </xacro:macro>
</robot>
