"""Random valid URDF trees for the tree-engine, lint and fuzz tests (seeded numpy generators).

Every generated robot is physically valid: masses 0.1-5 kg, inertias of random boxes rotated by
a random rotation (so the triangle inequality holds), inertial origins and joint origins with
random xyz and rpy, non-unit axes, revolute, continuous, prismatic and fixed joints in a random
tree (each new joint hangs from a random earlier link).
"""

from __future__ import annotations

import numpy as np

MOVING = ("revolute", "continuous", "prismatic")


def _vec(v) -> str:
    return " ".join(f"{x:.17g}" for x in v)


def _rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def inertial_xml(rng, indent="    ") -> str:
    m = rng.uniform(0.1, 5.0)
    a, b, c = rng.uniform(0.02, 0.5, 3)
    I = np.diag([m * (b * b + c * c), m * (a * a + c * c), m * (a * a + b * b)]) / 12
    R = _rotation(rng)
    I = R @ I @ R.T
    return (f'{indent}<inertial>\n{indent}  <origin xyz="{_vec(rng.uniform(-0.3, 0.3, 3))}" '
            f'rpy="{_vec(rng.uniform(-np.pi, np.pi, 3))}"/>\n'
            f'{indent}  <mass value="{m:.17g}"/>\n'
            f'{indent}  <inertia ixx="{I[0, 0]:.17g}" ixy="{I[0, 1]:.17g}" ixz="{I[0, 2]:.17g}" '
            f'iyy="{I[1, 1]:.17g}" iyz="{I[1, 2]:.17g}" izz="{I[2, 2]:.17g}"/>\n'
            f'{indent}</inertial>\n')


def random_tree_urdf(rng: np.random.Generator, n_moving: int = 4, n_fixed: int = 2,
                     *, unit_axes: bool = False, name: str = "random_tree") -> str:
    """URDF text of a random fixed-base tree with ``n_moving`` moving and ``n_fixed`` fixed
    joints (joint names j0, j1, ... in creation order)."""
    kinds = list(rng.choice(MOVING, n_moving)) + ["fixed"] * n_fixed
    rng.shuffle(kinds)
    if kinds and kinds[0] == "fixed" and n_moving:  # keep at least one moving joint near base
        i = next(k for k, x in enumerate(kinds) if x != "fixed")
        kinds[0], kinds[i] = kinds[i], kinds[0]
    links = ['  <link name="base"/>\n']
    joints = []
    for k, kind in enumerate(kinds):
        parent = "base" if k == 0 else (f"l{rng.integers(0, k)}" if rng.uniform() < 0.8
                                        else "base")
        links.append(f'  <link name="l{k}">\n{inertial_xml(rng)}  </link>\n')
        axis = rng.normal(size=3)
        axis = axis / np.linalg.norm(axis) if unit_axes else axis * rng.uniform(0.5, 2.0)
        body = (f'    <parent link="{parent}"/>\n    <child link="l{k}"/>\n'
                f'    <origin xyz="{_vec(rng.uniform(-0.5, 0.5, 3))}" '
                f'rpy="{_vec(rng.uniform(-np.pi, np.pi, 3))}"/>\n')
        if kind != "fixed":
            body += f'    <axis xyz="{_vec(axis)}"/>\n'
        if kind in ("revolute", "prismatic"):
            body += '    <limit lower="-2" upper="2" effort="10" velocity="3"/>\n'
        joints.append(f'  <joint name="j{k}" type="{kind}">\n{body}  </joint>\n')
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n' + "".join(links + joints) + \
        "</robot>\n"


VALID_URDF = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0.3 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0 0.05" rpy="0.1 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.006" iyz="0" izz="0.007"/>
    </inertial>
  </link>
  <link name="tip">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="3"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/>
    <child link="tip"/>
    <origin xyz="0.4 0 0"/>
  </joint>
</robot>
"""
"""A small valid URDF with no lint warning: revolute, prismatic and fixed joints."""


RICH_URDF = """<?xml version="1.0"?>
<robot name="rich">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.2 0.2 0.1"/></geometry>
      <material name="grey"/></visual>
    <collision><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0.3 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>
    </inertial>
    <visual><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0 0.05" rpy="0.1 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.006" iyz="0" izz="0.007"/>
    </inertial>
  </link>
  <link name="tip">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>
    <dynamics damping="0.1" friction="0.05"/>
    <safety_controller soft_lower_limit="-1.9" soft_upper_limit="1.9" k_position="10"
                       k_velocity="1"/>
    <calibration rising="0.0" falling="0.0"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="3"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/>
    <child link="tip"/>
    <origin xyz="0.4 0 0"/>
  </joint>
</robot>
"""
"""VALID_URDF with visuals, collisions, a material, ``<dynamics>``, ``<safety_controller>`` and
``<calibration>``: an instance of every numeric attribute the fuzzers re-spell (but mimic)."""


# A 2-link chain whose tip link has exactly no mass and no inertia: joint "wrist" moves no mass.
ZERO_TIP = """<robot name="zero_tip">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="0"/>
    <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="continuous"><parent link="base"/><child link="a"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="wrist" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/></joint>
</robot>"""
