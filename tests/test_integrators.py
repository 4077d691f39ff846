"""Integrators: tableau invariants, observed convergence orders, long-run energy behaviour."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.sim.integrators import (
    INTEGRATORS,
    RK4,
    ExplicitEuler,
    ExplicitRungeKutta,
    ImplicitMidpoint,
    get_integrator,
)
from urdfdyn.sim.plants import Plant

SWING_Q0 = (-1.2, 0.3)  # 0.37 rad from hanging: a smooth swing, no near-singular motion
SWING_T = 0.5


@pytest.mark.parametrize("cls", [ExplicitEuler, RK4])
def test_butcher_tableau_invariants(cls):
    # exact rational coefficients: the sums are exact to rounding (1e-15)
    assert np.allclose(np.triu(cls.A), 0.0, atol=0)            # explicit: strictly lower
    assert np.allclose(cls.A.sum(axis=1), cls.C, atol=1e-15)   # row sums = nodes
    assert cls.B.sum() == pytest.approx(1.0, abs=1e-15)        # weights sum to 1
    assert cls.C[0] == 0.0


def test_rk4_stage_matrices_equal_the_textbook_step(ref2):
    """The (q, dq, a)-matrix form of the tableau is the classical RK4 on y = (q, dq): one step
    of ``simulate`` (its fast loop without a controller, its general loop with a zero-torque
    one) and of the public ``RK4().step`` equal the textbook step on the engine's forward
    dynamics."""
    rng = np.random.default_rng(1)
    q, dq, h = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), 0.01
    tau = np.zeros(2)

    def f(y):
        return np.concatenate([y[2:], ref2.forward_dynamics(y[:2], y[2:], tau)])

    y = np.concatenate([q, dq])
    k1 = f(y)
    k2 = f(y + h / 2 * k1)
    k3 = f(y + h / 2 * k2)
    k4 = f(y + h * k3)
    expected = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    fast = ud.simulate(ref2, q, dq, h, h, integrator="rk4")
    general = ud.simulate(ref2, q, dq, h, h, integrator="rk4",
                          controller=ud.controllers.zero_torque(ref2))
    q1, dq1 = np.empty(2), np.empty(2)
    RK4().step(Plant(ref2), q, dq, h, q1, dq1)
    # same arithmetic regrouped: rounding only (1e-14 relative to O(1) states)
    for traj in (fast, general):
        assert len(traj) == 2 and traj.t[-1] == pytest.approx(h, abs=1e-15)
        assert np.allclose(np.concatenate([traj.q[-1], traj.dq[-1]]), expected, rtol=0,
                           atol=1e-13)
        assert np.allclose(traj.ddq[0], k1[2:], rtol=0, atol=1e-13)
    assert np.allclose(np.concatenate([q1, dq1]), expected, rtol=0, atol=1e-13)


@pytest.mark.parametrize("name, steps, expected", [
    ("explicit_euler", (4e-3, 2e-3, 1e-3), 1),
    ("semi_implicit_euler", (4e-3, 2e-3, 1e-3), 1),
    ("rk4", (2e-2, 1e-2, 5e-3), 4),
    ("implicit_midpoint", (1e-2, 5e-3, 2.5e-3), 2),
])
def test_observed_convergence_order(ref2, name, steps, expected):
    """Global error at T = 0.5 s under step halving; reference: RK4 at dt = 1e-4 (error ~1e-14,
    far below the smallest error measured here, ~7e-8). Observed orders are within 0.25 of the
    nominal one (measured: 1.01, 0.98, 4.09, 2.00 on the finest pair)."""
    exact = ud.simulate(ref2, SWING_Q0, None, SWING_T, 1e-4, integrator="rk4")
    x = np.concatenate([exact.q[-1], exact.dq[-1]])
    errors = []
    for h in steps:
        traj = ud.simulate(ref2, SWING_Q0, None, SWING_T, h, integrator=name)
        errors.append(np.max(np.abs(np.concatenate([traj.q[-1], traj.dq[-1]]) - x)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert abs(orders[-1] - expected) < 0.25, orders
    assert get_integrator(name).order == expected


def test_implicit_midpoint_has_no_secular_drift_where_semi_implicit_euler_does(ref2):
    """60 s torque-free swing of the 2-DOF arm from the article's start, dt = 1e-2.

    Secular drift = change of the mean energy error between the first and the last 10 s.
    Measured: implicit midpoint ~3e-3 J (bounded oscillation, max |ΔE| ~0.2 J), semi-implicit
    Euler ~10 J on an E_scale of ~30 J. The bounds (0.05 J, 3 J) leave an order of magnitude.
    """
    def secular(name):
        traj = ud.simulate(ref2, (0.5, 0.8), None, 60.0, 1e-2, integrator=name)
        drift = traj.energy_audit().drift
        first, last = drift[traj.t <= 10.0], drift[traj.t >= 50.0]
        return abs(last.mean() - first.mean()), traj.energy_audit()

    mid, mid_audit = secular("implicit_midpoint")
    semi, _ = secular("semi_implicit_euler")
    assert mid < 0.05
    assert mid_audit.max_drift_rel < 0.02      # bounded: within 2% of E_scale over 60 s
    assert semi > 3.0                          # M(q) varies: not symplectic on (q, dq)


def test_implicit_midpoint_reports_its_tolerance_and_failure(ref2):
    integ = ImplicitMidpoint(tol=1e-12, max_iter=2)
    with pytest.raises(ud.errors.SimulationDiverged, match="did not converge"):
        ud.simulate(ref2, (0.5, 0.8), None, 0.1, 1e-2, integrator=integ)
    assert "1e-12" in ImplicitMidpoint().describe()
    with pytest.raises(ud.errors.InvalidInput):
        ImplicitMidpoint(tol=0)


def test_names_hyphens_and_unknown():
    assert set(INTEGRATORS) == {"explicit_euler", "semi_implicit_euler", "rk4",
                                "implicit_midpoint"}
    assert isinstance(get_integrator("semi-implicit-euler"), INTEGRATORS["semi_implicit_euler"])
    assert isinstance(get_integrator(RK4), RK4)
    assert issubclass(RK4, ExplicitRungeKutta)
    with pytest.raises(ud.errors.InvalidInput, match="rk4"):
        get_integrator("rk5")
