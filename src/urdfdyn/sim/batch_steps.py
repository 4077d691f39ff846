"""The integrators' step rules vectorised over a batch of runs: states of shape (B, n).

Each rule does, per run, the arithmetic of its single-run rule (:mod:`urdfdyn.sim.symplectic`,
:mod:`urdfdyn.sim.runge_kutta`) with the engine's batched functions in place of the single-state
ones: semi-implicit Euler is one product ``F·(q, dq, ddq)`` over all runs, an explicit
Runge–Kutta scheme its stage products over all runs, and the implicit midpoint rule a fixed-point
iteration in which a run stops iterating once it has converged (so each run takes the iterations
its single run takes). The plant (:class:`BatchPlant`) calls ``engine.forward_dynamics`` once per
stage for the whole batch.

A user's Integrator subclass that overrides the step rule has no batched form: :func:`batch_rule`
refuses it (run it per state with :func:`urdfdyn.simulate`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInput
from .plants import passive_torque
from .runge_kutta import ExplicitRungeKutta
from .symplectic import ImplicitMidpoint, SemiImplicitEuler

if TYPE_CHECKING:
    from ..engines.base import Engine
    from .integrator import Integrator

__all__ = ["BatchPlant", "BatchRule", "batch_rule"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
BatchRule = Callable[["BatchPlant", FloatArray, FloatArray, float],
                     tuple[FloatArray, FloatArray, FloatArray, "BoolArray | None"]]
"""``(plant, q, dq, h) -> (ddq at the start, q', dq', failed or None)``, arrays (B, n);
``failed`` (B,) marks runs whose implicit solve did not converge."""


class BatchPlant:
    """One engine, the held torques of B runs and passive joint torques (states (B, n)).

    Args:
        engine: the engine simulated (its batched ``forward_dynamics``, ``mass_matrix``,
            ``coriolis_matrix``, ``gravity_vector`` are called with (B, n) arrays).
        damping: viscous coefficients [N·m·s/rad], (n,), or ``None``.
        friction: Coulomb friction [N·m], (n,), or ``None`` (regularised as in
            :class:`~urdfdyn.sim.plants.Plant`).
        runs: B.

    Attributes:
        tau: torques held over the current step [N·m], (B, n).
        iterations: per run, the largest fixed-point iteration count used (implicit midpoint).
    """

    def __init__(self, engine: Engine, damping: ArrayLike | None, friction: ArrayLike | None,
                 runs: int) -> None:
        n = int(engine.n_dof)
        self.engine = engine
        self.forward = engine.forward_dynamics
        self.tau: FloatArray = np.zeros((runs, n))
        self.damping = None if damping is None or not np.any(damping) else np.asarray(damping)
        self.friction = None if friction is None or not np.any(friction) else np.asarray(friction)
        self.passive_active = self.damping is not None or self.friction is not None
        self.iterations = np.zeros(runs, dtype=int)

    def passive(self, dq: FloatArray) -> FloatArray:
        """Passive joint torques [N·m], (B, n), at velocities ``dq`` [rad/s]."""
        return passive_torque(self.damping, self.friction, dq)

    def total_tau(self, dq: FloatArray) -> FloatArray:
        """Held plus passive torque [N·m], (B, n)."""
        return self.tau + self.passive(dq) if self.passive_active else self.tau

    def ddq(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Joint accelerations [rad/s²], (B, n), under the held and passive torques."""
        return np.asarray(self.forward(q, dq, self.total_tau(dq)), dtype=float)

    def mass(self, q: FloatArray) -> FloatArray:
        """M(q) [kg·m²], (B, n, n)."""
        return np.asarray(self.engine.mass_matrix(q), dtype=float)

    def momentum_rate(self, q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        """dp/dt = τ − g(q) + C(q, dq)ᵀ dq [N·m], (B, n), for the torques ``tau`` (B, n)."""
        C = np.asarray(self.engine.coriolis_matrix(q, dq), dtype=float)
        g = np.asarray(self.engine.gravity_vector(q), dtype=float)
        return tau - g + np.einsum("bji,bj->bi", C, dq)


def _semi_implicit(plant: BatchPlant, q: FloatArray, dq: FloatArray,
                   h: float) -> tuple[FloatArray, FloatArray, FloatArray, None]:
    B, n = q.shape
    z = np.empty((3, B * n))
    z[0], z[1] = q.reshape(-1), dq.reshape(-1)
    a = plant.ddq(q, dq)
    z[2] = a.reshape(-1)
    y = np.dot(SemiImplicitEuler.matrix(h), z)
    return a, y[0].reshape(B, n), y[1].reshape(B, n), None


def _runge_kutta(integ: ExplicitRungeKutta) -> BatchRule:
    def rule(plant: BatchPlant, q: FloatArray, dq: FloatArray,
             h: float) -> tuple[FloatArray, FloatArray, FloatArray, None]:
        stages, final = integ.matrices(h)
        B, n = q.shape
        S = np.empty((2 + len(stages), B * n))
        S[0], S[1] = q.reshape(-1), dq.reshape(-1)
        a = plant.ddq(q, dq)
        S[2] = a.reshape(-1)
        for i in range(1, len(stages)):
            y = np.dot(stages[i], S[:2 + i])
            S[2 + i] = plant.ddq(y[0].reshape(B, n), y[1].reshape(B, n)).reshape(-1)
        y = np.dot(final, S)
        return a, y[0].reshape(B, n), y[1].reshape(B, n), None
    return rule


def _solve(M: FloatArray, p: FloatArray) -> FloatArray:
    return np.asarray(np.linalg.solve(M, p[..., None])[..., 0], dtype=np.float64)


def _midpoint(integ: ImplicitMidpoint) -> BatchRule:
    tol, max_iter = integ.tol, integ.max_iter

    def rule(plant: BatchPlant, q: FloatArray, dq: FloatArray,
             h: float) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
        tau = plant.tau
        a0 = plant.ddq(q, dq)
        p0 = np.einsum("bij,bj->bi", plant.mass(q), dq)
        q1 = q + h * dq + h * h * a0
        v1 = dq + h * a0
        p1 = np.einsum("bij,bj->bi", plant.mass(q1), v1)
        live = np.arange(len(q))          # runs still iterating
        used = np.full(len(q), max_iter + 1)
        for it in range(1, max_iter + 1):
            ql, pl = q[live], p0[live]
            qm = 0.5 * (ql + q1[live])
            pm = 0.5 * (pl + p1[live])
            vm = _solve(plant.mass(qm), pm)
            held = tau[live]
            total = held + plant.passive(vm) if plant.passive_active else held
            q_new = ql + h * vm
            p_new = pl + h * plant.momentum_rate(qm, vm, total)
            dq_err = np.max(np.abs(q_new - q1[live]) / (1.0 + np.abs(q_new)), axis=1)
            dp_err = np.max(np.abs(p_new - p1[live]) / (1.0 + np.abs(p_new)), axis=1)
            q1[live], p1[live] = q_new, p_new
            done = (dq_err <= tol) & (dp_err <= tol)
            bad = ~(np.isfinite(dq_err) & np.isfinite(dp_err))
            used[live[done]] = it
            live = live[~(done | bad)]
            if not live.size:
                break
        failed = used > max_iter
        ok = ~failed
        plant.iterations[ok] = np.maximum(plant.iterations[ok], used[ok])
        dq1 = np.zeros_like(dq)
        if ok.any():
            dq1[ok] = _solve(plant.mass(q1[ok]), p1[ok])
        q1[failed] = q[failed]   # a finite state for a run that stops here
        return a0, q1, dq1, failed

    return rule


def batch_rule(integ: Integrator) -> BatchRule:
    """The batched step rule of ``integ`` (one of urdfdyn's four schemes).

    Raises:
        InvalidInput: an integrator whose step rule is not one of urdfdyn's (a subclass that
            overrides ``step`` or ``_step``): it has no batched form.
    """
    if isinstance(integ, SemiImplicitEuler) and integ._owns_rule(SemiImplicitEuler):
        return _semi_implicit
    if isinstance(integ, ImplicitMidpoint) and integ._owns_rule(ImplicitMidpoint):
        return _midpoint(integ)
    if isinstance(integ, ExplicitRungeKutta) and integ._owns_rule(ExplicitRungeKutta):
        return _runge_kutta(integ)
    raise InvalidInput(f"integrator {integ!r} has its own step rule, which has no batched form; "
                       "batched runs take explicit_euler, semi_implicit_euler, rk4, "
                       "implicit_midpoint or an ExplicitRungeKutta tableau (or call simulate "
                       "once per initial state)")
