"""The MuJoCo peer: as-intended equals Pinocchio; each MuJoCo importer behaviour reproduced on a
tiny URDF in the as-loaded reading, explained, and gone after ``fix()``.

Tolerances: 1e-9 relative to the largest entry of each quantity (MuJoCo and Pinocchio both compute
in double precision with O(n) recursions; observed agreement ~1e-14, the margin covers ill-
conditioned M in ddq). A behaviour "changes" a quantity when the relative difference is > 1e-3
(each tiny URDF is built so the behaviour moves it by >= 1 %).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import urdfdyn as ud
from support.floating import FLOATING_URDF
from support.urdfgen import random_tree_urdf

mujoco = pytest.importorskip("mujoco")

from urdfdyn.audit.peers import get_peers  # noqa: E402
from urdfdyn.audit.peers.mujoco import PEER  # noqa: E402
from urdfdyn.engines.pinocchio import PinocchioDynamics  # noqa: E402
from urdfdyn.errors import EngineError, InvalidInput  # noqa: E402

TOL = 1e-9
KEYS = ("M", "g", "Cdq", "tau", "ddq")


def _states(robot, rng, count=3):
    """(q as the peers get it, Pinocchio's configuration, dq, ddq) for ``count`` states."""
    base = 6 if robot.floating_base else 0
    out = []
    for _ in range(count):
        angles = rng.uniform(-1.0, 1.0, robot.nv - base)
        dq, ddq = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        if base:
            quat = rng.normal(size=4)
            quat /= np.linalg.norm(quat)
            q_peer = np.concatenate([rng.uniform(-1, 1, 3), quat, angles])
            cfg = robot.q_from_angles(np.concatenate([np.zeros(6), angles]))
            cfg[:7] = q_peer[:7]
        else:
            q_peer, cfg = angles, robot.q_from_angles(angles)
        out.append((q_peer, cfg, dq, ddq))
    return out


def _errors(path, reading, rng, *, floating=False, ref_path=None, count=3):
    """Largest relative difference per quantity, MuJoCo (``path``) vs Pinocchio (``ref_path``)."""
    robot = ud.load(ref_path or path, floating_base=floating, geometry=False)
    engine = PinocchioDynamics(robot)
    model = PEER.load(str(path), reading, floating=floating)
    assert set(model.joint_names) == set(robot.joint_names) - {"root_joint"}
    worst = dict.fromkeys(KEYS, 0.0)
    for q_peer, cfg, dq, ddq in _states(robot, rng, count):
        tau = engine.inverse_dynamics(cfg, dq, ddq)
        want = {"M": engine.mass_matrix(cfg), "g": engine.gravity_vector(cfg),
                "Cdq": engine.coriolis_matrix(cfg, dq) @ dq, "tau": tau, "ddq": ddq}
        got = model.quantities(q_peer, dq, ddq, tau)
        for key in KEYS:
            scale = max(1.0, float(np.max(np.abs(want[key]))))
            err = float(np.max(np.abs(getattr(got, key) - want[key]))) / scale
            worst[key] = max(worst[key], err)
    mass = sum(robot.model.inertias[i].mass for i in range(robot.model.njoints))
    worst["mass"] = abs(model.total_mass - mass) / mass
    return worst, model


def _write(tmp_path, text, name="robot.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _fixed(tmp_path, path, floating=False):
    text, changes = PEER.fix(path.read_text(), floating=floating)
    return _write(tmp_path, text, "fixed.urdf"), changes


def test_registered_and_reports_absence(monkeypatch):
    assert get_peers(["mujoco"]) == [PEER]
    assert PEER.available() is None
    monkeypatch.setitem(sys.modules, "mujoco", None)   # import mujoco -> ImportError
    assert "pip install urdfdyn[peers]" in PEER.available()


def test_unknown_reading_names_the_choices(tmp_path):
    with pytest.raises(InvalidInput, match="as-loaded, as-intended"):
        PEER.load("urdf/planar_2dof.urdf", "literal", floating=False)


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_as_intended_equals_pinocchio_on_planar_arms(n):
    worst, _ = _errors(f"urdf/planar_{n}dof.urdf", "as-intended", np.random.default_rng(n))
    assert max(worst.values()) < TOL, worst


@pytest.mark.parametrize("seed", [0, 1])
def test_as_intended_equals_pinocchio_on_random_trees(tmp_path, seed):
    rng = np.random.default_rng(seed)
    path = _write(tmp_path, random_tree_urdf(rng, 6, 3))
    worst, _ = _errors(path, "as-intended", rng)
    assert max(worst.values()) < TOL, worst


def test_as_intended_equals_pinocchio_on_ur5():
    worst, model = _errors("ur5", "as-intended", np.random.default_rng(5))
    assert max(worst.values()) < TOL, worst
    assert any("dropped" in w for w in model.warnings)


_ROOT_INERTIAL = """<link name="base"><inertial><origin xyz="0.01 0.02 -0.03" rpy="0.1 0.2 0.3"/>
    <mass value="3"/><inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.04" iyz="0.002" izz="0.03"/>
  </inertial></link>"""


def test_massless_floating_root_refused_then_regularised(tmp_path):
    rng = np.random.default_rng(12)
    path = _write(tmp_path, random_tree_urdf(rng, 4, 1))
    with pytest.raises(EngineError, match="moving bodies") as info:
        PEER.load(str(path), "as-intended", floating=True)
    assert info.value.link == "base"
    fixed, changes = _fixed(tmp_path, path, floating=True)
    assert any("'base'" in c and "1e-12" in c for c in changes)
    # with a fixed base the same root is welded: left massless (review of issue 14)
    assert not any("'base'" in c and "1e-12" in c for c in PEER.fix(path.read_text())[1])
    worst, _ = _errors(fixed, "as-intended", rng, floating=True, ref_path=path)
    assert max(worst.values()) < TOL, worst


@pytest.mark.parametrize("source", ["floater", "random", "solo12"])
def test_floating_base_conversion_is_exact(tmp_path, source):
    """The free joint's (p, w x y z, world ṗ, body ω) <-> Pinocchio's (p, x y z w, local v, ω)
    to 1e-10 on every quantity, including the base rows and columns of M."""
    rng = np.random.default_rng(11)
    if source == "floater":
        path = _write(tmp_path, FLOATING_URDF)
    elif source == "random":   # a massive root: MuJoCo refuses a massless free body
        text = random_tree_urdf(rng, 5, 2).replace('<link name="base"/>', _ROOT_INERTIAL)
        path = _write(tmp_path, text)
    else:
        path = "solo12"
    worst, model = _errors(path, "as-intended", rng, floating=True, count=4)
    assert model.floating
    assert max(worst.values()) < 1e-10, worst


def test_as_loaded_welds_the_root_and_fuses_it_into_the_world(tmp_path):
    """MuJoCo's importer gives the root no joint: without a free joint the model is fixed."""
    path = _write(tmp_path, FLOATING_URDF)
    model = PEER.load(str(path), "as-loaded", floating=False)
    assert model.model.nv == 3 and not model.floating
    codes = {(e.code, e.link) for e in model.explanations}
    assert ("mujoco-world-fused", "torso") in codes


TWO = """<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>{l1}
  </link>
  <link name="l2">{l2}
  </link>
  <link name="l3">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>{l3}
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/>{dyn}</joint>
  <joint name="j2" type="{j2}"><parent link="l1"/><child link="l2"/>
    <origin xyz="{off} 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="{off} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>
"""
L2 = """
    <inertial><origin xyz="0.05 0 0"/><mass value="0.8"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/></inertial>"""
BOX = '\n    <collision><geometry><box size="0.3 0.3 0.3"/></geometry></collision>'


def _tiny(**kw):
    parts = {"l1": "", "l2": L2, "l3": "", "dyn": "", "j2": "revolute", "off": "0.4"}
    parts.update(kw)
    return TWO.format(**parts)


def _behaviour(tmp_path, text, code, changed, *, field="link", name=None):
    """As-loaded: ``changed`` quantities move > 1e-3 and ``code`` explains it; after fix(): all
    quantities within TOL, in the as-loaded reading. Returns fix()'s changes."""
    path = _write(tmp_path, text)
    worst, model = _errors(path, "as-loaded", np.random.default_rng(7))
    assert all(worst[k] > 1e-3 for k in changed), worst
    found = [e for e in model.explanations if e.code == code]
    assert found and (name is None or getattr(found[0], field) == name), model.explanations
    fixed, changes = _fixed(tmp_path, path)
    worst, model = _errors(fixed, "as-loaded", np.random.default_rng(7), ref_path=path)
    assert max(worst.values()) < TOL, worst
    assert not [e for e in model.explanations if e.code == code]
    return changes


def test_fusestatic_drops_a_mass0_tensor_and_fix_keeps_it(tmp_path):
    l2 = ('\n    <inertial><mass value="0"/>'
          '<inertia ixx="0.03" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.05"/></inertial>')
    text = _tiny(l2=l2, j2="fixed")
    changes = _behaviour(tmp_path, text, "mujoco-fusestatic-mass0", ("M", "tau"), name="l2")
    assert any('fusestatic="false"' in c for c in changes)


def test_damping_and_friction_enter_inverse_dynamics_until_fixed(tmp_path):
    text = _tiny(dyn='\n    <dynamics damping="2.0" friction="1.5"/>')
    path = _write(tmp_path, text)
    _, model = _errors(path, "as-loaded", np.random.default_rng(3))
    assert {"mujoco-damping", "mujoco-frictionloss"} <= {e.code for e in model.explanations}
    changes = _behaviour(tmp_path, text, "mujoco-damping", ("tau",), field="joint", name="j1")
    assert any("'j1'" in c and "damping" in c and "line" in c for c in changes)
    assert any("'j1'" in c and "friction" in c for c in changes)


def test_contacts_between_non_adjacent_links_until_fixed(tmp_path):
    text = _tiny(l1=BOX, l3=BOX, off="0.05")
    changes = _behaviour(tmp_path, text, "mujoco-contacts", ("tau",))
    # moving links l1 and l3 collide: contacts off, every <collision> kept (test_peer_mujoco_rules
    # has a base welded to the world, whose geometry alone is removed)
    assert any('contact="disable"' in c and "'l1'-'l3'" in c for c in changes), changes
    assert PEER.fix(text)[0].count("<collision>") == 2


def test_inertia_from_geometry_for_a_link_without_inertial_until_fixed(tmp_path):
    text = _tiny(l2=BOX)   # l2: no <inertial> (massless in URDF), a 0.3 m box -> 27 kg in MuJoCo
    changes = _behaviour(tmp_path, text, "mujoco-inertiafromgeom", ("M", "g"), name="l2")
    assert any("'l2'" in c and "<inertial>" in c for c in changes)


@pytest.mark.parametrize("moments, j2", [("0 0.01 0.01", "revolute"), ("0 0 0", "revolute"),
                                         ("0 0.01 0.01", "fixed")],
                         ids=["rod", "point", "welded-rod"])
def test_singular_inertia_refused_then_regularised(tmp_path, moments, j2):
    ixx, iyy, izz = moments.split()
    l2 = (f'\n    <inertial><origin xyz="0.05 0 0"/><mass value="0.8"/><inertia ixx="{ixx}" '
          f'ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>')
    path = _write(tmp_path, _tiny(l2=l2, j2=j2))
    with pytest.raises(EngineError, match="MuJoCo refused") as info:
        PEER.load(str(path), "as-intended", floating=False)
    assert info.value.link == "l2"
    assert "(line " in str(info.value) and "--fix-for mujoco" in str(info.value)
    fixed, changes = _fixed(tmp_path, path)
    assert any("'l2'" in c and "1e-12" in c for c in changes)
    for reading in ("as-loaded", "as-intended"):
        worst, _ = _errors(fixed, reading, np.random.default_rng(2), ref_path=path)
        assert max(worst.values()) < TOL, worst


def test_triangle_violation_is_reported_not_changed(tmp_path):
    l2 = ('\n    <inertial><mass value="0.8"/>'
          '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/></inertial>')
    text, changes = PEER.fix(_tiny(l2=l2))
    assert any("A + B >= C" in c and "'l2'" in c for c in changes)
    assert 'izz="0.05"' in text


def test_singular_tensor_violating_the_triangle_is_reported_not_regularised():
    """All six entries 1e-6 (anymal's, hyq's base): principal moments (0, 0, 3e-6), no body."""
    l2 = ('\n    <inertial><mass value="1e-6"/><inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" '
          'iyy="1e-6" iyz="1e-6" izz="1e-6"/></inertial>')
    text, changes = PEER.fix(_tiny(l2=l2))
    assert any("A + B >= C" in c and "'l2'" in c and "NOT changed" in c for c in changes)
    assert not any("raised" in c and "'l2'" in c for c in changes)
    assert 'ixy="1e-6"' in text


def test_fixed_copy_keeps_urdfdyn_dynamics(tmp_path):
    """fix() changes nothing Pinocchio reads beyond the stated regularisation."""
    rng = np.random.default_rng(4)
    path = _write(tmp_path, random_tree_urdf(rng, 5, 3))
    fixed, _ = _fixed(tmp_path, path)
    a = ud.load(path, geometry=False)
    b = ud.load(fixed, geometry=False)
    engines = PinocchioDynamics(a), PinocchioDynamics(b)
    q = a.q_from_angles(rng.uniform(-1, 1, a.nv))
    assert a.joint_names == b.joint_names
    np.testing.assert_allclose(engines[0].mass_matrix(q), engines[1].mass_matrix(q),
                               rtol=0, atol=1e-12)   # same numbers in the text, same model


def test_mimic_becomes_an_equality_constraint_as_loaded(tmp_path):
    """MuJoCo couples a <mimic> joint by an equality; the audit compares independent joints."""
    text = _tiny().replace('<axis xyz="0 0 1"/>',
                           '<axis xyz="0 0 1"/><mimic joint="j2" multiplier="1"/>')
    path = _write(tmp_path, text)
    model = PEER.load(str(path), "as-loaded", floating=False)
    assert ("mujoco-mimic-equality", "j3") in {(e.code, e.joint) for e in model.explanations}
    assert set(model.joint_names) == {"j1", "j2", "j3"}
    robot = ud.load(path, geometry=False, mimic="independent")
    engine = PinocchioDynamics(robot)
    q, dq, ddq = np.array([0.3, -0.2, 0.5]), np.array([0.1, 0.4, -0.3]), np.ones(3)
    tau = engine.inverse_dynamics(q, dq, ddq)
    loaded = model.quantities(q, dq, ddq, tau)
    intended = PEER.load(str(path), "as-intended", floating=False).quantities(q, dq, ddq, tau)
    assert np.max(np.abs(loaded.tau - tau)) > 1e-3 * np.max(np.abs(tau))   # the equality force
    np.testing.assert_allclose(intended.tau, tau, rtol=0, atol=TOL * max(1, np.abs(tau).max()))
    _, changes = PEER.fix(text)
    assert any("'j3'" in c and "<mimic> kept" in c for c in changes)


def test_readme_section_runs():
    """The README's "The MuJoCo peer" python block runs (mujoco installed)."""
    from pathlib import Path
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    section = readme.split("### The MuJoCo peer", 1)[1].split("\n### ", 1)[0]
    blocks = [b.split("\n", 1)[1] for b in section.split("```")[1::2] if b.startswith("python")]
    assert blocks
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
