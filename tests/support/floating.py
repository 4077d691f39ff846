"""A small floating-base robot for readable failures, and random states of floating-base robots.

``FLOATING_URDF``: a torso (the root link, with a fixed "head" merged into it) carrying a
revolute arm with a continuous wrist and a prismatic leg; every inertia is tilted off its link
frame, every origin has a rotation, so no term can vanish by symmetry.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FLOATING_URDF", "floating_states"]

FLOATING_URDF = """<?xml version="1.0"?>
<robot name="floater">
  <link name="torso">
    <inertial>
      <origin xyz="0.02 -0.01 0.05" rpy="0.1 -0.2 0.3"/>
      <mass value="4.0"/>
      <inertia ixx="0.08" ixy="0.002" ixz="-0.001" iyy="0.06" iyz="0.003" izz="0.05"/>
    </inertial>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0 0.01 0.04"/>
      <mass value="0.7"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0.3 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.03 0.01 0" rpy="0.2 0 0.1"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0.00001" ixz="0" iyy="0.0005" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <link name="leg">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0.1 0.1 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="neck" type="fixed">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.25" rpy="0 0 0.4"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="torso"/>
    <child link="arm"/>
    <origin xyz="0.1 0.2 0.15" rpy="0.3 0 -0.2"/>
    <axis xyz="0 1 0.2"/>
    <limit lower="-2" upper="2" effort="50" velocity="5"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="arm"/>
    <child link="hand"/>
    <origin xyz="0.3 0 0" rpy="0 0.2 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="hip" type="prismatic">
    <parent link="torso"/>
    <child link="leg"/>
    <origin xyz="0 -0.1 -0.2" rpy="0 0.1 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" effort="100" velocity="1"/>
  </joint>
</robot>
"""


def floating_states(rng: np.random.Generator, nv: int, batch: int):
    """Random (q, dq, ddq), each (batch, nv), for a floating-base robot in the angle API.

    q's base part (the tangent vector mapped by ``pinocchio.integrate`` from the neutral pose)
    ~ U(−1, 1): positions up to 1 m, rotations below π (away from the log map's cut); joint
    angles ~ U(−π, π); dq ~ U(−2, 2); ddq ~ U(−5, 5).
    """
    q = rng.uniform(-np.pi, np.pi, (batch, nv))
    q[:, :6] = rng.uniform(-1.0, 1.0, (batch, 6))
    return q, rng.uniform(-2, 2, (batch, nv)), rng.uniform(-5, 5, (batch, nv))
