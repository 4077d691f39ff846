"""load() and the joint-angle <-> Pinocchio q conversion."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.model.robot import from_text


def test_load_planar_arm(tmp_path):
    arm = ud.PlanarArm.preset("planar_3dof")
    robot = ud.load(arm.write_urdf(tmp_path / "a.urdf"))
    assert robot.nq == 6 and robot.nv == 3  # continuous joints: (cos, sin) each
    assert robot.joint_names == ("joint1", "joint2", "joint3")
    assert robot.visual_model.ngeoms == 7  # base box + a box and a sphere per link
    assert robot.collision_model.ngeoms == 3
    assert len(robot.sha256) == 64


def test_angle_conversion_round_trip():
    rng = np.random.default_rng(2)
    robot = from_text(ud.PlanarArm.preset("planar_2dof").to_urdf())
    angles = rng.uniform(-np.pi, np.pi, (5, 3, 2))
    q = robot.q_from_angles(angles)
    assert q.shape == (5, 3, 4)
    assert np.allclose(q[..., 0], np.cos(angles[..., 0]), rtol=0, atol=1e-15)
    assert np.allclose(robot.angles_from_q(q), angles, rtol=0, atol=1e-14)
    with pytest.raises(ud.errors.InvalidInput, match=r"shape \(\.\.\., 2\)"):
        robot.q_from_angles(np.zeros(4))


def test_revolute_joints_copy_angles(tmp_path):
    arm = ud.PlanarArm("lim", [ud.Link(mass=1.0, length=0.5, inertia=0.02, lower=-2.0, upper=2.0)])
    robot = ud.load(arm.write_urdf(tmp_path / "lim.urdf"))
    assert robot.nq == robot.nv == 1
    assert robot.q_from_angles(np.array([0.7]))[0] == 0.7
    lower, upper = ud.PinocchioDynamics(robot).position_limits
    assert lower[0] == -2.0 and upper[0] == 2.0


def test_pinocchio_rejects_become_invalid_urdf(tmp_path):
    path = tmp_path / "nolink.urdf"
    path.write_text('<robot name="r"><joint name="j" type="revolute"><parent link="a"/>'
                    '<child link="b"/></joint></robot>')
    with pytest.raises(ud.errors.InvalidUrdf, match="nolink.urdf"):
        ud.load(path)
