"""Integrators own their runs: the step rule of a subclass is always used, nothing carries over
from one run to the next, and the default path is the textbook loop of bare ``pin.aba`` calls."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import urdfdyn as ud
from urdfdyn.sim.integrators import (
    RK4,
    ExplicitEuler,
    ImplicitMidpoint,
    SemiImplicitEuler,
)

ARTICLE_Q0 = (0.5, 0.8)


def _bare_model(arm):
    """Pinocchio's model of the arm's URDF, built here without urdfdyn's loader or engine; its
    continuous joints read as revolute ones (same axis and inertia: the same dynamics), so that
    the loop takes joint angles."""
    model = pin.buildModelFromXML(arm.to_urdf().replace('type="continuous"', 'type="revolute"'))
    assert model.nq == model.nv == arm.n_dof
    model.gravity.linear = np.array([0.0, 0.0, -arm.gravity])
    return model, model.createData()


def test_article_energy_figure_from_an_independent_loop_of_bare_aba_calls(arm2, ref2):
    """The article's run (its 2-DOF arm, q0 = (0.5, 0.8) rad, zero torque, dt = 1 ms, 5 s,
    semi-implicit Euler), written here as the textbook loop ``dq += h·aba(q, dq, 0)``,
    ``q += h·dq`` on bare Pinocchio calls. simulate() groups the arithmetic as
    ``(q', dq') = [[1, h, h²], [0, 1, h]]·(q, dq, ddq)``; the two differ by rounding only,
    amplified over 5000 steps of a double pendulum to < 1e-9 rad (measured 1.1e-12). The
    energy figure is then the loop's own: max |E − E0| agrees to 1e-9 J, and it is above
    1 % of E_scale, so the article's "conserved within 1 %" does not hold."""
    model, data = _bare_model(arm2)
    h, steps = 1e-3, 5000
    q, dq, zero = np.array(ARTICLE_Q0), np.zeros(2), np.zeros(2)
    Q, V = [q.copy()], [dq.copy()]
    for _ in range(steps):
        dq = dq + h * pin.aba(model, data, q, dq, zero)
        q = q + h * dq
        Q.append(q.copy())
        V.append(dq.copy())
    Q, V = np.array(Q), np.array(V)
    E = np.array([pin.computeKineticEnergy(model, data, x, v) +
                  pin.computePotentialEnergy(model, data, x) for x, v in zip(Q, V, strict=True)])
    drift = float(np.max(np.abs(E - E[0])))
    KE = np.array([pin.computeKineticEnergy(model, data, x, v) for x, v in zip(Q, V, strict=True)])
    PE = E - KE
    scale = KE.max() + PE.max() - PE.min()

    traj = ud.simulate(ref2, ARTICLE_Q0, (0.0, 0.0), 5.0, h)
    assert np.max(np.abs(traj.q - Q)) < 1e-9 and np.max(np.abs(traj.dq - V)) < 1e-9
    audit = traj.energy_audit()
    assert audit.max_drift == pytest.approx(drift, abs=1e-9)
    assert audit.scale == pytest.approx(scale, abs=1e-9)
    assert drift / scale > 0.01            # the article's claim fails (measured 1.73 %)


def test_default_run_is_bitwise_the_matrix_form_loop(arm2, ref2):
    """The same run as the loop the simulator had before integrators owned their stepping
    (one ``pin.aba`` and one ``F·(q, dq, ddq)`` per step), written here independently: the
    trajectory is bitwise equal, so the refactor changed no number on this path."""
    model, data = _bare_model(arm2)
    h, steps = 1e-3, 2000
    F = np.array([[1.0, h, h * h], [0.0, 1.0, h]])
    Z = np.zeros((steps + 1, 3, 2))
    Z[0, 0] = ARTICLE_Q0
    for k in range(steps):
        Z[k, 2] = pin.aba(model, data, Z[k, 0], Z[k, 1], np.zeros(2))
        Z[k + 1, :2] = F @ Z[k]
    traj = ud.simulate(ref2, ARTICLE_Q0, None, steps * h, h)
    assert np.array_equal(traj.q, Z[:, 0]) and np.array_equal(traj.dq, Z[:, 1])
    assert np.array_equal(traj.ddq[:-1], Z[:-1, 2])


def _counting(base):
    class Counting(base):
        calls = 0

        def _step(self, plant, q, dq, h, q_out, dq_out):
            type(self).calls += 1
            return super()._step(plant, q, dq, h, q_out, dq_out)

    return Counting


@pytest.mark.parametrize("base", [RK4, SemiImplicitEuler, ExplicitEuler, ImplicitMidpoint])
@pytest.mark.parametrize("with_controller", [False, True])
def test_a_subclass_step_rule_is_always_honoured(ref2, base, with_controller):
    """A subclass overriding the step rule gets exactly one call per step, whether or not the
    run could take its base class's fast path (no controller, every step recorded)."""
    cls = _counting(base)
    controller = ud.controllers.zero_torque(ref2) if with_controller else None
    traj = ud.simulate(ref2, ARTICLE_Q0, None, 0.1, 1e-3, integrator=cls(), controller=controller)
    assert cls.calls == 100 == traj.metadata["steps"]
    plain = ud.simulate(ref2, ARTICLE_Q0, None, 0.1, 1e-3, integrator=base(),
                        controller=controller)
    assert np.array_equal(traj.q, plain.q)   # super()._step: the same numbers


def test_a_subclass_overriding_the_public_step_is_honoured_too(ref2):
    calls = []

    class Logged(RK4):
        def step(self, plant, q, dq, h, q_out, dq_out):
            calls.append(h)
            return super().step(plant, q, dq, h, q_out, dq_out)

    ud.simulate(ref2, ARTICLE_Q0, None, 0.05, 1e-3, integrator=Logged())
    assert len(calls) == 50


def test_a_new_tableau_keeps_the_shared_rule_and_its_fast_path(ref2):
    """A subclass that only brings its own Butcher tableau (Heun's method) keeps the shared
    step rule, so it may run fast; fast and general runs agree bitwise (same arithmetic)."""
    class Heun(ExplicitEuler):
        name, order = "heun", 2
        A = np.array([[0.0, 0.0], [1.0, 0.0]])
        B = np.array([0.5, 0.5])
        C = np.array([0.0, 1.0])

    fast = ud.simulate(ref2, ARTICLE_Q0, None, 0.2, 1e-3, integrator=Heun())
    general = ud.simulate(ref2, ARTICLE_Q0, None, 0.2, 1e-3, integrator=Heun(),
                          controller=ud.controllers.zero_torque(ref2))
    assert np.array_equal(fast.q, general.q) and np.array_equal(fast.dq, general.dq)
    rk4 = ud.simulate(ref2, ARTICLE_Q0, None, 0.2, 1e-3, integrator="rk4")
    # order 2 at h = 1e-3 over 0.2 s: ~1e-6 rad from RK4's (near exact) run; not RK4 itself
    assert 1e-12 < np.max(np.abs(fast.q - rk4.q)) < 1e-4


def test_per_run_statistics_do_not_leak_between_runs(ref2):
    """implicit_midpoint's largest iteration count is a statistic of the run: the same instance
    run twice gives identical metadata, and a hard run (dt = 20 ms) before an easy one
    (dt = 1 ms) does not show in the easy one's figure."""
    integ = ImplicitMidpoint()
    easy = dict(q0=ARTICLE_Q0, dq0=None, duration=0.05, dt=1e-3, integrator=integ)
    first = ud.simulate(ref2, **easy)
    hard = ud.simulate(ref2, ARTICLE_Q0, None, 0.4, 2e-2, integrator=integ)
    second = ud.simulate(ref2, **easy)
    used = first.metadata["integrator_stats"]["max_iterations_used"]
    assert hard.metadata["integrator_stats"]["max_iterations_used"] > used >= 1
    assert second.metadata == first.metadata
    assert np.array_equal(second.q, first.q)
    fresh = ud.simulate(ref2, **{**easy, "integrator": ImplicitMidpoint()})
    assert fresh.metadata == first.metadata
    assert not vars(integ).keys() - {"tol", "max_iter"}   # the instance holds settings only


def test_saved_trajectory_keeps_the_run_statistics(ref2, tmp_path):
    traj = ud.simulate(ref2, ARTICLE_Q0, None, 0.02, 1e-3, integrator="implicit_midpoint")
    back = ud.Trajectory.load(traj.save(tmp_path / "run.npz"))
    assert back.metadata["integrator_stats"] == traj.metadata["integrator_stats"]
