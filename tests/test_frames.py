"""Playback frames as data: count, timing, transforms against forward kinematics, traces."""

from __future__ import annotations

import pathlib

import numpy as np
import pinocchio as pin
import pytest

import urdfdyn as ud
from support.playback import sine
from urdfdyn.viz import build_frames

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXACT = 1e-12  # the same Pinocchio calls on the same q: only rounding differs


@pytest.fixture(scope="module")
def robot2():
    return ud.load(ROOT / "urdf" / "planar_2dof.urdf")


@pytest.fixture(scope="module")
def robot3():
    return ud.load(ROOT / "urdf" / "planar_3dof.urdf")


def test_count_and_times_follow_fps_not_record_rate(robot2):
    for rate in (50.0, 1000.0, 7.0):
        frames = build_frames(robot2, sine(2, duration=2.0, rate=rate), fps=30)
        assert len(frames.times) == 61  # floor(2 s · 30) + 1: both ends shown
        np.testing.assert_allclose(frames.times, np.arange(61) / 30, atol=1e-15)
        assert frames.duration == pytest.approx(2.0, rel=1e-12)  # 60 frames of 1/30 s


def test_times_start_at_zero_for_a_shifted_trajectory(robot2):
    a = build_frames(robot2, sine(2, t0=5.0), fps=24)
    b = build_frames(robot2, sine(2, t0=0.0), fps=24)
    assert a.times[0] == 0.0
    np.testing.assert_allclose(a.transforms, b.transforms, atol=1e-9)


def test_shapes_and_node_paths(robot3):
    frames = build_frames(robot3, sine(3), fps=10)
    n_geom = robot3.visual_model.ngeoms
    assert frames.transforms.shape == (21, n_geom, 4, 4)
    assert frames.traces.shape == (1, 21, 3)
    assert len(frames.node_paths) == n_geom == len(set(frames.node_paths))
    assert all(p.startswith("/urdfdyn/sine/robot/") for p in frames.node_paths)
    assert frames.ee_frame == "tip"


def test_transforms_equal_forward_kinematics(robot3):
    traj = sine(3, rate=30.0)  # samples on the frame times: no interpolation
    frames = build_frames(robot3, traj, fps=30)
    model, vmodel = robot3.model, robot3.visual_model
    data, vdata = model.createData(), pin.GeometryData(vmodel)
    for k in (0, 17, len(frames.times) - 1):
        pin.forwardKinematics(model, data, robot3.q_from_angles(traj.q[k]))
        pin.updateGeometryPlacements(model, data, vmodel, vdata)
        for g in range(vmodel.ngeoms):
            np.testing.assert_allclose(frames.transforms[k, g], vdata.oMg[g].homogeneous,
                                       atol=EXACT)


def test_planar_link_geometry_by_hand(robot2):
    """Independent of Pinocchio: link1's box centre is at L1/2 along the arm's direction."""
    t = np.array([0.0, 1.0])
    q = np.array([[0.3, -0.2], [0.9, 0.4]])
    frames = build_frames(robot2, (t, q), fps=1)
    names = [g.name for g in robot2.visual_model.geometryObjects]
    body1 = names.index("link1_0")
    L1, L2 = 0.6, 0.5  # the planar_2dof preset
    for k, (q1, q2) in enumerate(q):
        # q rotates about -y: positive q raises the arm in x-z
        np.testing.assert_allclose(frames.transforms[k, body1, :3, 3],
                                   [L1 / 2 * np.cos(q1), 0, L1 / 2 * np.sin(q1)], atol=1e-12)
        tip = [L1 * np.cos(q1) + L2 * np.cos(q1 + q2), 0,
               L1 * np.sin(q1) + L2 * np.sin(q1 + q2)]
        np.testing.assert_allclose(frames.traces[0, k], tip, atol=1e-12)


def test_linear_interpolation_between_samples(robot2):
    t = np.array([0.0, 1.0])
    q = np.array([[0.0, 0.0], [1.0, -1.0]])
    frames = build_frames(robot2, (t, q), fps=4)
    expected = build_frames(robot2, (np.array([0.0, 1.0]), np.array([[0.5, -0.5]] * 2)), fps=1)
    np.testing.assert_allclose(frames.transforms[2], expected.transforms[0], atol=1e-12)


def test_overlay_runs_have_their_own_nodes_and_hold_last_pose(robot2):
    long, short = sine(2, duration=2.0), sine(2, duration=1.0, amplitude=-0.5)
    frames = build_frames(robot2, {"pd": long, "gravity only": short}, fps=10)
    n_geom = robot2.visual_model.ngeoms
    assert len(frames.node_paths) == 2 * n_geom
    assert frames.node_paths[n_geom].startswith("/urdfdyn/gravity_only/robot/")
    assert [r.name for r in frames.runs] == ["pd", "gravity only"]
    assert len(frames.times) == 21
    second = frames.transforms[:, n_geom:]
    np.testing.assert_allclose(second[10:], np.broadcast_to(second[10], second[10:].shape),
                               atol=1e-12)
    assert not np.allclose(frames.traces[0], frames.traces[1])


def test_single_sample_gives_one_frame(robot2):
    frames = build_frames(robot2, (np.array([0.0]), np.array([[0.1, 0.2]])), fps=30)
    assert len(frames.times) == 1


@pytest.mark.parametrize("traj, message", [
    ((np.array([0.0, 1.0]), np.zeros((2, 3))), "shape"),
    ((np.array([0.0, 0.0]), np.zeros((2, 2))), "strictly increasing"),
    ((np.array([0.0, np.nan]), np.zeros((2, 2))), "finite"),
    ((np.array([]), np.zeros((0, 2))), "T >= 1"),
    ("nope", "expected a trajectory"),
    ({}, "empty"),
])
def test_bad_trajectories_are_clear_errors(robot2, traj, message):
    with pytest.raises(ud.errors.InvalidInput, match=message):
        build_frames(robot2, traj, fps=30)


@pytest.mark.parametrize("fps", [0, -1, float("nan"), "30"])
def test_bad_fps(robot2, fps):
    with pytest.raises(ud.errors.InvalidInput, match="fps"):
        build_frames(robot2, sine(2), fps=fps)


def test_unknown_ee_frame_lists_frames(robot2):
    with pytest.raises(ud.errors.InvalidInput, match="tip"):
        build_frames(robot2, sine(2), ee_frame="hand")


def test_names_that_collide_as_nodes_are_refused(robot2):
    with pytest.raises(ud.errors.InvalidInput, match="distinct"):
        build_frames(robot2, {"a b": sine(2), "a/b": sine(2)})
