"""Sanity warnings on a run: energy drift of undriven runs, a step larger than the duration, and
position / velocity limits (how many samples, which joints, how far); the CLI prints them on stderr
and in its summary, the demo's "limits ok" column covers all three limits."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.sim.controller_registry import make_controller
from urdfdyn.sim.sanity import DRIFT_WARNING, run_warnings, step_warning

URDF = pathlib.Path(__file__).resolve().parent.parent / "urdf"
U2 = str(URDF / "planar_2dof.urdf")

INERTIAL = """<inertial><origin xyz="0.25 0 0"/><mass value="1"/>
      <inertia ixx="0.001" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>"""

LIMITED = f"""<?xml version="1.0"?>
<robot name="limited">
  <link name="base"/>
  <link name="upper">{INERTIAL}</link>
  <link name="lower">{INERTIAL}</link>
  <link name="slider">{INERTIAL}</link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 -1 0"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="100"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="lower"/><origin xyz="0.5 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="100" velocity="0.5"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="base"/><child link="slider"/><axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.05" effort="100" velocity="0.3"/>
  </joint>
</robot>
"""
"""shoulder: tight position limits, loose velocity; elbow: no position limits, a tight velocity
limit; lift: a prismatic joint (metres) with both. Released at rest, gravity breaks exactly the
tight ones."""


@pytest.fixture(scope="module")
def planar2():
    return ud.PinocchioDynamics.from_urdf(U2)


@pytest.fixture(scope="module")
def limited(tmp_path_factory):
    path = tmp_path_factory.mktemp("limits") / "limited.urdf"
    path.write_text(LIMITED)
    return ud.PinocchioDynamics.from_urdf(str(path))


def kinds(warnings) -> list[str]:
    return [w.kind for w in warnings]


# ------------------------------------------------------------------ energy drift
@pytest.mark.parametrize("integrator, dt", [("semi_implicit_euler", 1e-2),
                                             ("explicit_euler", 1e-2),
                                             ("semi_implicit_euler", 1e-3)])
def test_undriven_run_with_large_drift_warns(planar2, integrator, dt):
    """Zero torque, no damping: drift > 1 % of E_scale is an integrator (or engine) problem.

    The article's semi-implicit Euler at 1 ms drifts 1.7 %; at 10 ms, 14 %; explicit Euler 30 %.
    """
    traj = ud.simulate(planar2, (0.5, 0.8), None, 5.0, dt, integrator=integrator)
    audit = traj.energy_audit()
    assert audit.undriven and audit.max_drift_rel > DRIFT_WARNING
    (warning,) = [w for w in run_warnings(traj) if w.kind == "energy_drift"]
    assert audit.warnings == (warning,)
    assert warning.excess == (audit.max_drift_rel,)   # exact: the same number, not recomputed
    assert f"{100 * audit.max_drift_rel:.3g}%" in warning.message
    assert "undriven" in warning.message and "smaller dt" in warning.message


def test_rk4_at_a_small_step_does_not_warn_about_energy(planar2):
    traj = ud.simulate(planar2, (0.5, 0.8), None, 5.0, 1e-3, integrator="rk4")
    audit = traj.energy_audit()
    # RK4 at 1 ms: drift ~1e-8 of E_scale, six orders of magnitude under the 1 % threshold
    assert audit.undriven and audit.max_drift_rel < 1e-6
    assert "energy_drift" not in kinds(run_warnings(traj)) and audit.warnings == ()


def test_driven_or_damped_runs_are_not_judged_by_the_undriven_rule(planar2):
    """Energy is not conserved when torque or damping act: no ``energy_drift`` warning."""
    pd = make_controller("pd", planar2, target=(1.0, 0.5))
    driven = ud.simulate(planar2, (0.5, 0.8), None, 2.0, 1e-2, controller=pd)
    damped = ud.simulate(planar2, (0.5, 0.8), None, 2.0, 1e-2, damping=2.0)
    for traj in (driven, damped):
        audit = traj.energy_audit()
        assert not audit.undriven and audit.warnings == ()
        assert "energy_drift" not in kinds(run_warnings(traj))


# ------------------------------------------------------------------ step size
def test_step_larger_than_the_duration_warns(planar2, tmp_path):
    traj = ud.simulate(planar2, (0.5, 0.8), None, 0.01, 0.05, integrator="rk4")
    warnings = run_warnings(traj)
    assert kinds(warnings)[0] == "step_too_large"
    assert "0.05 s" in warnings[0].message and "0.01 s" in warnings[0].message
    # the warning is data that survives a save / load (duration and dt are in the metadata)
    loaded = ud.Trajectory.load(traj.save(tmp_path / "one_step.npz"))
    assert kinds(run_warnings(loaded))[0] == "step_too_large"
    # a step equal to or below the duration: no step warning
    fine = ud.simulate(planar2, (0.5, 0.8), None, 0.05, 0.05, integrator="rk4")
    assert "step_too_large" not in kinds(run_warnings(fine))
    assert step_warning(1e-3, 1.0) is None and step_warning(2.0, 1.0) is not None
    assert step_warning(1e-3, None) is None   # an older trajectory without a duration


# ------------------------------------------------------------------ position / velocity
def test_limit_warnings_name_the_joints_samples_and_excess(limited):
    traj = ud.simulate(limited, np.zeros(3), None, 1.0, 1e-3, integrator="rk4",
                       torque_limits=None)
    warnings = {w.kind: w for w in run_warnings(traj)}
    position, velocity = warnings["position_limit"], warnings["velocity_limit"]
    # which joints: exactly the tight limits (shoulder and lift positions; elbow and lift speeds)
    names = list(traj.joint_names)
    assert position.joints == tuple(j for j in names if j in ("shoulder", "lift"))
    assert velocity.joints == tuple(j for j in names if j in ("elbow", "lift"))
    for warning, outside in ((position, traj.position_violation),
                             (velocity, traj.velocity_violation)):
        columns = [names.index(j) for j in warning.joints]
        # how many: the trajectory's own per-sample flags, counted per joint
        assert warning.samples == tuple(int(outside[:, i].sum()) for i in columns)
        assert all(s > 0 for s in warning.samples)
        assert f"of {len(traj)} samples" in warning.message
        for joint in warning.joints:
            assert joint in warning.message
        for joint in set(names) - set(warning.joints):
            assert f"{joint} (" not in warning.message
    # by how much: recomputed here from q, dq and the limits (same float ops: exact to 1e-12)
    s, e, lift = (names.index(j) for j in ("shoulder", "elbow", "lift"))
    worst_q = {i: max(traj.lower[i] - traj.q[:, i].min(), traj.q[:, i].max() - traj.upper[i])
               for i in (s, lift)}
    worst_dq = {i: np.abs(traj.dq[:, i]).max() - traj.velocity_limits[i] for i in (e, lift)}
    assert np.allclose(position.excess, [worst_q[names.index(j)] for j in position.joints],
                       rtol=0, atol=1e-12)
    assert np.allclose(velocity.excess, [worst_dq[names.index(j)] for j in velocity.joints],
                       rtol=0, atol=1e-12)
    # units: a prismatic joint reads in metres
    assert "m past [-0.05, 0.05] m" in position.message and "rad past [-0.2, 0.2] rad" in (
        position.message)
    assert "m/s past 0.3 m/s" in velocity.message and "rad/s past 0.5 rad/s" in velocity.message
    audit = traj.torque_audit()
    assert audit.failed_limits == ("velocity", "position") and not audit.limits_ok
    assert audit.max_velocity_excess[e] == velocity.excess[velocity.joints.index("elbow")]


def test_a_run_inside_its_limits_has_no_limit_warnings(limited):
    traj = ud.simulate(limited, np.zeros(3), None, 0.005, 1e-3, integrator="rk4")
    assert [k for k in kinds(run_warnings(traj)) if k.endswith("_limit")] == []
    assert traj.torque_audit().limits_ok


# ------------------------------------------------------------------ the CLI
def test_cli_prints_warnings_on_stderr_and_in_the_summary(capsys):
    code = main(["simulate", U2, "--q0", "0.5,0.8", "--duration", "0.01", "--dt", "0.05",
                 "--quiet"])
    captured = capsys.readouterr()
    assert code == 0   # warnings do not fail a run
    assert "sanity warnings (2):" in captured.out
    assert "step_too_large:" in captured.out and "energy_drift:" in captured.out
    lines = [x for x in captured.err.splitlines() if x.startswith("urdfdyn simulate: warning:")]
    assert len(lines) == 2 and "larger than the duration" in lines[0]


def test_cli_says_when_there_is_nothing_to_warn_about(capsys):
    code = main(["simulate", U2, "--q0", "0.5,0.8", "--duration", "0.2", "--dt", "1e-3",
                 "--integrator", "rk4", "--quiet"])
    captured = capsys.readouterr()
    assert code == 0 and "sanity: no warnings" in captured.out
    assert "warning" not in captured.err


# ------------------------------------------------------------------ the classes, not examples
@pytest.mark.parametrize("dt", [1e-3, 2e-2])
def test_every_integrator_warns_exactly_when_an_undriven_run_drifts(dt):
    """For each registered integrator (a new one included), the warning is there iff the
    undriven run's drift exceeds 1 % of E_scale, and a warning always carries that number."""
    from urdfdyn.sim.integrators import INTEGRATORS

    engine = ud.PinocchioDynamics.from_urdf(str(URDF / "planar_3dof.urdf"))
    seen = set()
    for name in INTEGRATORS:
        try:
            traj = ud.simulate(engine, (0.5, 0.8, -0.3), None, 2.0, dt, integrator=name)
        except ud.errors.SimulationDiverged:
            continue
        audit = traj.energy_audit()
        warned = [w for w in run_warnings(traj) if w.kind == "energy_drift"]
        assert bool(warned) == (audit.max_drift_rel > DRIFT_WARNING), (name, dt)
        if warned:
            assert warned[0].excess == (audit.max_drift_rel,)
        seen.add(bool(warned))
    if dt == 2e-2:
        assert any(seen)   # at 20 ms at least one integrator drifts past 1 % (a warning seen)


def test_limit_warnings_match_the_recorded_violations_from_random_starts(limited):
    """Seeded random starts: the warned joints and counts are exactly the trajectory's flags."""
    rng = np.random.default_rng(9)
    names = list(limited.joint_names)
    for _ in range(12):
        q0 = rng.uniform(-0.25, 0.25, 3)
        dq0 = rng.uniform(-1.0, 1.0, 3)
        traj = ud.simulate(limited, q0, dq0, float(rng.uniform(0.01, 0.3)), 1e-3,
                           integrator="rk4", torque_limits=None)
        warnings = {w.kind: w for w in run_warnings(traj)}
        for kind, flags in (("position_limit", traj.position_violation),
                            ("velocity_limit", traj.velocity_violation)):
            counts = flags.sum(axis=0)
            expected = tuple(j for j, c in zip(names, counts, strict=True) if c)
            got = warnings.get(kind)
            assert (got.joints if got else ()) == expected
            if got:
                assert got.samples == tuple(int(c) for c in counts if c)
                assert all(e > 0 for e in got.excess)   # a violation is past the limit
