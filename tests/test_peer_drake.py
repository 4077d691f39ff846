"""The Drake peer adapter: Pinocchio's numbers as intended; each Drake behaviour as loaded.

Tolerances: Drake and Pinocchio compute the same rigid-body quantities with different recursive
algorithms in double precision; on these models they agree to ~1e-14 relative, so 1e-9 relative
(to max(1, |reference|)) leaves margin and still catches any convention slip (a missed rotation,
a wrong sign or velocity order gives O(1) errors). Each plant is built once per module.
"""

from __future__ import annotations

import glob
import math
import os

import numpy as np
import pytest

pytest.importorskip("pydrake")

import urdfdyn as ud  # noqa: E402
from support.floating import FLOATING_URDF  # noqa: E402
from support.urdfgen import random_tree_urdf  # noqa: E402
from urdfdyn.audit.peers import get_peers  # noqa: E402
from urdfdyn.audit.peers.drake import PEER  # noqa: E402

REL = 1e-9
"""Relative tolerance of Drake vs Pinocchio (see the module docstring)."""

CONVERSION_REL = 1e-10
"""The floating-base conversion's tolerance: exact up to rounding (~1e-14 seen), so 1e-10."""

WATER = 1000.0
"""Drake's substitute density [kg/m³]."""

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

BAD_URDF = """<?xml version="1.0"?>
<robot name="bad">
  <link name="base">
    <inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="massless">
    <inertial><origin xyz="0.1 0 0"/><mass value="0"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="flat">
    <inertial><origin xyz="0.2 0.05 0" rpy="0.3 0.2 0.1"/><mass value="1.5"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0.001" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="empty"/>
  <link name="tip">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.002" iyy="0.003" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="massless"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="massless"/><child link="flat"/>
    <origin xyz="0.3 0 0" rpy="0.1 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="j3" type="revolute"><parent link="flat"/><child link="empty"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
    <dynamics damping="0.7"/></joint>
  <joint name="j4" type="fixed"><parent link="empty"/><child link="tip"/>
    <origin xyz="0.1 0 0"/></joint>
</robot>
"""
"""Link `massless`: mass 0 with a tensor; `flat`: A + B < C; `empty`: no inertial; j3 is damped."""


def line_of(text, needle):
    """The 1-based line of the first ``needle`` in ``text``."""
    return text[:text.index(needle)].count("\n") + 1


MASS0_LINE = line_of(BAD_URDF, '<inertial><origin xyz="0.1 0 0"/><mass value="0"/>')
TRIANGLE_LINE = line_of(BAD_URDF, '<inertial><origin xyz="0.2 0.05 0"')
DAMPING_LINE = line_of(BAD_URDF, '<dynamics damping="0.7"/>')
# the fix names the <inertia> element it rewrites (the audit's findings name the same line);
# Drake's own warnings name the <inertial> line above it
MASS0_TENSOR_LINE = line_of(BAD_URDF, '<inertia ixx="0.01" iyy="0.02"')
TRIANGLE_TENSOR_LINE = line_of(BAD_URDF, '<inertia ixx="0.01" iyy="0.01" izz="0.05"')
BASE_LINE = line_of(BAD_URDF, '<link name="base">')


def reference(robot, q, dq, ddq, tau):
    """urdfdyn's reference (PinocchioDynamics): M, g, C·dq, τ, ddq at Pinocchio's ``q`` (nq)."""
    dyn = ud.PinocchioDynamics(robot)
    g = dyn.gravity_vector(q)
    return (dyn.mass_matrix(q), g, dyn.bias_forces(q, dq) - g, dyn.inverse_dynamics(q, dq, ddq),
            dyn.forward_dynamics(q, dq, tau))


def states(robot, rng, n=4):
    """Random (Pinocchio q, dq, ddq, tau); floating poses within ±1.5 m / rad."""
    for _ in range(n):
        q = robot.q_from_angles(rng.uniform(-1.5, 1.5, robot.nv))
        yield (q, *(rng.uniform(-2.0, 2.0, robot.nv) for _ in range(3)))


def assert_matches(model, robot, rng, *, skip=(), rel=REL):
    """Every quantity of ``model`` equals Pinocchio's to ``rel``, at random states."""
    for q, dq, ddq, tau in states(robot, rng):
        got = model.quantities(q, dq, ddq, tau)
        want = reference(robot, q, dq, ddq, tau)
        for name, expected in zip(("M", "g", "Cdq", "tau", "ddq"), want, strict=True):
            if name in skip:
                continue
            value = getattr(got, name)
            scale = max(1.0, float(np.abs(expected).max()))
            assert np.abs(value - expected).max() <= rel * scale, (name, value, expected)


def write(folder, name, text):
    path = folder / name
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("drake")


@pytest.fixture(scope="module")
def bad(folder):
    """BAD_URDF in both readings, its fixed copy as loaded, and the urdfdyn robots."""
    path = write(folder, "bad.urdf", BAD_URDF)
    text, changes = PEER.fix(BAD_URDF)
    fixed = write(folder, "bad.drake.urdf", text)
    return {"loaded": PEER.load(path, "as-loaded", floating=False),
            "intended": PEER.load(path, "as-intended", floating=False),
            "fixed": PEER.load(fixed, "as-loaded", floating=False),
            "robot": ud.load(path, geometry=False), "fixed_robot": ud.load(fixed, geometry=False),
            "changes": changes, "text": text}


def test_available_and_registered():
    assert PEER.available() is None
    assert get_peers(["drake"]) == [PEER]


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(ROOT, "urdf", "planar_*.urdf"))))
def test_planar_as_intended_equals_pinocchio(path):
    model = PEER.load(path, "as-intended", floating=False)
    robot = ud.load(path, geometry=False)
    assert model.joint_names == robot.joint_names and not model.floating
    assert_matches(model, robot, np.random.default_rng(1))


@pytest.mark.parametrize("floating", [False, True])
def test_random_tree_equals_pinocchio(folder, floating):
    """A 3-D tree with tilted inertias, fixed joints, continuous and prismatic joints."""
    path = write(folder, "tree.urdf", random_tree_urdf(np.random.default_rng(7), 6, 2))
    model = PEER.load(path, "as-intended", floating=floating)
    robot = ud.load(path, geometry=False, floating_base=floating)
    assert model.floating is floating
    assert_matches(model, robot, np.random.default_rng(2), rel=CONVERSION_REL)


def test_floating_robot_equals_pinocchio(folder):
    """Base pose, base velocity (v, ω in the root frame) and base forces all converted."""
    path = write(folder, "floater.urdf", FLOATING_URDF)
    model = PEER.load(path, "as-intended", floating=True)
    robot = ud.load(path, geometry=False, floating_base=True)
    assert_matches(model, robot, np.random.default_rng(3), rel=CONVERSION_REL)
    # the interface's own form: (x y z qx qy qz qw, joint angles) gives the same numbers
    q, dq, ddq, tau = next(states(robot, np.random.default_rng(4), 1))
    short = np.concatenate([q[:7], robot.angles_from_q(q)[6:]])
    a, b = model.quantities(q, dq, ddq, tau), model.quantities(short, dq, ddq, tau)
    assert np.array_equal(a.M, b.M) and np.array_equal(a.tau, b.tau)


@pytest.mark.parametrize(("name", "floating"), [("ur5", False), ("solo12", True)])
def test_example_robot_data(name, floating):
    robot = ud.load(name, geometry=False)
    assert robot.floating_base is floating
    model = PEER.load(robot.urdf.path, "as-intended", floating=floating)
    assert_matches(model, robot, np.random.default_rng(5), rel=CONVERSION_REL)


def test_as_loaded_leaves_the_root_free(bad):
    loaded, robot = bad["loaded"], bad["robot"]
    assert loaded.floating and loaded.root_left_free and loaded.root_link == "base"
    assert "drake-free-root" in {e.code for e in loaded.explanations}
    assert not bad["intended"].floating
    # held at the origin, the joint block is the welded one; forward dynamics lets it fall
    intended = bad["intended"]
    q, dq, ddq, tau = next(states(robot, np.random.default_rng(6), 1))
    a, b = loaded.quantities(q, dq, ddq, tau), intended.quantities(q, dq, ddq, tau)
    for name in ("M", "g", "Cdq"):   # same tree, same substitutions (tau: damping, see below)
        assert np.allclose(getattr(a, name), getattr(b, name), rtol=REL, atol=REL), name
    assert a.ddq is not None and b.ddq is not None
    assert np.abs(a.ddq - b.ddq).max() > 1e-3 * np.abs(b.ddq).max()   # O(1) apart, not rounding


def _body(model, link):
    body = model.plant.GetBodyByName(link)
    inertia = body.default_spatial_inertia()
    return body.default_mass(), inertia.Shift(inertia.get_com()).CalcRotationalInertia()


def _water_sphere_moment(mass):
    radius = (3.0 * mass / (4.0 * math.pi * WATER)) ** (1.0 / 3.0)
    return 0.4 * mass * radius**2


@pytest.mark.parametrize("reading", ["loaded", "intended"])
def test_mass_zero_with_tensor_becomes_a_1kg_sphere(bad, reading):
    model = bad[reading]
    mass, central = _body(model, "massless")
    assert mass == pytest.approx(1.0, rel=1e-12)   # Drake's 1 kg, to rounding
    want = _water_sphere_moment(1.0) * np.eye(3)
    assert np.allclose(central.CopyToFullMatrix3(), want, rtol=1e-9, atol=1e-15)
    found = [e for e in model.explanations if e.code == "drake-zero-mass-sphere"]
    assert [e.link for e in found] == ["massless"] and f"line {MASS0_LINE})" in found[0].message
    assert any("mass > 0" in w for w in model.warnings)


def test_triangle_violation_becomes_a_sphere_of_the_same_mass(bad):
    mass, central = _body(bad["loaded"], "flat")
    assert mass == pytest.approx(1.5, rel=1e-12)
    want = _water_sphere_moment(1.5) * np.eye(3)
    assert np.allclose(central.CopyToFullMatrix3(), want, rtol=1e-9, atol=1e-15)
    found = [e for e in bad["loaded"].explanations if e.code == "drake-triangle-sphere"]
    assert [e.link for e in found] == ["flat"] and f"line {TRIANGLE_LINE})" in found[0].message
    assert any("triangle inequality" in w for w in bad["loaded"].warnings)


def test_missing_inertial_is_massless_in_drake(bad):
    mass, central = _body(bad["loaded"], "empty")
    assert mass == 0.0 and not np.any(central.CopyToFullMatrix3())


def test_damping_is_kept_as_loaded_and_dropped_as_intended(bad):
    loaded = bad["loaded"]
    assert [(e.joint, e.code) for e in loaded.explanations if e.joint] == \
        [("j3", "drake-joint-damping")]
    robot = bad["robot"]
    q, dq, ddq, tau = next(states(robot, np.random.default_rng(8), 1))
    a, b = loaded.quantities(q, dq, ddq, tau), bad["intended"].quantities(q, dq, ddq, tau)
    j3 = robot.joint_names.index("j3")
    extra = np.zeros(robot.nv)
    extra[j3] = 0.7 * dq[j3]                       # Drake's damping torque
    assert np.allclose(a.tau - b.tau, extra, rtol=REL, atol=REL)


def test_fix_removes_every_behaviour(bad):
    changes = bad["changes"]
    assert [c.split(":")[0] for c in changes] == \
        [f"line {MASS0_TENSOR_LINE}", f"line {TRIANGLE_TENSOR_LINE}", f"line {DAMPING_LINE}",
         f"line {BASE_LINE}"]
    for change, name in zip(changes, ("'massless'", "'flat'", "'j3'", "'base'"), strict=True):
        assert name in change
    fixed = bad["fixed"]
    assert not fixed.floating and not fixed.warnings and not fixed.explanations
    # as loaded (no weld, no option), Drake now reads the copy as Pinocchio reads it
    assert fixed.total_mass == pytest.approx(2 + 1.5 + 0.5, rel=1e-12)
    assert_matches(fixed, bad["fixed_robot"], np.random.default_rng(9))


def test_fix_keeps_a_clean_or_floating_file(bad):
    again, changes = PEER.fix(bad["text"])
    assert changes == [] and again == bad["text"]
    floating_text, changes = PEER.fix(FLOATING_URDF, floating=True)
    assert changes == [] and floating_text == FLOATING_URDF


def test_mimic_joints_are_coupled(folder):
    text = BAD_URDF.replace('<dynamics damping="0.7"/>',
                            '<mimic joint="j1" multiplier="-1.5" offset="0.2"/>')
    fixed, _ = PEER.fix(text)
    path = write(folder, "mimic.urdf", fixed)
    model = PEER.load(path, "as-intended", floating=False, mimic="coupled")
    robot = ud.load(path, geometry=False)
    assert "j3" not in model.joint_names and any("j3" in n for n in model.notes)
    assert_matches(model, robot, np.random.default_rng(10))
    # the audit's default: every mimic joint a joint of its own, in Drake as in urdfdyn
    model = PEER.load(path, "as-intended", floating=False)
    robot = ud.load(path, geometry=False, mimic="independent")
    assert model.joint_names == robot.joint_names and model.constrained
    assert "drake-mimic-continuous" in {e.code for e in model.explanations}
    assert_matches(model, robot, np.random.default_rng(11))


ROD_URDF = BAD_URDF.replace(
    '<inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0.001" ixz="0" iyz="0"/>',
    '<inertia ixx="1.5e-6" iyy="1.5e-6" izz="0" ixy="1.5e-6" ixz="0" iyz="0"/>')
"""`flat` made rod-like (principal moments 0, 0, 3e-6 up to eigen-noise): A + B < C too."""


def test_rod_like_tensor_is_fixed(folder):
    path = write(folder, "rod.urdf", ROD_URDF)
    loaded = PEER.load(path, "as-intended", floating=False)
    assert [e.link for e in loaded.explanations if e.code == "drake-triangle-sphere"] == ["flat"]
    text, changes = PEER.fix(ROD_URDF)
    assert any("'flat'" in c and "triangle" in c for c in changes)
    fixed = write(folder, "rod.drake.urdf", text)
    model = PEER.load(fixed, "as-loaded", floating=False)
    assert not model.warnings and not model.explanations
    assert_matches(model, ud.load(fixed, geometry=False), np.random.default_rng(12))


def test_a_world_link_in_the_file_is_welded_by_drake(bad, folder):
    path = write(folder, "world.urdf", bad["text"])   # the fixed copy has a world link
    model = PEER.load(path, "as-loaded", floating=False)
    assert not model.floating and not model.root_left_free
    again, changes = PEER.fix(bad["text"])
    assert changes == [] and again.count('name="world"') == 1


def test_an_absent_drake_is_reported_not_raised(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pydrake.multibody.plant", None)   # import now fails
    reason = PEER.available()
    assert reason is not None and "pip install urdfdyn[peers]" in reason


REFUSED_URDF = BAD_URDF.replace(
    '<origin xyz="0.1 0 0"/></joint>',
    '<origin xyz="0.1 0 0"/>\n    <mimic joint="j1"/></joint>\n'
    '  <transmission name="t_gone"><type>transmission_interface/SimpleTransmission</type>\n'
    '    <joint name="gone"/><actuator name="m"/></transmission>')
"""A <mimic> on the fixed joint j4 and a <transmission> of an undefined joint: Drake refuses."""


def test_elements_drake_refuses(folder):
    from urdfdyn.errors import InvalidModel

    assert REFUSED_URDF.count("<mimic") == 1 and "t_gone" in REFUSED_URDF
    path = write(folder, "refused.urdf", REFUSED_URDF)
    with pytest.raises(InvalidModel, match="Drake cannot read it"):
        PEER.load(path, "as-loaded", floating=False)
    robot = ud.load(path, geometry=False, mimic="independent")
    intended = PEER.load(path, "as-intended", floating=False)
    assert sum("removed" in n for n in intended.notes) == 2
    assert {e.link for e in intended.explanations} == {"massless", "flat"}
    # the dropped elements leave every other line where it was
    from lxml import etree

    from urdfdyn.audit.peers._drake_fix import drop_refused_elements
    from urdfdyn.model.urdf_text import parse_urdf_text

    marked = REFUSED_URDF.replace("</robot>", '<material name="end"/>\n</robot>')
    root = parse_urdf_text(marked).root
    drop_refused_elements(root)
    after = '<?xml version="1.0"?>\n' + etree.tostring(root, encoding="unicode")
    assert "t_gone" not in after and line_of(after, '"end"') == line_of(marked, '"end"')
    text, changes = PEER.fix(REFUSED_URDF)
    assert sum("removed" in c for c in changes) == 2
    fixed = write(folder, "refused.drake.urdf", text)
    model = PEER.load(fixed, "as-loaded", floating=False)
    assert_matches(model, ud.load(fixed, geometry=False), np.random.default_rng(13))
    assert robot.joint_names == model.joint_names


def test_base_velocity_map_is_a_rotation_per_block():
    """J maps (v, ω) in the root frame to (ω, v) in the world: orthogonal, det +1 per block."""
    from urdfdyn.audit.peers._drake_convert import CoordinateMap

    rng = np.random.default_rng(14)
    cmap = CoordinateMap(nq=9, nv=8, joints=((7, 6), (8, 7)), base=(0, 0), urdfdyn_floating=True)
    quat = rng.normal(size=4)
    q = np.concatenate([rng.normal(size=3), quat / np.linalg.norm(quat), rng.normal(size=2)])
    J = cmap.jacobian(q)
    assert np.allclose(J.T @ J, np.eye(8), atol=1e-14)   # orthogonal to rounding
    R = J[0:3, 3:6]
    assert np.array_equal(R, J[3:6, 0:3]) and np.isclose(np.linalg.det(R), 1.0, atol=1e-14)
    drake_q = cmap.positions(q)
    assert np.array_equal(drake_q[:4], q[[6, 3, 4, 5]]) and np.array_equal(drake_q[4:7], q[:3])


@pytest.mark.parametrize("floating", [False, True])
def test_cli_fix_for_drake_keeps_the_base(folder, capsys, floating):
    """A fixed base gains a welded `world` link; a floating one (--floating-base) does not."""
    from urdfdyn.cli.main import main

    path = write(folder, f"cli_{floating}.urdf", FLOATING_URDF)
    out = folder / f"cli_{floating}.drake.urdf"
    base = ["--floating-base"] if floating else []
    assert main(["audit", path, *base, "--fix-for", "drake", "-o", str(out), "--samples", "3"]) == 0
    assert ('name="world"' in out.read_text()) is not floating   # exit 0: the copy's audit passed
    assert str(out) in capsys.readouterr().out
