"""Newton–Euler forward dynamics by the articulated-body recursion (O(n), no M) agrees with the
Cholesky solve M⁻¹(τ − h) it replaces and with Pinocchio's ABA; one state, a batch and a batch
split into chunks give the same q̈; the singular-M policy is the engine contract's."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from support.numerics import EXACT, rel_err
from urdfdyn.engines._planar_aba import chunk_states
from urdfdyn.model.robot import from_text

EPS = np.finfo(float).eps


def _random_arm(rng: np.random.Generator, n: int) -> ud.PlanarArm:
    """Masses 0.1–5 kg, lengths 0.1–2 m, inertias (0.02–0.5)·m·L², com ratios in [0, 1]."""
    links = []
    for _ in range(n):
        m, L = rng.uniform(0.1, 5.0), rng.uniform(0.1, 2.0)
        links.append(ud.Link(mass=m, length=L, inertia=rng.uniform(0.02, 0.5) * m * L * L,
                             com_ratio=rng.uniform()))
    return ud.PlanarArm("random_arm", links, gravity=float(rng.choice([9.81, 3.71, 0.0])))


def _states(rng: np.random.Generator, n: int, batch: int):
    return (rng.uniform(-np.pi, np.pi, (batch, n)), rng.uniform(-2, 2, (batch, n)),
            rng.uniform(-20, 20, (batch, n)))


def _conditioned_error(actual, expected, M) -> np.ndarray:
    """Per state ‖Δq̈‖ / ‖q̈‖ in units of κ(M)·eps (the accuracy any backward-stable way of
    solving M q̈ = τ − h can promise)."""
    kappa = np.linalg.cond(M)
    scale = np.linalg.norm(expected, axis=-1)
    return np.linalg.norm(actual - expected, axis=-1) / scale / (kappa * EPS)


@pytest.mark.parametrize("n", list(range(1, 31)))
def test_aba_equals_the_solve_and_pinocchio(n):
    rng = np.random.default_rng(1000 + n)
    arm = _random_arm(rng, n)
    ne = ud.NewtonEulerDynamics(arm)
    pin = ud.PinocchioDynamics(from_text(arm.to_urdf(), geometry=False), gravity=arm.gravity)
    q, dq, tau = _states(rng, n, 40)
    ddq = ne.forward_dynamics(q, dq, tau)
    M = ne.mass_matrix(q)
    # both are backward-stable solutions of M q̈ = τ − h: they may differ by about κ(M)·eps
    # relative to |q̈| (measured ≤ 6 κ·eps at n = 1, ≤ 0.3 κ·eps for n ≥ 3); 64·n κ·eps allows
    # for the n-step recursions' rounding, and is still ~1e-6 at n = 30 (a wrong recursion
    # differs by O(1))
    bound = 64 * n
    assert _conditioned_error(ddq, ne._forward_by_solve(q, dq, tau), M).max() <= bound
    assert _conditioned_error(ddq, pin.forward_dynamics(q, dq, tau), M).max() <= bound


def test_one_state_a_batch_and_chunks_agree():
    """The scalar recursion (one state) and the vectorised one (a batch larger than one chunk,
    so split in several) evaluate the same formulas in the same order: rounding only."""
    rng = np.random.default_rng(7)
    n = 12
    arm = _random_arm(rng, n)
    ne = ud.NewtonEulerDynamics(arm)
    batch = 2 * chunk_states(n) + 5
    q, dq, tau = _states(rng, n, batch)
    ddq = ne.forward_dynamics(q, dq, tau)
    singles = np.array([ne.forward_dynamics(q[i], dq[i], tau[i]) for i in range(0, batch, 97)])
    # the same operations in the same order, except numpy's vs libm's cos/sin (1 ulp), which
    # κ(M) amplifies: compare in units of κ(M)·eps, as against the solve
    M = ne.mass_matrix(q[::97])
    assert _conditioned_error(singles, ddq[::97], M).max() <= 64 * n
    # the chunk seams: each chunk is an independent call on its rows
    seam = slice(chunk_states(n) - 3, chunk_states(n) + 3)
    part = ne.forward_dynamics(q[seam], dq[seam], tau[seam])
    assert rel_err(part, ddq[seam]) <= EXACT   # same code path on the same rows: rounding only


def test_aba_of_id_is_the_acceleration():
    """ABA(q, dq, RNEA(q, dq, ddq)) = ddq (Pinocchio's own structural check)."""
    rng = np.random.default_rng(3)
    for n in (2, 6, 24):
        arm = _random_arm(rng, n)
        ne = ud.NewtonEulerDynamics(arm)
        q, dq, _ = _states(rng, n, 30)
        ddq = rng.uniform(-5, 5, (30, n))
        back = ne.forward_dynamics(q, dq, ne.inverse_dynamics(q, dq, ddq))
        assert _conditioned_error(back, ddq, ne.mass_matrix(q)).max() <= 64 * n   # as above


def test_a_massless_tip_in_a_large_batch_is_named():
    """The singular-M policy read from the diagonal the recursion carries: the joint is named
    (the contract test covers batches of 1 and 50; here several chunks)."""
    arm = ud.PlanarArm("tip", [ud.Link(mass=1.0, length=0.5, inertia=0.02)] * 3
                       + [ud.Link(mass=5e-324, length=0.5, inertia=5e-324)])
    ne = ud.NewtonEulerDynamics(arm)
    rng = np.random.default_rng(0)
    q, dq, tau = _states(rng, 4, 3 * chunk_states(4))
    with pytest.raises(ud.errors.InvalidModel) as info:
        ne.forward_dynamics(q, dq, tau)
    assert info.value.joint == ne.joint_names[3]
