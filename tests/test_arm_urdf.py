"""URDF emission through yourdfpy and recovery with PlanarArm.from_urdf."""

from __future__ import annotations

import dataclasses
import io
import os
import subprocess
import sys

import numpy as np
import pytest
import yourdfpy
from hypothesis import given, settings
from hypothesis import strategies as st

import urdfdyn as ud
from support.strategies import arms
from urdfdyn.model.urdf_text import parse_urdf_text


def _fields(link):
    return np.array([link.mass, link.length, link.inertia, link.com_ratio])


@settings(max_examples=40)
@given(arm=arms())
def test_round_trip_within_1e_12(arm, tmp_path_factory):
    path = arm.write_urdf(tmp_path_factory.mktemp("rt") / "arm.urdf")
    back = ud.PlanarArm.from_urdf(path, gravity=arm.gravity)
    assert back.n_dof == arm.n_dof and back.name == arm.name
    for a, b in zip(arm.links, back.links, strict=True):
        assert np.max(np.abs(_fields(a) - _fields(b)) / np.abs(_fields(a)).clip(1e-300)) <= 1e-12


def test_round_trip_keeps_limits_dynamics_and_radius(tmp_path):
    arm = ud.PlanarArm("limited", [
        ud.Link(mass=1.0, length=0.5, inertia=0.02, lower=-1.5, upper=2.0, effort=12.5,
                velocity=3.0, damping=0.1, friction=0.05, radius=0.04),
        ud.Link(mass=0.5, length=0.3, inertia=0.01)])
    back = ud.PlanarArm.from_urdf(arm.write_urdf(tmp_path / "a.urdf"))
    assert back == arm


def test_emitted_urdf_follows_the_planar_convention():
    arm = ud.PlanarArm.preset("planar_3dof")
    urdf = yourdfpy.URDF.load(__import__("io").BytesIO(arm.to_urdf().encode()),
                              build_scene_graph=False, load_meshes=False)
    joints = {j.name: j for j in urdf.robot.joints}
    for i, link in enumerate(arm.links, start=1):
        joint = joints[f"joint{i}"]
        assert joint.type == "continuous"
        assert np.array_equal(joint.axis, [0.0, -1.0, 0.0])
        body = urdf.link_map[f"link{i}"]
        assert np.allclose(body.inertial.origin[:3, 3], [link.com_ratio * link.length, 0, 0],
                           rtol=0, atol=1e-15)
        I = body.inertial.inertia
        moments = np.linalg.eigvalsh(I)
        assert np.all(moments > 0)
        a, b, c = moments  # triangle inequality: physically realisable
        assert a + b >= c and b + c >= a and a + c >= b
        assert I[1, 1] == link.inertia
        kinds = {("box" if v.geometry.box is not None else "sphere") for v in body.visuals}
        assert kinds == {"box", "sphere"}
        assert joint.limit.effort == link.effort
    assert joints["tip_joint"].type == "fixed"
    colours = {tuple(v.material.color.rgba) for l in urdf.robot.links for v in l.visuals
               if v.name and v.name.endswith("_body")}
    assert len(colours) == 3  # distinct colour per link


def test_positive_q_raises_the_arm():
    """q = 0 along +x; positive q lifts the tip (+z), with gravity −z."""
    import pinocchio as pin

    from urdfdyn.model.robot import from_text
    arm = ud.PlanarArm.preset("planar_2dof")
    robot = from_text(arm.to_urdf())
    data = robot.model.createData()
    tip = robot.model.getFrameId("tip")
    for angles, expected in [((0.0, 0.0), (1.1, 0, 0)), ((0.3, 0.0), (1.1 * np.cos(0.3), 0,
                                                                       1.1 * np.sin(0.3)))]:
        pin.framesForwardKinematics(robot.model, data, robot.q_from_angles(np.array(angles)))
        assert np.allclose(data.oMf[tip].translation, expected, rtol=0, atol=1e-14)
    assert np.array_equal(robot.model.gravity.linear, [0, 0, -9.81])  # Pinocchio's default


def _mutate(text, old, new):
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize("old, new, error, message", [
    ('type="continuous"', 'type="prismatic"', ud.errors.UnsupportedJoint,
     "joint 'joint1' is 'prismatic'"),
    ('<axis xyz="0.0 -1.0 0.0"/>', '<axis xyz="0.0 0.0 1.0"/>', ud.errors.UnsupportedJoint,
     "joint 'joint1' axis"),
    ('<origin xyz="0.6 0.0 0.0" rpy="0.0 -0.0 0.0"/>', '<origin xyz="0.6 0.1 0.0"/>',
     ud.errors.InvalidUrdf, "joint 'joint2' origin is offset"),
    ('<origin xyz="0.6 0.0 0.0" rpy="0.0 -0.0 0.0"/>', '<origin xyz="0.6 0 0" rpy="0.2 0 0"/>',
     ud.errors.InvalidUrdf, "joint 'joint2' origin is rotated"),
])
def test_not_a_planar_chain(tmp_path, old, new, error, message):
    path = tmp_path / "bad.urdf"
    path.write_text(_mutate(ud.PlanarArm.preset("planar_2dof").to_urdf(), old, new))
    with pytest.raises(error, match=message) as info:
        ud.PlanarArm.from_urdf(path)
    import re
    assert re.search(re.escape(str(path)) + r":\d+: not a urdfdyn planar chain", str(info.value))
    assert info.value.path == str(path) and info.value.line is not None
    assert f":{info.value.line}: " in str(info.value)


def test_branching_tree_is_rejected(tmp_path):
    text = ud.PlanarArm.preset("planar_2dof").to_urdf()
    extra = ('<link name="extra"/><joint name="branch" type="fixed"><parent link="link1"/>'
             '<child link="extra"/></joint></robot>')
    path = tmp_path / "tree.urdf"
    path.write_text(text.replace("</robot>", extra))
    with pytest.raises(ud.errors.InvalidUrdf, match="link 'link1' has 2 child joints"):
        ud.PlanarArm.from_urdf(path)


def test_missing_inertial_is_rejected(tmp_path):
    import re
    text = ud.PlanarArm.preset("planar_2dof").to_urdf()
    text = re.sub(r'(<link name="link2">)\s*<inertial>.*?</inertial>', r"\1", text, flags=re.S)
    path = tmp_path / "noinertial.urdf"
    path.write_text(text)
    with pytest.raises(ud.errors.InvalidUrdf, match="link 'link2' .* has no <inertial>"):
        ud.PlanarArm.from_urdf(path)


EMIT_RTOL = 1e-12
"""Relative tolerance of emitted numbers read back by yourdfpy (the emitter prints repr floats,
so they come back exactly; the slack only allows a different float printer)."""


@st.composite
def limited_arms(draw):
    """Random arms with random position limits, effort/velocity limits, damping and friction."""
    base = draw(arms(max_dof=5))
    unit = st.floats(0.0, 1.0, allow_nan=False)
    links = []
    for link in base.links:
        extra = {}
        if draw(st.booleans()):
            lower = -3.0 * draw(unit) - 0.01
            extra.update(lower=lower, upper=lower + 0.02 + 6.0 * draw(unit))
        if draw(st.booleans()):
            extra.update(effort=0.5 + 50.0 * draw(unit), velocity=0.5 + 20.0 * draw(unit))
        if draw(st.booleans()):
            extra.update(damping=draw(unit), friction=draw(unit))
        links.append(dataclasses.replace(link, **extra))
    return base.with_links(links)


def _close(a, b) -> bool:
    return abs(a - b) <= EMIT_RTOL * max(abs(a), abs(b), 1e-300)


@settings(max_examples=40, deadline=None)
@given(arm=limited_arms())
def test_emitted_urdf_carries_every_number(arm):
    """Emit, parse with yourdfpy (not urdfdyn's reader), compare every mass, length, COM,
    inertia tensor, limit, damping and friction within EMIT_RTOL."""
    urdf = yourdfpy.URDF.load(io.BytesIO(arm.to_urdf().encode()), build_scene_graph=False,
                              load_meshes=False)
    joints = {j.name: j for j in urdf.robot.joints}
    offsets = [0.0] + [link.length for link in arm.links]
    for i, link in enumerate(arm.links, start=1):
        joint, body = joints[f"joint{i}"], urdf.link_map[f"link{i}"]
        assert _close(joint.origin[0, 3], offsets[i - 1])
        nxt = joints[f"joint{i + 1}"] if i < arm.n_dof else joints["tip_joint"]
        assert _close(nxt.origin[0, 3], link.length)                       # the link's length
        assert _close(body.inertial.mass, link.mass)
        assert _close(body.inertial.origin[0, 3], link.com_ratio * link.length)
        expected = np.diag([0.1 * link.inertia, link.inertia, link.inertia])
        assert np.all(np.abs(body.inertial.inertia - expected) <= EMIT_RTOL * link.inertia)
        assert joint.type == ("continuous" if link.continuous else "revolute")
        if link.continuous:
            assert joint.limit is None or joint.limit.lower is None
        else:
            assert _close(joint.limit.lower, link.lower) and _close(joint.limit.upper, link.upper)
        for name in ("effort", "velocity"):
            value = getattr(link, name)
            got = getattr(joint.limit, name) if joint.limit is not None else None
            assert (got in (None, 0.0)) if value is None else _close(got, value)
        if link.damping or link.friction:   # yourdfpy 0.0.5x keeps <dynamics> values as text
            assert _close(float(joint.dynamics.damping), link.damping)
            assert _close(float(joint.dynamics.friction), link.friction)
        else:
            assert joint.dynamics is None


def test_emission_is_the_same_bytes_in_another_process():
    """Another interpreter (other hash seed) emits the same bytes, and they pass the screen."""
    arm = ud.PlanarArm.preset("planar_4dof")
    code = ("import sys, urdfdyn as ud; "
            "sys.stdout.write(ud.PlanarArm.preset('planar_4dof').to_urdf())")
    env = {**os.environ, "PYTHONHASHSEED": "12345",
           "PYTHONPATH": os.pathsep.join(sys.path)}
    other = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True).stdout
    assert other == arm.to_urdf()
    parse_urdf_text(other)  # the emitted text passes urdfdyn's own strict screen


