<?xml version="1.0"?>
<!-- A 3-DOF arm for urdfdyn's xacro tests: args, properties, macros, two kinds of include.
     arm.urdf is this file expanded by hand with prefix:=left_ upper_mass:=3. -->
<robot name="xacro_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:arg name="upper_mass" default="2.0"/>
  <xacro:property name="prefix" value="$(arg prefix)"/>
  <xacro:property name="upper_length" value="0.5"/>
  <xacro:property name="lower_length" value="${upper_length * 0.8}"/>

  <xacro:include filename="parts/link.xacro"/>
  <xacro:include filename="$(find urdfdyn_test_parts)/urdf/wrist.xacro"/>

  <link name="${prefix}base">
    <inertial>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>

  <xacro:rod name="${prefix}upper" mass="$(arg upper_mass)" length="${upper_length}"/>
  <xacro:hinge name="${prefix}shoulder" parent="${prefix}base" child="${prefix}upper"
               xyz="0 0 0.1" axis="0 -1 0"/>

  <xacro:rod name="${prefix}lower" mass="1.5" length="${lower_length}"/>
  <xacro:hinge name="${prefix}elbow" parent="${prefix}upper" child="${prefix}lower"
               xyz="${upper_length} 0 0" axis="0 -1 0"/>

  <xacro:wrist prefix="${prefix}" parent="${prefix}lower" offset="${lower_length}"/>
</robot>
