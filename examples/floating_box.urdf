<?xml version="1.0"?>
<!-- One free-floating rigid body (a box with an offset, tilted centre of mass) for
     examples/floating_base_engine.py: load it with floating_base=True, or the option floating-base. -->
<robot name="floating_box">
  <link name="box">
    <inertial>
      <origin xyz="0.05 -0.02 0.1" rpy="0.3 -0.2 0.5"/>
      <mass value="2.5"/>
      <inertia ixx="0.04" ixy="0.002" ixz="-0.001" iyy="0.05" iyz="0.003" izz="0.03"/>
    </inertial>
    <visual>
      <geometry><box size="0.3 0.2 0.4"/></geometry>
    </visual>
  </link>
</robot>
