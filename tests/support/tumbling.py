"""A small floating-base robot for simulation tests: an asymmetric box with one hinged arm."""

from __future__ import annotations

TUMBLER = """<robot name="tumbler">
  <link name="body">
    <inertial><origin xyz="0.01 -0.02 0.03" rpy="0.1 0.2 0.3"/><mass value="2.0"/>
      <inertia ixx="0.10" iyy="0.20" izz="0.30" ixy="0.01" ixz="0" iyz="0.02"/></inertial>
    <visual><geometry><box size="0.4 0.3 0.2"/></geometry></visual>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.15 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" iyy="0.004" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry></visual>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="body"/><child link="arm"/>
    <origin xyz="0.2 0.05 0" rpy="0 0 0"/><axis xyz="0 0.6 0.8"/>
  </joint>
</robot>"""
"""Free-flyer body (mass 2 kg, non-diagonal inertia, offset centre of mass) and a continuous
joint (Pinocchio's (cos, sin): nq = 7 + 2 = 9, nv = 6 + 1 = 7)."""

SPIN = (0.1, -0.2, 0.05, 1.5, -2.0, 3.0, 4.0)
"""An initial velocity that tumbles it: base (vx, vy, vz) [m/s], (wx, wy, wz) [rad/s], hinge
[rad/s]."""


def tumbler(geometry: bool = False):
    """The tumbler as a floating-base :class:`urdfdyn.Robot`."""
    from urdfdyn.model.robot import from_text
    return from_text(TUMBLER, floating_base=True, geometry=geometry)
