"""Floating-base runs, review fixes: momentum with a user's engine, the two forms of q0, the
summary's final-state lines, play's checks of a recording (unit quaternions, base and mimic
flags), zero scales and torque limits per actuated joint."""

from __future__ import annotations

import re

import numpy as np
import pytest

import urdfdyn as ud
from support.gripper import gripper_urdf
from support.tumbling import SPIN, TUMBLER, tumbler
from urdfdyn.cli.main import main
from urdfdyn.engines.user import wrap_engine

BOX = "examples/floating_box.urdf"
ENGINES = "examples/floating_base_engine.py"


def _cli(argv):
    """``urdfdyn`` with ``argv``; its exit code."""
    return main([str(a) for a in argv])


@pytest.fixture(scope="module")
def robot():
    return tumbler()


class Delegate:
    """A user's engine that keeps no gravity anywhere: it hands every call to a reference."""

    accepts_configuration = True

    def __init__(self, ref):
        self._ref = ref

    def mass_matrix(self, q):
        return self._ref.mass_matrix(q)

    def gravity_vector(self, q):
        return self._ref.gravity_vector(q)

    def forward_dynamics(self, q, dq, tau):
        return self._ref.forward_dynamics(q, dq, tau)

    def kinetic_energy(self, q, dq):
        return self._ref.kinetic_energy(q, dq)

    def potential_energy(self, q):
        return self._ref.potential_energy(q)


# ---------------------------------------------------------------------------- 1. momentum
def test_a_user_engine_without_gravity_is_not_judged_linearly(robot):
    """No gravity known: the linear line says so (never NaN); given it, the balance is judged."""
    engine = wrap_engine(Delegate(ud.PinocchioDynamics(robot)), robot)
    traj = ud.simulate(engine, np.zeros(7), SPIN, 0.2, 1e-3, integrator="rk4", robot=robot)
    audit = traj.momentum_audit()
    assert audit is not None and audit.gravity is None
    text = audit.to_text()
    assert "linear momentum not judged: the engine's gravity is unknown" in text
    assert "nan" not in text.lower()
    assert traj.metadata["momentum_drift"]["linear"] is None   # not judged: null, not NaN
    judged = ud.simulate(engine, np.zeros(7), SPIN, 0.2, 1e-3, integrator="rk4", robot=robot,
                         metadata={"gravity": 9.81}).momentum_audit()
    assert judged is not None and judged.gravity == 9.81
    # the engine is Pinocchio's own: the residual is RK4's error, far under 1 % (as in
    # test_sim_floating's free-floating bound ~ω T (ω dt)^4 ≈ 6e-10 for ω = 5 rad/s)
    assert judged.max_linear_rel < 1e-6 and not judged.warnings


def test_the_sign_error_is_flagged_by_the_linear_momentum(capsys):
    """The description's gravity judges a user's engine: the reviewer's command warns."""
    code = _cli(["simulate", BOX, "--floating-base", "--engine",
                 f"{ENGINES}:FloatingBodySignError", "--integrator", "rk4", "--duration", "1",
                 "--quiet"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "nan" not in captured.out.lower()
    line = next(x for x in captured.out.splitlines() if x.startswith("momentum:"))
    assert "p(t) - p(0) - m g t" in line and "g = 9.81" in line
    # gravity's force points up instead of down: after 1 s the momentum is off by ~2 m g t, far
    # more than 1 % of its scale, and the warning names the linear part
    assert re.search(r"momentum_drift: linear momentum", captured.out), captured.out
    assert "linear momentum" in captured.err


def test_a_correct_user_engine_passes_the_momentum_audit(capsys):
    """The same box with the correct derivation: no momentum warning (the check can pass)."""
    code = _cli(["simulate", BOX, "--floating-base", "--engine", f"{ENGINES}:FloatingBody",
                 "--integrator", "rk4", "--duration", "0.5", "--quiet"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "g = 9.81" in captured.out and "momentum_drift" not in captured.out


ENGINE_WITHOUT_GRAVITY = """
import urdfdyn as ud


class Mine:
    accepts_configuration = True

    def __init__(self, description):   # keeps the robot's dynamics, not the description
        self._ref = ud.PinocchioDynamics(description.robot)

    def mass_matrix(self, q):
        return self._ref.mass_matrix(q)

    def gravity_vector(self, q):
        return self._ref.gravity_vector(q)

    def forward_dynamics(self, q, dq, tau):
        return self._ref.forward_dynamics(q, dq, tau)
"""


def test_the_cli_judges_a_user_engine_with_the_gravity_it_described(tmp_path, capsys):
    """An engine that keeps no gravity: simulate judges it with the description's, and says so."""
    (tmp_path / "mine.py").write_text(ENGINE_WITHOUT_GRAVITY)
    code = _cli(["simulate", BOX, "--floating-base", "--engine", f"{tmp_path / 'mine.py'}:Mine",
                 "--integrator", "rk4", "--duration", "0.2", "--quiet"])
    out = capsys.readouterr().out
    assert code == 0
    assert "Mine keeps no gravity; its momentum is judged with g = 9.81 m/s²" in out
    line = next(x for x in out.splitlines() if x.startswith("momentum:"))
    assert "p(t) - p(0) - m g t" in line and "nan" not in line.lower()
    assert "momentum_drift" not in out   # Pinocchio's dynamics: the balance holds


# ---------------------------------------------------------------------------- 2. q0
def test_q0_as_a_configuration_places_the_base(tmp_path, capsys):
    """nq numbers are position + quaternion: the recorded start is exactly that configuration."""
    npz = tmp_path / "box.npz"
    q0 = [1.0, 0.0, 0.0, 0.0, 0.0, float(np.sqrt(0.5)), float(np.sqrt(0.5))]
    assert _cli(["simulate", BOX, "--floating-base", "--q0", ",".join(map(repr, q0)),
                 "--duration", "0.01", "--quiet", "-o", npz]) == 0
    out = capsys.readouterr().out
    start = ud.Trajectory.load(npz).configuration[0]
    assert np.array_equal(start, q0)   # taken as given: checked unit, never normalised
    assert "final q (joints only; the base on the next line): none (one free body)" in out
    assert "final base: position" in out
    # six numbers are the tangent vector: its rotation part screws the position off x = 1
    assert _cli(["simulate", BOX, "--floating-base", "--q0", "1,0,0,0,0,1.5708",
                 "--duration", "0.01", "--quiet", "-o", npz]) == 0
    capsys.readouterr()
    robot = ud.load(BOX, floating_base=True, geometry=False)
    tangent = ud.Trajectory.load(npz).configuration[0]
    assert np.array_equal(tangent, robot.q_from_angles([1, 0, 0, 0, 0, 1.5708]))
    assert abs(tangent[0] - 1) > 0.3   # 0.637 m: the pin.integrate screw motion


def test_q0_of_a_wrong_length_names_both_lengths(capsys, robot):
    assert _cli(["simulate", BOX, "--floating-base", "--q0", "1,0,0,0,0"]) == 2
    err = capsys.readouterr().err
    assert "6 numbers" in err and "7 (Pinocchio's configuration" in err
    assert _cli(["simulate", BOX, "--floating-base", "--q0", "1,0,0,0,0,0,0"]) == 2
    assert "not unit" in capsys.readouterr().err   # a zero quaternion: refused, not normalised
    free = ud.PinocchioDynamics(robot, gravity=0.0)
    with pytest.raises(ud.errors.InvalidInput, match=r"q0 needs 7 numbers .* or 9 "):
        ud.simulate(free, np.zeros(8), None, 0.01, 1e-3)


def test_final_q_lists_the_joints_only(tmp_path, capsys):
    """The tumbler's summary: one joint value on the q line, the base as position + quaternion."""
    urdf = tmp_path / "tumbler.urdf"
    urdf.write_text(TUMBLER)
    npz = tmp_path / "t.npz"
    dq0 = ",".join(map(str, SPIN))
    assert _cli(["simulate", urdf, "--floating-base", "--gravity", "0", "--dq0", dq0,
                 "--duration", "0.05", "--quiet", "-o", npz]) == 0
    out = capsys.readouterr().out
    assert "simulated tumbler (7 velocities: the base's 6, 1 joint)" in out
    line = next(x for x in out.splitlines() if x.startswith("final q"))
    head, values = line.split(": ", 1)
    assert head == "final q (joints only; the base on the next line)" and "," not in values
    traj = ud.Trajectory.load(npz)
    assert f"{traj.q[-1, 6]:.6g} rad" in line
    base = traj.configuration[-1]
    assert f"final base: position {base[0]:.6g}, {base[1]:.6g}, {base[2]:.6g} m" in out


# ---------------------------------------------------------------------------- 3./4. play
@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """A free-floating tumbler run saved next to its URDF: (folder, npz path)."""
    folder = tmp_path_factory.mktemp("flight")
    (folder / "tumbler.urdf").write_text(TUMBLER)
    npz = folder / "flight.npz"
    assert _cli(["simulate", folder / "tumbler.urdf", "--floating-base", "--gravity", "0",
                 "--dq0", ",".join(map(str, SPIN)), "--duration", "0.1", "--quiet",
                 "-o", npz]) == 0
    return folder, npz


def _tampered(src, dst, change):
    data = dict(np.load(src, allow_pickle=False))
    change(data)
    np.savez(dst, **data)
    return dst


def test_play_refuses_a_non_unit_quaternion(flight, capsys):
    folder, npz = flight
    capsys.readouterr()

    def zero(data):
        data["configuration"] = data["configuration"].copy()
        data["configuration"][37, 3:7] = 0.0

    bad = _tampered(npz, folder / "bad.npz", zero)
    assert _cli(["play", bad, "--html", folder / "bad.html"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "sample 37" in err and "'root_joint'" in err
    assert "not unit" in err and not (folder / "bad.html").exists()
    # the API refuses it too (export_html / build_frames)
    with pytest.raises(ud.errors.InvalidInput, match="sample 37"):
        ud.export_html(tumbler(geometry=True), ud.Trajectory.load(bad), folder / "api.html")


def test_a_configuration_of_another_width_names_the_exact_nq(flight, capsys):
    folder, npz = flight

    def narrow(data):
        data["configuration"] = np.ascontiguousarray(data["configuration"][:, :8])

    bad = _tampered(npz, folder / "narrow.npz", narrow)
    with pytest.raises(ud.errors.InvalidTrajectory, match=r"expected \(101, 9\)"):
        ud.Trajectory.load(bad)
    capsys.readouterr()
    assert _cli(["play", bad, "--html", folder / "n.html"]) == 2
    assert "nq = 9" in capsys.readouterr().err


def test_play_with_a_base_flag_the_run_did_not_have(flight, tmp_path, capsys):
    folder, npz = flight
    capsys.readouterr()
    assert _cli(["play", npz, "--fixed-base", "--html", tmp_path / "a.html"]) == 2
    err = capsys.readouterr().err
    assert "recorded with a floating base" in err and "drop --fixed-base" in err
    fixed = tmp_path / "arm.npz"
    assert _cli(["simulate", "urdf/planar_2dof.urdf", "--duration", "0.02", "--quiet",
                 "-o", fixed]) == 0
    capsys.readouterr()
    assert _cli(["play", fixed, "--floating-base", "--html", tmp_path / "b.html"]) == 2
    err = capsys.readouterr().err
    assert "recorded with a fixed base" in err and "drop --floating-base" in err


def test_play_with_a_mimic_flag_the_run_did_not_have(tmp_path, capsys):
    urdf = tmp_path / "gripper.urdf"
    urdf.write_text(gripper_urdf())
    npz = tmp_path / "grip.npz"
    assert _cli(["simulate", urdf, "--duration", "0.02", "--quiet", "-o", npz]) == 0
    capsys.readouterr()
    assert _cli(["play", npz, "--mimic", "independent", "--html", tmp_path / "g.html"]) == 2
    err = capsys.readouterr().err
    assert "mimic 'coupled'" in err and "drop --mimic independent" in err


# ---------------------------------------------------------------------------- 5. cosmetics
def test_a_motionless_run_says_nothing_moves(tmp_path, capsys):
    urdf = tmp_path / "tumbler.urdf"
    urdf.write_text(TUMBLER)
    assert _cli(["simulate", urdf, "--floating-base", "--gravity", "0", "--duration", "0.02",
                 "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "note: nothing will move in this run" in out and "give --dq0" in out
    assert "momentum: nothing moves" in out and " of 0;" not in out and " of 0 (" not in out
    assert "the energy scale, max KE + V range, is 0: absolute drift only" in out
    assert "of E_scale 0 J" not in out


def test_torque_limits_per_actuated_joint(tmp_path, capsys):
    """A floating base takes nv − 6 limits (the base unlimited: unactuated) or nv."""
    npz = tmp_path / "a.npz"
    limits = ",".join(str(10 + i) for i in range(12))
    assert _cli(["simulate", "anymal", "--torque-limits", limits, "--duration", "0.01",
                 "--quiet", "-o", npz]) == 0
    saved = ud.Trajectory.load(npz).torque_limits
    assert np.all(np.isinf(saved[:6])) and np.array_equal(saved[6:], 10 + np.arange(12.0))
    capsys.readouterr()
    assert _cli(["simulate", "anymal", "--torque-limits", "1,2,3", "--duration", "0.01"]) == 2
    err = capsys.readouterr().err
    assert "12 numbers (one per actuated joint) or 18" in err
