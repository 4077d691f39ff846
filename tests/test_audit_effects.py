"""Findings checked against the size of the effect (issue 14's review, findings 1 and 7).

A known behaviour explains a disagreement only when the file emulated as the peer reads it
(Pinocchio on the same states) agrees with the peer; what it does not account for is UNEXPLAINED
with the residual's size. A refusal is explained only by a behaviour whose error text matches.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from support.fake_peer import FakePeer
from urdfdyn.audit import emulate
from urdfdyn.audit.run import audit_urdf

TENSOR = '<inertia ixx="{0}" ixy="{3}" ixz="{4}" iyy="{1}" iyz="{5}" izz="{2}"/>'


def arm(extra_link: str = "", *, arm_tensor=(0.001, 0.01, 0.01, 0, 0, 0), com="0.2 0 0",
        tail: str = "", head: str = "") -> str:
    """A welded base, one revolute arm and a ``sensor`` link fixed to it (``extra_link``: its
    body; empty: no <inertial>)."""
    return textwrap.dedent("""\
        <?xml version="1.0"?>
        <robot name="eff" xmlns:drake="http://drake.mit.edu">
          <link name="world"/>
          <link name="base"><inertial><mass value="1"/>
            <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
          <link name="arm">{head}
            <inertial><origin xyz="{com}"/><mass value="1.5"/>
              {tensor}</inertial>
          </link>
          <link name="sensor">{extra_link}</link>
          <joint name="weld" type="fixed"><parent link="world"/><child link="base"/></joint>
          <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
            <axis xyz="0 1 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
          <joint name="sensor_joint" type="fixed"><parent link="arm"/><child link="sensor"/>
            <origin xyz="0.4 0 0"/></joint>{tail}
        </robot>
        """).format(extra_link=extra_link, tail=tail, head=head, com=com,
                     tensor=TENSOR.format(*arm_tensor))


MASS0 = """
    <inertial><mass value="0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>"""
TRIANGLE = """
    <inertial><mass value="0.3"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"""
ROTOR = """
  <transmission type="SimpleTransmission" name="t1"><joint name="j1"/>
    <actuator name="m1"><drake:rotor_inertia value="0.5"/><drake:gear_ratio value="20"/>
    </actuator></transmission>"""


@pytest.fixture
def write(tmp_path):
    def _write(text: str, name: str = "eff.urdf") -> str:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return str(path)
    return _write


def _line(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def _findings(report, reading):
    return [f for f in report.findings if f.reading == reading]


def test_bullet_diagonalize_is_a_rotation_of_the_tensor():
    rng = np.random.default_rng(3)
    for _ in range(20):
        A = rng.normal(size=(3, 3))
        tensor = A @ A.T + np.eye(3) * 0.1
        diagonal, rot = emulate.bullet_diagonalize(tensor)
        # orthonormal to rounding (1e-12: 30 Jacobi rotations of unit vectors in float64)
        assert np.allclose(rot @ rot.T, np.eye(3), atol=1e-12)
        # Bullet stops at off-diagonal <= 1e-6 x trace (then one more rotation): the kept tensor
        # is within that of the original, and its eigenvalues are the diagonal's to that size
        error = np.abs(rot @ np.diag(diagonal) @ rot.T - tensor).max()
        assert error <= 1e-6 * np.trace(tensor)
        assert np.allclose(np.sort(diagonal), np.linalg.eigvalsh(tensor),
                           atol=1e-6 * np.trace(tensor))


def test_drake_rotor_inertia_behind_a_mass0_sphere_is_explained(write):
    """Review 14b finding 2: the reflected rotor inertia is emulated (it was UNEXPLAINED)."""
    pytest.importorskip("pydrake")
    text = arm(MASS0, tail=ROTOR)
    report = audit_urdf(write(text), ["drake"], samples=3, isolate=False)
    assert not report.unexplained, [f.message for f in report.unexplained]
    for reading in ("as-loaded", "as-intended"):
        findings = {f.code: f for f in _findings(report, reading)}
        assert {"drake-zero-mass-sphere", "drake-rotor-inertia"} <= set(findings), findings
        rotor = findings["drake-rotor-inertia"]
        # the rotor's 0.5·20² = 200 kg·m² against an arm of ~0.1 kg·m²: it alone accounts for M
        assert "M" in rotor.quantities and rotor.joint == "j1"
        assert rotor.line == _line(text, "drake:rotor_inertia")
        assert "200 kg·m²" in rotor.message


def test_pybullet_load_refusal_is_not_the_asymmetric_inertia(write):
    """Review finding 1, second case: a missing collision mesh, a link with an off-axis COM."""
    pytest.importorskip("pybullet")
    mesh = '<collision><geometry><mesh filename="missing_mesh.stl"/></geometry></collision>'
    report = audit_urdf(write(arm(MASS0, com="0.2 0.1 0", head=mesh)), ["pybullet"],
                        samples=2, isolate=False)
    assert [r.status for r in report.results] == ["failed", "failed"]
    for finding in report.findings:   # the mesh PyBullet names, not the asymmetric inertia
        assert finding.code == "pybullet-missing-mesh", finding.message
        assert "missing_mesh.stl" in finding.message and finding.line is not None


def test_refusal_with_other_words_is_unexplained(write, monkeypatch):
    """A candidate refusal (off-axis heavy COM: PyBullet's asymmetry) with a different error."""
    text = arm(TRIANGLE, com="0.2 0.1 0")
    report = audit_urdf(write(text), [FakePeer("pybullet", "refuse")], samples=2, isolate=False)
    loaded = _findings(report, "as-loaded")
    assert [f.code for f in loaded] == ["unexplained"]
    assert "fake peer refuses this file" in loaded[0].message
    # the same refusal in the words the behaviour produces is explained by it
    monkeypatch.setitem(__import__("urdfdyn.audit.effects", fromlist=["x"]).REFUSALS,
                        "pybullet-asymmetric-inertia", "fake peer refuses")
    report = audit_urdf(write(text), [FakePeer("pybullet", "refuse")], samples=2, isolate=False)
    assert {f.code for f in _findings(report, "as-loaded")} == {"pybullet-asymmetric-inertia"}


def test_a_wrongly_sized_emulation_leaves_a_residual(write, monkeypatch):
    """The fake gives 1 kg; an emulation that claims 3 kg does not account for it."""
    text = arm("").replace('<link name="world"/>', "").replace(
        '<joint name="weld" type="fixed"><parent link="world"/><child link="base"/></joint>', "")
    text = text.replace('<mass value="1"/>', '<mass value="2"/>', 1)   # the welded base: 2 kg
    report = audit_urdf(write(text), [FakePeer("pybullet", "default-inertial")], samples=3,
                        isolate=False)
    assert not report.unexplained                       # the true size: fully explained

    def three_kg(root, cause):
        changed = emulate._default_inertial(root, cause.link)
        for link in root.findall("link"):
            if link.get("name") == cause.link and changed:
                link.find("inertial").find("mass").set("value", "3")
        return changed

    monkeypatch.setitem(emulate.EMULATORS, "pybullet-default-inertial", three_kg)
    report = audit_urdf(write(text), [FakePeer("pybullet", "default-inertial")], samples=3,
                        isolate=False)
    left = report.unexplained
    assert left and {"g", "mass"} <= set(left[0].quantities) and "differs by" in left[0].message
    assert "pybullet-default-inertial" not in {f.code for f in report.findings}
    # the residual names the (wrong) emulation it is left after, or that it was dropped
    assert "pybullet-default-inertial on 'sensor'" in left[0].message or \
        "emulation of pybullet-default-inertial does not reproduce it" in left[0].message


@pytest.mark.parametrize("peer, module, extra, code, reading", [
    ("drake", "pydrake", MASS0, "drake-zero-mass-sphere", "as-intended"),
    ("drake", "pydrake", TRIANGLE, "drake-triangle-sphere", "as-intended"),
    ("pybullet", "pybullet", TRIANGLE, "pybullet-triangle-zero", "as-intended"),
    ("pybullet", "pybullet", "", "pybullet-default-inertial", "as-intended"),
    ("mujoco", "mujoco", MASS0, "mujoco-fusestatic-mass0", "as-loaded"),
], ids=["drake-sphere", "drake-triangle", "pybullet-triangle", "pybullet-1kg", "mujoco-fuse"])
def test_each_emulated_behaviour_accounts_for_the_real_peer(write, peer, module, extra, code,
                                                            reading):
    pytest.importorskip(module)
    text = arm(extra)
    report = audit_urdf(write(text), [peer], samples=3, isolate=False)
    findings = _findings(report, reading)
    assert not [f for f in findings if not f.explained], [f.message for f in findings]
    found = [f for f in findings if f.code == code]
    assert len(found) == 1, [f.code for f in findings]          # one finding (review finding 7)
    assert found[0].check == "emulated" and found[0].link == "sensor"
    # the element at fault: the tensor a mass-0 or non-physical link carries
    assert found[0].line == _line(text, 'ixx="0.0001"' if extra == MASS0 else
                                  ('ixx="0.3"' if extra else '<link name="sensor">'))


def _worst_for_bullet(rng: np.random.Generator, axis: np.ndarray) -> np.ndarray:
    """Of 3000 random physical tensors, the one Bullet's diagonalisation changes most about
    ``axis`` (relative): the effect must be above the audit's 1e-9 to be measured at all."""
    best, chosen = -1.0, np.eye(3)
    for _ in range(3000):
        A = rng.uniform(-1.0, 1.0, size=(3, 3))
        tensor = 0.01 * (A @ A.T + 0.05 * np.eye(3))
        a, b, c = np.linalg.eigvalsh(tensor)
        if a + b < 1.2 * c:   # physical, well clear of the triangle inequality
            continue
        diagonal, rot = emulate.bullet_diagonalize(tensor)
        change = abs(axis @ (rot @ np.diag(diagonal) @ rot.T - tensor) @ axis)
        if change / (axis @ tensor @ axis) > best:
            best, chosen = change / (axis @ tensor @ axis), tensor
    return chosen


def test_pybullet_jacobi_diagonalisation_is_emulated_exactly(write):
    """PyBullet's diagonalised tensor, reproduced step by step, predicts its M to rounding."""
    pytest.importorskip("pybullet")
    import urdfdyn as ud
    from urdfdyn.audit.compare import compare_peer, reference_for
    from urdfdyn.audit.detectors import detect, read_facts
    from urdfdyn.audit.effects import errors_with
    from urdfdyn.audit.peers import get_peers

    axis = np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)
    T = _worst_for_bullet(np.random.default_rng(5), axis)
    tensor = (T[0, 0], T[1, 1], T[2, 2], T[0, 1], T[0, 2], T[1, 2])
    zero = MASS0.replace("0.0001", "0")   # the sensor explicitly massless: PyBullet reads it so
    path = write(arm(zero, arm_tensor=tuple(f"{v:.17g}" for v in tensor), com="0 0 0"))
    robot = ud.load(path, geometry=False, mimic="independent")
    ref = reference_for(robot, 4, 0)
    result = compare_peer(get_peers(["pybullet"])[0], ref, path, ["as-intended"])[0]
    jacobi = [c for c in detect(read_facts(robot.urdf.root, False))
              if c.code == "pybullet-jacobi-diagonalisation"]
    assert [c.link for c in jacobi] == ["arm"]
    plain, emulated = result.errors["M"], errors_with(result, ref, jacobi)["M"]
    # the search picked a tensor whose Jacobi error in M is far above float64 rounding (~1e-16
    # relative); the emulation, Bullet's own arithmetic, leaves only rounding (1e-14: a few ulps
    # of M's entries over the states)
    assert plain > 1e-12, plain
    assert emulated <= 1e-14, (plain, emulated)


def test_a_refusal_naming_another_link_is_not_this_behaviour():
    """MuJoCo's refusal names the element at fault: a singular link elsewhere does not explain
    it, the link it names does."""
    from urdfdyn.audit.compare import ReadingResult
    from urdfdyn.audit.detectors import Cause
    from urdfdyn.audit.effects import check_refusal

    error = ("MuJoCo refused the model: Error: error 'inertia must have positive eigenvalues' "
             "in fullinertia Element name 'l2', id 5")
    result = ReadingResult("mujoco", "as-intended", False, "failed", error=error)
    causes = [Cause("mujoco-singular-inertia", "mujoco", ("as-intended",), ("refuse",), "rod",
                    link=name) for name in ("l1", "l2")]
    assert [c.link for c in check_refusal(result, causes)] == ["l2"]
    other = ReadingResult("mujoco", "as-intended", False, "failed",
                          error="MuJoCo refused the model: Error: mesh volume is too small")
    assert check_refusal(other, causes) == []


def test_every_behaviour_is_one_finding_per_element():
    """Review finding 7 on the README's example: a detector's cause and the peer's own report
    of the same behaviour on the same link or joint are one finding, at the element's line."""
    for module in ("mujoco", "pybullet", "pydrake"):
        pytest.importorskip(module)
    report = audit_urdf("examples/audit_arm.urdf", samples=3, isolate=False)
    keys = [(f.peer, f.reading, f.code, f.link, f.joint) for f in report.findings]
    assert len(keys) == len(set(keys)), keys
    text = open("examples/audit_arm.urdf", encoding="utf-8").read().splitlines()
    for finding in report.findings:
        if finding.code in ("drake-zero-mass-sphere", "mujoco-fusestatic-mass0"):
            assert "<inertia " in text[finding.line - 1]          # the tensor the fix zeroes
            assert f"(line {finding.line})" in finding.message


def test_pybullet_tilted_fixed_root_is_emulated(write):
    """A fixed root with an inertial rotation: PyBullet turns the robot by its transpose."""
    pytest.importorskip("pybullet")
    text = arm(MASS0.replace("0.0001", "0")).replace('<link name="world"/>', "").replace(
        '<joint name="weld" type="fixed"><parent link="world"/><child link="base"/></joint>', "")
    text = text.replace('<link name="base"><inertial><mass value="1"/>',
                        '<link name="base"><inertial><origin rpy="0.3 -0.2 0.1"/>'
                        '<mass value="1"/>')
    report = audit_urdf(write(text), ["pybullet"], samples=3, isolate=False)
    assert not report.unexplained, [f.message for f in report.unexplained]
    tilt = [f for f in report.findings if f.code == "pybullet-root-inertial-rotation"]
    assert [(f.reading, f.check) for f in tilt] == [("as-loaded", "emulated")]
    assert "g" in tilt[0].quantities


def test_an_inertia_behaviour_is_not_credited_with_a_force_difference(write, tmp_path):
    """MuJoCo's mesh compile could change inertias (inertiafromgeom="auto"), but here every link
    has an <inertial>, so M agrees; the τ difference is the joint's damping alone. A behaviour that
    lists M must change M to explain anything (the old matching credited it with τ and ddq)."""
    pytest.importorskip("mujoco")
    import trimesh

    trimesh.creation.box(extents=(0.1, 0.1, 0.4)).export(tmp_path / "arm.stl")
    head = '<collision><geometry><mesh filename="arm.stl"/></geometry></collision>'
    sensor = ('<inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" '
              'iyz="0" izz="0.001"/></inertial>')
    text = arm(sensor, head=head).replace(
        '<axis xyz="0 1 1"/>', '<axis xyz="0 1 1"/><dynamics damping="0.3"/>')
    report = audit_urdf(write(text), ["mujoco"], samples=3, isolate=False)
    loaded = {f.code: f for f in _findings(report, "as-loaded")}
    assert "mujoco-damping" in loaded and set(loaded["mujoco-damping"].quantities) >= {"tau"}
    assert "mujoco-mesh-compile" not in loaded, loaded
    assert not [f for f in report.findings if not f.explained]


def test_drakes_free_root_explains_ddq_without_an_unexplained_rest(write):
    """A root without a `world` link floats in Drake's default reading: joint-space M, g and τ
    stay the fixed base's, ddq differs (the robot falls). The behaviour accounts for exactly that
    (regression: it once claimed M and g, so the effect check rejected it where they agree)."""
    pytest.importorskip("pydrake")
    text = arm("").replace('<link name="world"/>', "").replace(
        '<joint name="weld" type="fixed"><parent link="world"/><child link="base"/></joint>', "")
    report = audit_urdf(write(text), ["drake"], samples=3, isolate=False)
    loaded = {f.code: f for f in _findings(report, "as-loaded")}
    assert "drake-free-root" in loaded and "ddq" in loaded["drake-free-root"].quantities
    assert not [f for f in report.findings if not f.explained], report.to_text()
