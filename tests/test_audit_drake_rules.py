"""Review 14b's Drake findings, each as a class on a small URDF written here.

1. a mass-0 link whose tensor violates the triangle inequality: Drake's 1 kg sphere (the mass-0
   rule first), explained in both readings;
2. ``<drake:rotor_inertia>`` · gear ratio² on the joint's diagonal of M: detected, emulated
   (Pinocchio's armature), removed by ``--fix-for drake``;
3. a fix that leaves a joint moving no mass: said in the change, the copy "a different robot
   whose M is singular: not audited", exit 1 (not 2);
4. ``diff``'s relative change of a torque that is zero in A is floored (never ``inf``), and the
   diff gate and the fix verdict use one set of quantities;
5. a quantity Drake refuses to compute (ddq of a massless free root) is a finding, never a "-".
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from urdfdyn.audit import emulate
from urdfdyn.audit.detectors import detect, read_facts
from urdfdyn.diff import diff_urdfs
from urdfdyn.diff.report import GATED

LINK = """
  <link name="{name}"><inertial><origin xyz="0 0 0.1"/><mass value="{mass}"/>
    <inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>"""
JOINT = """
  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/></joint>"""


def two_link(l2_mass="1", l2=("0.01", "0.01", "0.01"), *, tail="", world=True) -> str:
    """A base (welded when ``world``), l1 on j1, l2 on j2; ``l2``: its (ixx, iyy, izz)."""
    links = [LINK.format(name="base", mass="1", ixx="0.01", iyy="0.01", izz="0.01"),
             LINK.format(name="l1", mass="1", ixx="0.01", iyy="0.01", izz="0.01"),
             LINK.format(name="l2", mass=l2_mass, ixx=l2[0], iyy=l2[1], izz=l2[2])]
    joints = [JOINT.format(name="j1", parent="base", child="l1"),
              JOINT.format(name="j2", parent="l1", child="l2")]
    weld = ('\n  <link name="world"/>\n  <joint name="weld" type="fixed"><parent link="world"/>'
            '<child link="base"/></joint>') if world else ""
    return ('<?xml version="1.0"?>\n<robot name="t" xmlns:drake="http://drake.mit.edu">'
            f"{weld}{''.join(links)}{''.join(joints)}\n  {tail}\n</robot>\n")


ROTOR = """<transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="a1"><drake:rotor_inertia value="0.01"/><drake:gear_ratio value="10"/>
    </actuator></transmission>"""
MASS0_TRIANGLE = dict(l2_mass="0", l2=("0.001", "0.001", "0.01"))


@pytest.fixture
def write(tmp_path):
    def _write(text: str, name: str = "t.urdf") -> str:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return str(path)
    return _write


def _line(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def _causes(text: str):
    from lxml import etree

    return detect(read_facts(etree.fromstring(text.encode()), False))


# 1. the mass-0 rule before the triangle rule ---------------------------------------------------

def test_a_mass0_triangle_tensor_is_drakes_1kg_sphere_not_a_triangle_sphere():
    causes = [c for c in _causes(two_link(**MASS0_TRIANGLE)) if c.peer == "drake"]
    codes = {(c.code, c.link) for c in causes}
    assert ("drake-zero-mass-sphere", "l2") in codes
    assert ("drake-triangle-sphere", "l2") not in codes
    # the peer's own code (Drake warns about the triangle only) emulates the 1 kg sphere too
    from lxml import etree

    root = etree.fromstring(two_link(**MASS0_TRIANGLE).encode())
    cause = next(c for c in causes if c.code == "drake-zero-mass-sphere")
    triangle = type(cause)("drake-triangle-sphere", "drake", (), (), "", link="l2")
    text, applied = emulate.emulate(root, [triangle])
    assert applied == [triangle]
    l2 = etree.fromstring(text.encode()).find("link[@name='l2']/inertial")
    assert float(l2.find("mass").get("value")) == 1.0
    # the moment is water_sphere(1) to the 17 digits it was written with
    assert float(l2.find("inertia").get("ixx")) == pytest.approx(emulate.water_sphere(1.0),
                                                                 rel=1e-15)


def test_drake_on_a_mass0_triangle_tensor_is_explained_in_both_readings(write):
    pytest.importorskip("pydrake")
    from urdfdyn.audit.run import audit_urdf

    report = audit_urdf(write(two_link(**MASS0_TRIANGLE)), ["drake"], samples=3, isolate=False)
    assert not report.unexplained, [f.message for f in report.unexplained]
    for reading in ("as-loaded", "as-intended"):
        found = [f for f in report.findings if f.reading == reading]
        sphere = [f for f in found if f.code == "drake-zero-mass-sphere"]
        assert len(sphere) == 1 and {"M", "mass"} <= set(sphere[0].quantities), found
        assert "drake-triangle-sphere" not in {f.code for f in found}


# 2. the reflected rotor inertia ----------------------------------------------------------------

def test_drake_adds_rotor_inertia_times_gear_ratio_squared_to_the_diagonal(write):
    pydrake = pytest.importorskip("pydrake.all")

    def mass_matrix(path):
        plant = pydrake.MultibodyPlant(0.0)
        pydrake.Parser(plant).AddModels(path)
        plant.Finalize()
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, np.random.default_rng(2).uniform(-1, 1, 2))
        return plant.CalcMassMatrix(context)

    added = mass_matrix(write(two_link(tail=ROTOR), "r.urdf")) - mass_matrix(write(two_link()))
    want = np.zeros((2, 2))
    want[0, 0] = 0.01 * 10 ** 2
    # the same tree plus a constant: only rounding of the ~1 kg·m² entries (1e-12 is ~1e4 eps)
    assert np.allclose(added, want, rtol=0, atol=1e-12)


def test_rotor_inertia_is_detected_emulated_and_removed_by_the_fix(write, tmp_path):
    text = two_link(tail=ROTOR)
    rotor = [c for c in _causes(text) if c.code == "drake-rotor-inertia"]
    assert len(rotor) == 1 and rotor[0].joint == "j1" and "M" in rotor[0].quantities
    assert rotor[0].line == _line(text, "drake:rotor_inertia")
    assert f"(line {_line(text, '<transmission')})" in rotor[0].message
    from urdfdyn.audit.peers._drake_fix import fix_for_drake

    fixed, changes = fix_for_drake(text)
    assert "rotor_inertia" not in fixed.replace("a <drake:rotor_inertia> urdfdyn", "")
    assert any("<drake:rotor_inertia" in c and "joint 'j1'" in c for c in changes), changes
    pytest.importorskip("pydrake")
    from urdfdyn.audit.fixcheck import fix_copy
    from urdfdyn.audit.run import audit_urdf

    path = write(text)
    report = audit_urdf(path, ["drake"], samples=3, isolate=False)
    assert not report.unexplained, [f.message for f in report.unexplained]
    assert {"drake-rotor-inertia"} <= {f.code for f in report.findings}
    copy = fix_copy(path, "drake", str(tmp_path / "t.drake.urdf"), samples=3)
    assert copy.same_robot and copy.exit_code == 0, copy.to_text()
    assert copy.reading_verdict("as-loaded") == "pass"


# 3. a fix that leaves a massless joint ---------------------------------------------------------

def test_a_fix_leaving_a_massless_joint_says_so_and_exits_1(write, tmp_path):
    pytest.importorskip("pydrake")
    from urdfdyn.audit.fixcheck import fix_copy
    from urdfdyn.cli import main

    path = write(two_link(l2_mass="0"))   # l2's tensor is j2's only inertia
    report = fix_copy(path, "drake", str(tmp_path / "a.drake.urdf"), samples=3)
    assert any("joint 'j2': now moves no mass" in c for c in report.changes), report.changes
    assert report.singular and "j2" in report.singular
    assert report.audit is None and report.exit_code == 1 and not report.same_robot
    assert "a different robot whose M is singular: not audited" in report.to_text()
    assert main(["audit", path, "--fix-for", "drake", "-o", str(tmp_path / "b.urdf")]) == 1


def test_fix_of_a_robot_already_singular_says_the_copy_is_the_same_robot(write, tmp_path):
    """The original's j2 moves no mass already (l2 massless, zero tensor; the world weld is
    removed so the fix has a change to make): the copy is the same robot, singular like it."""
    pytest.importorskip("pydrake")
    from urdfdyn.audit.fixcheck import fix_copy

    text = two_link(l2_mass="0", l2=("0", "0", "0"), world=False)
    report = fix_copy(write(text), "drake", str(tmp_path / "s.drake.urdf"), samples=3)
    assert report.singular and report.same_robot and report.exit_code == 1
    assert "the copy reads as the original, whose M is singular too: not audited" in \
        report.to_text()


# 4. diff: the torque floor, one set of quantities ----------------------------------------------

def test_diff_floors_a_torque_that_is_zero_in_a(write):
    # l2 with a tensor and no mass: M is constant, so C·dq is exactly 0 in A; B adds 1e-12 kg
    a = write(two_link(l2_mass="0"), "a.urdf")
    b = write(two_link(l2_mass="1e-12"), "b.urdf")
    report = diff_urdfs(a, b, samples=10)
    rows = {r.quantity: r for r in report.rows}
    assert rows["C·dq"].absolute > 0.0     # the change is there, and finite relative to g
    assert math.isfinite(rows["C·dq"].relative)
    assert rows["C·dq"].scale == pytest.approx(1e-3 * rows["g"].scale, rel=1e-12)
    # one definition: the gate and the fix verdict take every row
    assert set(GATED) == set(rows)
    assert report.largest_relative == max(r.relative for r in report.rows)
    assert report.largest_relative < 1e-9    # 1e-12 kg on a 3 kg robot: the same robot


# 5. a quantity Drake cannot compute ------------------------------------------------------------

def test_drake_refusing_ddq_of_a_massless_free_root_is_a_finding(write):
    pytest.importorskip("pydrake")
    from urdfdyn.audit.run import audit_urdf

    text = two_link(world=False).replace(
        LINK.format(name="base", mass="1", ixx="0.01", iyy="0.01", izz="0.01"),
        '\n  <link name="base"/>')
    report = audit_urdf(write(text), ["drake"], samples=3, isolate=False)
    loaded = next(r for r in report.results if r.reading == "as-loaded")
    assert loaded.errors["ddq"] == math.inf and "ddq" in loaded.failing
    assert any("forward dynamics refused" in w for w in loaded.warnings)
    root = [f for f in report.findings if f.code == "drake-free-root"]
    assert len(root) == 1 and "ddq" in root[0].quantities
    assert "cannot compute ddq" in root[0].message
    assert not report.unexplained
