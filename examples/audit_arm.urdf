<?xml version="1.0"?>
<!-- A small arm that each simulator reads differently (urdfdyn audit examples/audit_arm.urdf):
     a tool link without <inertial>, a sensor of mass 0 with a non-zero tensor, products of
     inertia, joint damping and friction, collision boxes, and a root link that is not welded. -->
<robot name="audit_arm">
  <link name="base_link">
    <inertial><mass value="4"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper_arm">
    <inertial><origin xyz="0 0 0.2"/><mass value="2"/>
      <inertia ixx="0.03" ixy="0.002" ixz="0" iyy="0.03" iyz="0.001" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><box size="0.06 0.06 0.4"/></geometry></collision>
  </link>
  <link name="forearm">
    <inertial><origin xyz="0 0 0.15"/><mass value="1"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.05 0.05 0.3"/></geometry></collision>
  </link>
  <link name="wrist_sensor">
    <inertial><mass value="0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="upper_arm"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="50" velocity="2"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
  </joint>
  <joint name="sensor_mount" type="fixed">
    <parent link="forearm"/><child link="wrist_sensor"/><origin xyz="0 0 0.3"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="wrist_sensor"/><child link="tool"/><origin xyz="0 0 0.05"/>
  </joint>
</robot>
