"""A small gripper with mimic joints, for the mimic tests (tests/test_mimic.py).

base -> shoulder (revolute) -> arm -> wrist (continuous) -> palm, then on the palm:
``finger`` (prismatic, the master), ``finger_mimic`` (prismatic, mimics ``finger`` with
multiplier −1.5 and offset 0.01 m) and ``thumb`` (revolute, mimics the prismatic ``finger``:
multiplier 20 rad/m, offset −0.1 rad), and a fixed ``tip``. Every link has a full inertia
(rotated principal axes) and a box visual, so the viewer has something to move.

:func:`chain_urdf`: a serial chain whose mimic joints have moving children (tests/
test_mimic_chain.py), the case where Pinocchio 4.1's CRBA kept state between calls.
"""

from __future__ import annotations

MIMICS = {"finger_mimic": ("finger", -1.5, 0.01), "thumb": ("finger", 20.0, -0.1)}
"""Mimic joint -> (master, multiplier, offset), as written below."""

COUPLED_JOINTS = ("shoulder", "wrist", "finger")
"""The independent joints, in Pinocchio's (depth-first, children by name) order."""

INDEPENDENT_JOINTS = ("shoulder", "wrist", "finger", "finger_mimic", "thumb")


def _link(name: str, mass: float, xyz: str, size: str) -> str:
    moment = mass * 0.01
    inertial = f"""    <inertial>
      <origin xyz="{xyz}" rpy="0.1 0.2 0.3"/>
      <mass value="{mass}"/>
      <inertia ixx="{moment}" ixy="0" ixz="0" iyy="{moment * 1.2}" iyz="0"
               izz="{moment * 1.5}"/>
    </inertial>
""" if mass else ""
    return f"""  <link name="{name}">
{inertial}    <visual><geometry><box size="{size}"/></geometry></visual>
  </link>
"""


def gripper_urdf(*, thumb: str = '<mimic joint="finger" multiplier="20" offset="-0.1"/>',
                 finger_mimic: str = '<mimic joint="finger" multiplier="-1.5" offset="0.01"/>',
                 thumb_mass: float = 0.08) -> str:
    """The gripper's URDF text; ``thumb`` / ``finger_mimic`` replace their ``<mimic>`` lines
    (to make bad variants: a chain, a missing master...); ``thumb_mass=0``: the thumb's link
    has no ``<inertial>``."""
    links = "".join([
        _link("arm", 2.0, "0.1 0 0.2", "0.1 0.1 0.4"),
        _link("palm", 0.5, "0 0.02 0.05", "0.08 0.1 0.04"),
        _link("finger_l", 0.1, "0.01 0 0.03", "0.02 0.01 0.06"),
        _link("finger_r", 0.12, "-0.01 0 0.03", "0.02 0.01 0.06"),
        _link("thumb_link", thumb_mass, "0.02 0.01 0.02", "0.04 0.01 0.01"),
        _link("tip_link", 0.05, "0 0 0.01", "0.01 0.01 0.01"),
    ])
    return f"""<?xml version="1.0"?>
<robot name="gripper">
  <link name="base"/>
{links}  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="arm"/><child link="palm"/>
    <origin xyz="0.3 0 0.4" rpy="0.2 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="finger" type="prismatic">
    <parent link="palm"/><child link="finger_l"/>
    <origin xyz="0 0.03 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="5" velocity="0.2"/>
    <dynamics damping="0.3"/>
  </joint>
  <joint name="finger_mimic" type="prismatic">
    <parent link="palm"/><child link="finger_r"/>
    <origin xyz="0 -0.03 0.08" rpy="0 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="0.1" effort="5" velocity="0.2"/>
    {finger_mimic}
  </joint>
  <joint name="thumb" type="revolute">
    <parent link="palm"/><child link="thumb_link"/>
    <origin xyz="0.04 0 0.05" rpy="0 0.3 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="2" velocity="1"/>
    {thumb}
  </joint>
  <joint name="tip" type="fixed">
    <parent link="finger_l"/><child link="tip_link"/>
    <origin xyz="0 0 0.06"/>
  </joint>
</robot>
"""


CHAIN_COUPLED = ("j1", "j3", "j5")
"""The independent joints of :func:`chain_urdf`, in order."""

CHAIN_JOINTS = ("j1", "j2", "j3", "j4", "j5")


def chain_mimics(multiplier: float, offset: float) -> dict[str, tuple[str, float, float]]:
    """Mimic joint -> (master, multiplier, offset) of :func:`chain_urdf` with these numbers."""
    return {"j2": ("j1", multiplier, offset), "j4": ("j3", -0.5 * multiplier, -offset)}


def chain_urdf(multiplier: float, offset: float) -> str:
    """A serial chain whose mimic joints have moving children (every joint moves a body).

    l0 (the base) -> j1 (revolute) -> j2 (revolute, mimics j1: ``multiplier``, ``offset``) -> j3
    (prismatic) -> j4 (revolute, mimics the prismatic j3: ``−multiplier/2`` rad/m, ``−offset``)
    -> j5 (revolute), with axes in different directions so that every block of M couples.
    """
    mimics = chain_mimics(multiplier, offset)
    # the base has mass: with a floating base a massless one would make j1 redundant
    links = "".join(_link(f"l{i}", 1.5 - 0.1 * i, "0.05 0.02 0.1", "0.05 0.05 0.2")
                    for i in range(6))
    axes = {"j1": "0 1 0", "j2": "1 0 0", "j3": "0 0 1", "j4": "0 0.6 0.8", "j5": "1 0 0"}
    joints = []
    for i, name in enumerate(CHAIN_JOINTS, 1):
        kind = "prismatic" if name == "j3" else "revolute"
        mimic = ""
        if name in mimics:
            master, factor, shift = mimics[name]
            mimic = f'<mimic joint="{master}" multiplier="{factor}" offset="{shift}"/>'
        parent = f"l{i - 1}"
        joints.append(f"""  <joint name="{name}" type="{kind}">
    <parent link="{parent}"/><child link="l{i}"/>
    <origin xyz="0.1 0.02 0.2" rpy="0.1 -0.2 0.3"/>
    <axis xyz="{axes[name]}"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
    {mimic}
  </joint>
""")
    return f"""<?xml version="1.0"?>
<robot name="chain">
{links}{"".join(joints)}</robot>
"""
