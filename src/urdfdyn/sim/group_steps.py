r"""The integrators' step rules on a Lie group (a floating base's configuration).

The state is ``(q, dq)``: ``q`` a Pinocchio configuration (nq), ``dq`` the velocity (nv) in the
tangent space at ``q`` (:mod:`urdfdyn.sim.configuration_space`: ``q ⊕ ξ`` is ``pin.integrate``,
``dexp⁻¹`` the exact inverse of its differential). ``dq`` and ``ddq`` are plain vectors, so
their updates are those of the vector schemes; only the configuration update changes.

* Explicit Runge–Kutta (:func:`rkmk_step`) as Runge–Kutta–Munthe-Kaas in the tangent space at the
  step's start: stage i has ``ξ_i = h Σ_j A_ij K_j``, ``q_i = q ⊕ ξ_i``,
  ``dq_i = dq + h Σ_j A_ij a_j``, ``a_i = ddq(q_i, dq_i)``, ``K_i = dexp⁻¹(ξ_i) dq_i``; the step
  ends at ``q' = q ⊕ h Σ_j B_j K_j``, ``dq' = dq + h Σ_j B_j a_j``. With the exact ``dexp⁻¹`` the
  scheme keeps the order of its tableau (RK4: 4; explicit Euler: 1).
* Semi-implicit Euler (:func:`semi_implicit_step`): ``dq' = dq + h ddq(q, dq)``,
  ``q' = q ⊕ h dq'``. Order 1.
* Implicit midpoint (:func:`midpoint_step`) on ``(q, p = M(q) dq)``: ``q_m = q ⊕ ½ h v``,
  ``v = M(q_m)⁻¹ (p + p')/2``, ``q' = q ⊕ h v``, ``p' = p + h ṗ(q_m, v)`` with
  ``ṗ = τ − g + Cᵀ dq`` (valid for Pinocchio's velocity coordinates, since its C satisfies
  Ṁ = C + Cᵀ). Order 2 on the group (``q ⊕ h v`` matches the exact flow to O(h³) per step);
  it is *not* claimed symplectic there (symplecticity is proved for the vector-space rule).
  Its fixed-point solve uses the vector rule's tolerance and iteration bound.

Each function writes the new state into ``q_out`` (nq,) and ``dq_out`` (nv,) and returns the
acceleration at the start state (nv,).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..errors import SimulationDiverged

if TYPE_CHECKING:
    from .configuration_space import ConfigurationSpace
    from .plants import Plant

__all__ = ["rkmk_step", "semi_implicit_step", "midpoint_step"]

FloatArray = NDArray[np.float64]


def rkmk_step(A: FloatArray, B: FloatArray, plant: Plant, q: FloatArray, dq: FloatArray,
              h: float, q_out: FloatArray, dq_out: FloatArray) -> FloatArray:
    """One Runge–Kutta–Munthe-Kaas step with tableau ``A`` (s, s), ``B`` (s,) (see above)."""
    space: ConfigurationSpace = plant.space
    s = len(B)
    acc = np.empty((s, dq.shape[0]))
    K = np.empty((s, dq.shape[0]))
    acc[0] = plant.ddq(q, dq)
    K[0] = dq                              # ξ_1 = 0: dexp⁻¹ is the identity
    for i in range(1, s):
        w = A[i, :i]
        xi = h * (w @ K[:i])
        dq_i = dq + h * (w @ acc[:i])
        q_i = space.integrate(q, xi)
        acc[i] = plant.ddq(q_i, dq_i)
        K[i] = space.dexp_inv(q, xi, dq_i)
    q_out[:] = space.integrate(q, h * (B @ K))
    dq_out[:] = dq + h * (B @ acc)
    return acc[0].copy()


def semi_implicit_step(plant: Plant, q: FloatArray, dq: FloatArray, h: float,
                       q_out: FloatArray, dq_out: FloatArray) -> FloatArray:
    """``dq' = dq + h ddq(q, dq)``, ``q' = q ⊕ h dq'``."""
    a = plant.ddq(q, dq)
    dq_out[:] = dq + h * a
    q_out[:] = plant.space.integrate(q, h * dq_out)
    return a


def midpoint_step(tol: float, max_iter: int, plant: Plant, q: FloatArray, dq: FloatArray,
                  h: float, q_out: FloatArray, dq_out: FloatArray) -> FloatArray:
    """The implicit midpoint rule on the group (see above); returns ddq at the start.

    Raises:
        SimulationDiverged: the fixed-point solve did not converge to ``tol`` in ``max_iter``
            iterations (or became non-finite).
    """
    space = plant.space
    a0 = plant.ddq(q, dq)
    p0 = plant.mass(q) @ dq
    v: FloatArray = dq + 0.5 * h * a0      # predictor: the mean velocity of a Euler step
    q1 = space.integrate(q, h * v)
    p1 = plant.mass(q1) @ (dq + h * a0)
    it = max_iter + 1
    for k in range(1, max_iter + 1):
        qm = space.integrate(q, 0.5 * h * v)
        vm = np.asarray(np.linalg.solve(plant.mass(qm), 0.5 * (p0 + p1)), dtype=np.float64)
        q_new = space.integrate(q, h * vm)
        p_new: FloatArray = p0 + h * plant.momentum_rate(qm, vm)
        dq_err = np.max(np.abs(q_new - q1) / (1.0 + np.abs(q_new)))
        dp_err = np.max(np.abs(p_new - p1) / (1.0 + np.abs(p_new)))
        q1, p1, v = q_new, p_new, vm
        if dq_err <= tol and dp_err <= tol:
            it = k
            break
        if not (np.isfinite(dq_err) and np.isfinite(dp_err)):
            break
    finish_midpoint(plant, it, tol, max_iter, q1, p1, q_out, dq_out)
    return a0


def finish_midpoint(plant: Plant, it: int, tol: float, max_iter: int, q1: FloatArray,
                    p1: FloatArray, q_out: FloatArray, dq_out: FloatArray) -> None:
    """The end of an implicit-midpoint step, on joint angles or on the group alike.

    Raises :class:`~urdfdyn.errors.SimulationDiverged` when the solve needed more than
    ``max_iter`` iterations (``it > max_iter``); otherwise records ``it`` in the run's
    ``plant.stats["max_iterations_used"]`` and writes ``q1`` and ``dq = M(q1)⁻¹ p1`` out.
    """
    if it > max_iter:
        raise SimulationDiverged(
            f"implicit_midpoint: the implicit equation did not converge to {tol:g} in "
            f"{max_iter} iterations (reduce dt)", step=-1, time=float("nan"))
    stats = plant.stats
    stats["max_iterations_used"] = max(int(stats.get("max_iterations_used", 0)), it)
    q_out[:] = q1
    dq_out[:] = np.linalg.solve(plant.mass(q1), p1)
