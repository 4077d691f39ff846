"""A user's own derivation on a URDF that is not a urdfdyn planar arm: `check --engine MODULE:ATTR`
with a RobotDescription factory, plain functions, joint-name mapping and the diagnosis.

The robot: two revolute joints about +y (not urdfdyn's (0, −1, 0), so it is not a PlanarArm), link 1
with its COM at r1 along x, joint 2 at L1. Rotating x̂ about +y by q gives (cos q, 0, −sin q), so
V = −g [m1 r1 sin q1 + m2 (L1 sin q1 + r2 sin(q1 + q2))] and g(q) = ∂V/∂q:
g1 = −g [(m1 r1 + m2 L1) cos q1 + m2 r2 cos(q1 + q2)], g2 = −g m2 r2 cos(q1 + q2).
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.engines.registry import build_engine
from urdfdyn.engines.user import RobotDescription, UserEngine, describe_robot
from urdfdyn.model.robot import from_text

M1, R1, L1, M2, R2 = 1.2, 0.2, 0.4, 0.7, 0.15

TILTED = f"""<?xml version="1.0"?>
<robot name="tilted">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="{R1} 0 0"/><mass value="{M1}"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="b"><inertial><origin xyz="{R2} 0 0"/><mass value="{M2}"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="elbow" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
</robot>
"""

USER_MODULE = textwrap.dedent("""
    import numpy as np

    class HandGravity:
        '''Hand-derived g(q) from the description's yourdfpy model (one state at a time).'''
        def __init__(self, desc, flip_elbow=False):
            links = {l.name: l for l in desc.urdf.robot.links}
            self.m1, self.m2 = links["a"].inertial.mass, links["b"].inertial.mass
            self.r1 = links["a"].inertial.origin[0, 3]
            self.r2 = links["b"].inertial.origin[0, 3]
            joints = {j.name: j for j in desc.urdf.robot.joints}
            self.L1 = joints["elbow"].origin[0, 3]
            self.g = desc.gravity
            self.sign = -1.0 if flip_elbow else 1.0
            self.kind = type(desc).__name__

        def gravity_vector(self, q):
            c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
            g2 = -self.g * self.m2 * self.r2 * c12
            return np.array([-self.g * ((self.m1 * self.r1 + self.m2 * self.L1) * c1
                                        + self.m2 * self.r2 * c12), self.sign * g2])

    def make(desc):
        return HandGravity(desc)

    def make_buggy(desc):
        return HandGravity(desc, flip_elbow=True)
""")


@pytest.fixture()
def tilted(tmp_path, monkeypatch):
    (tmp_path / "mydyn.py").write_text(USER_MODULE)
    path = tmp_path / "tilted.urdf"
    path.write_text(TILTED)
    monkeypatch.chdir(tmp_path)
    return path


def test_factory_gets_a_robot_description(tilted):
    robot = ud.load(tilted, geometry=False)
    engine = build_engine("mydyn:make", robot)
    assert isinstance(engine, UserEngine) and engine.wrapped.kind == "RobotDescription"
    report = ud.crosscheck(engine, ud.PinocchioDynamics(robot), samples=200, seed=0)
    assert report.passed and "mass_matrix" in report.skipped


def test_cli_check_passes_and_a_wrong_derivation_is_diagnosed(tilted, capsys):
    assert main(["check", str(tilted), "--engine", "mydyn:make", "--samples", "100"]) == 0
    capsys.readouterr()
    assert main(["check", str(tilted), "--engine", "mydyn.py:make_buggy",
                 "--samples", "100"]) == 1
    out = capsys.readouterr().out
    assert "elbow: sign flipped" in out and "shoulder" not in out.split("g (")[-1]


def test_plain_functions_and_another_joint_order():
    robot = from_text(TILTED, geometry=False)
    ref = ud.PinocchioDynamics(robot)
    g0 = 9.81

    def g_elbow_first(q):        # the user's order: (elbow, shoulder)
        q2, q1 = q[..., 0], q[..., 1]
        c1, c12 = np.cos(q1), np.cos(q1 + q2)
        return np.stack([-g0 * M2 * R2 * c12,
                         -g0 * ((M1 * R1 + M2 * L1) * c1 + M2 * R2 * c12)], axis=-1)

    report = ud.crosscheck(None, ref, samples=200, joint_names=["elbow", "shoulder"],
                           gravity_vector=g_elbow_first)
    assert report.passed
    wrong = ud.crosscheck(None, ref, samples=200, gravity_vector=g_elbow_first)  # not mapped
    assert not wrong.passed


def test_description_for_floating_and_planar():
    desc = describe_robot(ud.load("solo12", geometry=False))
    assert isinstance(desc, RobotDescription) and desc.floating_base and desc.n_dof == 18
    arm = ud.PlanarArm.preset("planar_2dof")
    assert isinstance(describe_robot(from_text(arm.to_urdf())),
                      ud.PlanarArm)


def test_batched_engine_with_last_bit_noise_is_still_called_batched():
    """A batched call may round differently from a single one on entries that are ~0 (BLAS picks
    other kernels); crosscheck must keep calling it batched, not fall back to a loop. For two
    parallel revolute joints C[elbow, elbow] = 0 analytically."""
    robot = from_text(TILTED, geometry=False)
    ref = ud.PinocchioDynamics(robot)
    calls = []

    def coriolis_matrix(q, dq):
        q = np.asarray(q)
        calls.append(q.ndim)
        C = ref.coriolis_matrix(q, dq).copy()
        C[..., 1, 1] = 1e-17 if q.ndim == 2 else 0.0   # rounding noise only in the batch
        return C

    report = ud.crosscheck(None, ref, samples=200, coriolis_matrix=coriolis_matrix)
    assert report.passed
    assert calls.count(1) <= 4, f"fell back to one call per state ({calls.count(1)} calls)"


def test_dotted_package_class_as_in_the_issue(tilted, capsys):
    """`urdfdyn check my_robot.urdf --engine mypkg.dyn:MyDynamics`: a class in a package."""
    pkg = tilted.parent / "mypkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "dyn.py").write_text(USER_MODULE + "\nMyDynamics = HandGravity\n")
    assert main(["check", str(tilted), "--engine", "mypkg.dyn:MyDynamics",
                 "--samples", "50"]) == 0
    assert "PASS: HandGravity vs pinocchio, 2 DOF" in capsys.readouterr().out


def test_user_engine_on_a_floating_base_robot(tmp_path, monkeypatch, capsys):
    """A quadruped: the factory gets a RobotDescription with floating_base set; here the "user"
    engine is Pinocchio itself, so the check must pass (all rows, incl. the skew property)."""
    (tmp_path / "floaty.py").write_text(
        "import urdfdyn as ud\n"
        "def make(desc):\n"
        "    assert desc.floating_base and desc.joint_names[0] == 'root_joint.vx'\n"
        "    return ud.PinocchioDynamics(desc.robot)\n")
    monkeypatch.chdir(tmp_path)
    assert main(["check", "solo12", "--engine", "floaty:make", "--samples", "20"]) == 0
    assert "PASS: pinocchio vs pinocchio, 18 DOF" in capsys.readouterr().out
