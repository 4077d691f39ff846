"""simulate(): engines, lean paths, energy audit, limits, saturation, damping, divergence."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.model.robot import from_text
from urdfdyn.sim.audits import energy_audit, energy_scale

ARTICLE_Q0 = (0.5, 0.8)


def test_simulate_is_the_function_even_after_importing_the_module():
    import urdfdyn.sim.simulator  # noqa: F401
    assert callable(ud.simulate) and ud.simulate.__module__ == "urdfdyn.sim.simulator"


@pytest.mark.parametrize("integrator", ["semi_implicit_euler", "rk4", "implicit_midpoint"])
def test_every_engine_gives_the_same_run(arm2, ref2, integrator):
    """Pinocchio (lean path) and both hand engines (generic path) over 0.5 s: the engines agree
    to ~1e-14 per call; 500 steps of a smooth swing amplify that to < 1e-9."""
    runs = [ud.simulate(e, (-1.0, 0.4), (0.3, 0.0), 0.5, 1e-3, integrator=integrator)
            for e in (ref2, ud.LagrangianDynamics(arm2), ud.NewtonEulerDynamics(arm2))]
    for other in runs[1:]:
        assert np.max(np.abs(other.q - runs[0].q)) < 1e-9
        assert np.max(np.abs(other.dq - runs[0].dq)) < 1e-9


@pytest.mark.parametrize("integrator", ["semi_implicit_euler", "rk4", "explicit_euler"])
@pytest.mark.parametrize("engine", ["pinocchio", "lagrangian"])
def test_fast_path_equals_general_loop(arm6, ref6, integrator, engine):
    """No controller takes the integrator's fast path; a zero-torque controller its general loop
    (one step() per step). The fast path does the step rule's own arithmetic: bitwise equal."""
    dyn = ref6 if engine == "pinocchio" else ud.LagrangianDynamics(arm6)
    rng = np.random.default_rng(2)
    q0 = rng.uniform(-1, 1, 6)
    lean = ud.simulate(dyn, q0, None, 0.3, 1e-3, integrator=integrator)
    general = ud.simulate(dyn, q0, None, 0.3, 1e-3, integrator=integrator,
                          controller=ud.controllers.zero_torque(dyn))
    assert np.array_equal(lean.q, general.q) and np.array_equal(lean.dq, general.dq)
    assert np.array_equal(lean.ddq, general.ddq)


def test_recorded_shapes_times_and_metadata(ref2):
    traj = ud.simulate(ref2, ARTICLE_Q0, None, 0.1, 1e-3, record_every=30)
    assert len(traj) == 100 // 30 + 2                # 0, 30, 60, 90, and the final state
    assert traj.t[-1] == pytest.approx(0.1, abs=1e-15)
    assert traj.q.shape == traj.dq.shape == traj.ddq.shape == traj.tau.shape == (len(traj), 2)
    meta = traj.metadata
    assert meta["integrator"] == "semi_implicit_euler" and meta["engine"] == "pinocchio"
    assert meta["dt"] == 1e-3 and meta["urdfdyn_version"] == ud.__version__
    assert len(meta["urdf_sha256"]) == 64 and meta["controller"].startswith("zero torque")
    full = ud.simulate(ref2, ARTICLE_Q0, None, 0.1, 1e-3)
    assert np.allclose(full.q[[0, 30, 60, 90, 100]], traj.q, rtol=0, atol=1e-15)


def test_article_example_energy_figure_rk4(ref2):
    """The article's check (its arm, q0 = (0.5, 0.8), zero torque, dt = 1 ms, 5 s) with RK4:
    < 1e-6 of E_scale (the issue's bound; measured 1.5e-8). The semi-implicit Euler figure is
    checked against an independent loop of bare pin.aba calls in test_sim_runs.py."""
    rk4 = ud.simulate(ref2, ARTICLE_Q0, (0, 0), 5.0, 1e-3, integrator="rk4").energy_audit()
    assert rk4.max_drift_rel < 1e-6


def test_energy_scale_does_not_depend_on_the_potential_zero(ref2):
    traj = ud.simulate(ref2, ARTICLE_Q0, None, 0.5, 1e-3)
    shifted = ud.Trajectory(t=traj.t, q=traj.q, dq=traj.dq, ddq=traj.ddq, tau=traj.tau,
                            kinetic=traj.kinetic_energy, potential=traj.potential_energy + 123.0)
    a, b = energy_audit(traj), energy_audit(shifted)
    assert a.scale == pytest.approx(b.scale, rel=1e-12)
    assert a.max_drift_rel == pytest.approx(b.max_drift_rel, rel=1e-9)
    assert a.initial + 123.0 == pytest.approx(b.initial, rel=1e-12)
    assert energy_scale([0.0, 2.0], [1.0, -1.0]) == 4.0


def test_energy_matches_the_engine(ref2):
    traj = ud.simulate(ref2, ARTICLE_Q0, None, 0.2, 1e-3)
    assert np.allclose(traj.energy["kinetic"], ref2.kinetic_energy(traj.q, traj.dq), atol=1e-12)
    assert np.allclose(traj.potential_energy, ref2.potential_energy(traj.q), atol=1e-12)
    assert np.allclose(traj.energy["total"], traj.kinetic_energy + traj.potential_energy,
                       rtol=0, atol=1e-12)  # a sum of the two: rounding only


def test_work_energy_balance_of_a_driven_run(ref2):
    """PD + gravity with RK4: the torque is held over each step, so its work Σ τ·Δq is exact
    and E(t) − E(0) − W(t) is RK4's own error: < 1e-6 of E_scale (measured ~1e-11)."""
    ctrl = ud.controllers.pd_gravity(ref2, target=(1.0, 0.5), kp=50, kd=10)
    traj = ud.simulate(ref2, (0.0, 0.0), None, 2.0, 1e-3, controller=ctrl, integrator="rk4",
                       torque_limits=None)
    audit = traj.energy_audit()
    assert abs(audit.work) > 1.0                      # the controller really did work
    assert audit.max_drift_rel < 1e-6


def test_damping_from_the_urdf_dissipates_and_balances():
    """Viscous damping 0.5 N·m·s/rad and Coulomb friction 0.05 N·m from <dynamics>. With RK4 at
    1 ms the balance E − E0 − W_p (W_p by the trapezoid rule) holds to 1e-4 of E_scale (the
    trapezoid error, O(dt²)); energy falls."""
    arm = ud.PlanarArm("damped", [ud.Link(1.0, 0.6, 0.03, damping=0.5, friction=0.05),
                                  ud.Link(0.8, 0.5, 0.02, damping=0.5, friction=0.05)])
    ref = ud.PinocchioDynamics(from_text(arm.to_urdf()))
    assert np.array_equal(ref.limits().damping, [0.5, 0.5])  # read back
    free = ud.simulate(ref, ARTICLE_Q0, None, 2.0, 1e-3, integrator="rk4")
    damped = ud.simulate(ref, ARTICLE_Q0, None, 2.0, 1e-3, integrator="rk4", damping=True)
    assert np.max(np.abs(free.q - damped.q)) > 0.1
    audit = damped.energy_audit()
    assert audit.passive_work < -1.0 and audit.final < audit.initial
    assert audit.max_drift_rel < 1e-4
    lag = ud.simulate(ud.LagrangianDynamics(arm), ARTICLE_Q0, None, 2.0, 1e-3,
                      integrator="rk4", damping=True)      # planar engines read the links
    assert np.max(np.abs(lag.q - damped.q)) < 1e-9
    viscous = ud.simulate(ref, ARTICLE_Q0, None, 0.5, 1e-3, damping=[0.5, 0.5])
    assert viscous.passive_work[-1] < 0


def test_torque_saturation_is_applied_and_recorded(ref2):
    ctrl = ud.controllers.pd_gravity(ref2, target=(1.0, 0.5), kp=50, kd=10)
    traj = ud.simulate(ref2, (0.0, 0.0), None, 1.0, 1e-3, controller=ctrl)  # URDF: 20, 10 N·m
    assert np.array_equal(traj.torque_limits, [20.0, 10.0])
    assert np.all(np.abs(traj.tau) <= traj.torque_limits)
    assert traj.saturated.any()
    assert np.array_equal(traj.saturated, np.abs(traj.tau_cmd) > traj.torque_limits)
    assert np.array_equal(traj.tau[traj.saturated],
                          np.sign(traj.tau_cmd[traj.saturated]) *
                          np.broadcast_to(traj.torque_limits, traj.tau.shape)[traj.saturated])
    audit = traj.torque_audit()
    assert not audit.within_limits and audit.saturations == int(traj.saturated.sum())
    # at t = 0: g(0) + kp·(1 rad) on joint 1, exact up to rounding
    assert traj.tau_cmd[0, 0] == pytest.approx(ref2.gravity_vector([0.0, 0.0])[0] + 50.0,
                                               rel=1e-12)
    assert audit.max_commanded[0] >= traj.tau_cmd[0, 0]
    assert "NO" in audit.to_text()
    free = ud.simulate(ref2, (0.0, 0.0), None, 1.0, 1e-3, controller=ctrl, torque_limits=None)
    assert not free.saturated.any() and np.max(np.abs(free.tau)) > 20
    given = ud.simulate(ref2, (0.0, 0.0), None, 0.2, 1e-3, controller=ctrl, torque_limits=5.0)
    assert np.max(np.abs(given.tau)) <= 5.0


def test_position_and_velocity_limit_violations_are_recorded():
    arm = ud.PlanarArm("limited", [ud.Link(1.0, 0.6, 0.03, lower=-0.5, upper=1.0, velocity=1.0),
                                   ud.Link(0.8, 0.5, 0.02, lower=-1.0, upper=1.0, velocity=1.0)])
    ref = ud.PinocchioDynamics(from_text(arm.to_urdf()))
    traj = ud.simulate(ref, (0.0, 0.0), None, 1.0, 1e-3)       # falls through q1 = -0.5
    assert traj.position_violation[:, 0].any() and not traj.position_violation[0].any()
    assert np.array_equal(traj.position_violation[:, 0], traj.q[:, 0] < -0.5)
    assert traj.velocity_violation.any()
    audit = traj.torque_audit()
    assert audit.position_violations[0] == traj.position_violation[:, 0].sum() > 0


def test_divergence_on_nan_names_step_and_time_and_keeps_the_partial_run(ref2):
    def bad(q, dq, t):
        return np.array([np.nan, 0.0]) if t >= 0.1 else np.zeros(2)

    with pytest.raises(ud.errors.SimulationDiverged) as info:
        ud.simulate(ref2, ARTICLE_Q0, None, 1.0, 1e-3, controller=bad, torque_limits=None)
    exc = info.value
    # the NaN torque is applied over step 100 (t = 0.1 s); state 101 is the first bad one
    assert exc.step == 101 and exc.time == pytest.approx(0.101, rel=1e-12)  # 101 · dt
    assert "step 101" in str(exc) and "t = 0.101" in str(exc)
    assert len(exc.trajectory) == 101 and np.isfinite(exc.trajectory.q).all()


def test_divergence_on_an_exploding_state(ref2):
    with pytest.raises(ud.errors.SimulationDiverged) as info:       # explicit Euler, far too coarse
        ud.simulate(ref2, ARTICLE_Q0, None, 200.0, 0.2, integrator="explicit_euler")
    assert info.value.step > 0 and np.isfinite(info.value.trajectory.q).all()
    with pytest.raises(ud.errors.SimulationDiverged, match="step 1 "):   # lean loop, rk4
        ud.simulate(ref2, ARTICLE_Q0, (1e7, 0.0), 0.1, 1e-3, integrator="rk4", max_state=1e7)


@pytest.mark.parametrize("kwargs, match", [
    (dict(q0=(0.1,)), "q0 must have 2"),
    (dict(q0=(0.1, 0.2, 0.3)), "q0 must have 2"),
    (dict(dq0=(0.1,)), "dq0 must have 2"),
    (dict(dt=0.0), "dt must be > 0"),
    (dict(dt=-1e-3), "dt must be > 0"),
    (dict(duration=0.0), "duration must be > 0"),
    (dict(integrator="leapfrog"), "unknown integrator"),
    (dict(record_every=0), "record_every"),
    (dict(torque_limits="motor"), "torque_limits"),
    (dict(q0=(np.nan, 0.0)), "finite"),
])
def test_bad_arguments(ref2, kwargs, match):
    args = dict(q0=ARTICLE_Q0, dq0=None, duration=0.1, dt=1e-3)
    args.update(kwargs)
    with pytest.raises(ud.errors.InvalidInput, match=match):
        ud.simulate(ref2, **args)


def test_controller_returning_the_wrong_shape(ref2):
    with pytest.raises(ud.errors.InvalidInput, match="controller returned shape"):
        ud.simulate(ref2, ARTICLE_Q0, None, 0.1, 1e-3, controller=lambda q, dq, t: np.zeros(3))


def test_progress_callback(ref2):
    calls = []
    ud.simulate(ref2, ARTICLE_Q0, None, 3.0, 1e-3, progress=lambda d, n: calls.append((d, n)))
    assert calls[-1] == (3000, 3000) and len(calls) >= 3


def test_a_single_state_user_engine_works(arm2, ref2):
    """An engine that takes one state at a time (like the article's classes) and has no
    kinetic_energy: the simulator loops, and the energy falls back to ½ dqᵀ M dq."""
    lag = ud.LagrangianDynamics(arm2)

    class Mine:
        n_dof, joint_names = 2, ("joint1", "joint2")

        def forward_dynamics(self, q, dq, tau):
            assert np.shape(q) == (2,)
            return lag.forward_dynamics(q, dq, tau)

        def mass_matrix(self, q):
            assert np.shape(q) == (2,)
            return lag.mass_matrix(q)

        def potential_energy(self, q):
            assert np.shape(q) == (2,)
            return lag.potential_energy(q)

    mine = ud.simulate(Mine(), ARTICLE_Q0, None, 0.2, 1e-3, integrator="rk4")
    ref = ud.simulate(ref2, ARTICLE_Q0, None, 0.2, 1e-3, integrator="rk4")
    assert np.max(np.abs(mine.q - ref.q)) < 1e-10
    assert np.allclose(mine.total_energy, ref.total_energy, rtol=0, atol=1e-10)


def test_floating_base_robots_simulate_on_their_configuration():
    """A free-flyer body is no longer refused: its state is Pinocchio's configuration (nq = 7)."""
    text = """<robot name="flyer"><link name="base"><inertial><mass value="1"/>
      <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"""
    robot = from_text(text, floating_base=True)
    traj = ud.simulate(ud.PinocchioDynamics(robot), np.zeros(6), None, 0.01, 1e-3)
    assert traj.configuration is not None and traj.configuration.shape == (11, 7)
    assert traj.q.shape == (11, 6)
    # falling from rest under 9.81 m/s²: z = -g t² / 2 up to semi-implicit Euler's O(dt) error
    # (its z after k steps is -g dt² k (k + 1) / 2: 5.4e-4 m at 10 steps vs 4.9e-4 exact)
    assert abs(traj.configuration[-1, 2] + 9.81 * 1e-3**2 * 10 * 11 / 2) < 1e-12


def test_a_run_that_moves_no_energy_reports_rounding_as_small(ref2):
    """Gravity compensation from rest: E_scale is ~0; the relative drift must not read as large."""
    from urdfdyn.sim.controllers import gravity_compensation
    traj = ud.simulate(ref2, [0.3, -0.2], [0.0, 0.0], duration=0.5, dt=1e-3,
                       controller=gravity_compensation(ref2))
    audit = energy_audit(traj)
    assert audit.scale < 1e-9                   # nothing moves
    assert audit.max_drift_rel < 1e-6           # rounding of E (~1e-15 J) against 1e-8·|E|
