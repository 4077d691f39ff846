"""Symplectic schemes: semi-implicit Euler on (q, dq) and the implicit midpoint rule on (q, p).

Semi-implicit (symplectic) Euler is symplectic only when M is constant; for a multi-link arm M
depends on q and, applied to (q, dq), it is *not* symplectic: its energy drifts secularly.
``implicit_midpoint`` is applied to Hamilton's equations in the canonical variables
``(q, p)``, ``dq = M(q)⁻¹ p``, ``dp/dt = τ − g(q) + C(q, dq)ᵀ dq`` (which follows from
``Ṁ = C + Cᵀ``), where the implicit midpoint rule is symplectic and time-reversible: its energy
error stays bounded (no secular drift). Its implicit equation is solved by fixed-point iteration
to ``tol`` (default 1e-12, relative per component: ``|Δ| ≤ tol·(1 + |x|)``), at most ``max_iter``
iterations; failure raises :class:`~urdfdyn.errors.SimulationDiverged`.

On a Lie group (a floating base's configuration) both run the rules of
:mod:`urdfdyn.sim.group_steps`: semi-implicit Euler ``q' = q ⊕ h dq'`` (order 1), the implicit
midpoint rule with midpoint configurations ``q ⊕ ½ h v`` (order 2; symplecticity is claimed for
the vector-space rule only). The fast path is for vector states only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInput
from .group_steps import finish_midpoint, midpoint_step, semi_implicit_step
from .integrator import _CHECK_MASK, Integrator

if TYPE_CHECKING:
    from .integrator import FastLoop
    from .plants import Plant
    from .recorder import Recorder

__all__ = ["SemiImplicitEuler", "ImplicitMidpoint"]

FloatArray = NDArray[np.float64]


class SemiImplicitEuler(Integrator):
    """Symplectic (semi-implicit) Euler on (q, dq): dq' = dq + h ddq(q, dq), q' = q + h dq'.

    The article's scheme. Order 1. Symplectic only for constant M; for a multi-link arm its energy
    drifts secularly (see the module docstring). A step is one product
    ``(q', dq') = F·(q, dq, ddq)`` with ``F = [[1, h, h²], [0, 1, h]]`` (:meth:`matrix`).
    """

    name = "semi_implicit_euler"
    order = 1

    @staticmethod
    def matrix(h: float) -> FloatArray:
        """``F`` for step ``h`` [s], shape (2, 3): maps (q, dq, ddq) to (q', dq')."""
        return np.array([[1.0, h, h * h], [0.0, 1.0, h]])

    def _step(self, plant: Plant, q: FloatArray, dq: FloatArray, h: float, q_out: FloatArray,
              dq_out: FloatArray) -> FloatArray:
        if not plant.space.is_vector:
            return semi_implicit_step(plant, q, dq, h, q_out, dq_out)
        z = np.empty((3, q.shape[0]))
        z[0], z[1] = q, dq
        a = plant.ddq(q, dq)
        z[2] = a
        y = np.dot(self.matrix(h), z)
        q_out[:] = y[0]
        dq_out[:] = y[1]
        return a

    def _fast_run(self, plant: Plant, recorder: Recorder, loop: FastLoop) -> bool:
        """The step rule's product written straight into the recorder's rows.

        Per step: the controller's torque (``loop.torque``, when there is a controller), one
        forward dynamics call (``loop.accel``: with the passive torques when there are any) and
        one ``F·z``.
        """
        if not (self._owns_rule(SemiImplicitEuler) and plant.space.is_vector):
            return False
        settings = recorder.settings
        steps = settings.steps
        Z = recorder.states
        accel, torque, checkpoint = loop.accel, loop.torque, loop.checkpoint
        tau = np.zeros(Z.shape[2])
        F = self.matrix(settings.dt)
        dot = np.dot
        for k in range(steps):
            z = Z[k]
            if torque is not None:
                tau = torque(k, z[0], z[1])
            z[2] = accel(z[0], z[1], tau)
            xn = Z[k + 1, :2]
            dot(F, z, out=xn)
            if not k & _CHECK_MASK:
                checkpoint(k, xn)
        return True


class ImplicitMidpoint(Integrator):
    """Implicit midpoint rule on the canonical state (q, p = M(q) dq). Order 2, symplectic.

    Args:
        tol: relative tolerance of the fixed-point solve, per component ``|Δ| ≤ tol (1 + |x|)``.
        max_iter: iterations before :class:`SimulationDiverged` is raised.

    A run records the largest iteration count any of its steps needed in the trajectory's
    metadata, ``integrator_stats["max_iterations_used"]`` (per run: the instance keeps no state).
    """

    name = "implicit_midpoint"
    order = 2
    implicit = True

    def __init__(self, tol: float = 1e-12, max_iter: int = 100) -> None:
        if not tol > 0 or int(max_iter) < 1:
            raise InvalidInput(f"implicit_midpoint needs tol > 0 and max_iter >= 1, "
                               f"got tol={tol}, max_iter={max_iter}")
        self.tol = float(tol)
        self.max_iter = int(max_iter)

    def describe(self) -> str:
        """The name and the solve's tolerance."""
        return f"{self.name} (fixed-point solve to {self.tol:g} relative)"

    def _step(self, plant: Plant, q: FloatArray, dq: FloatArray, h: float, q_out: FloatArray,
              dq_out: FloatArray) -> FloatArray:
        if not plant.space.is_vector:
            return midpoint_step(self.tol, self.max_iter, plant, q, dq, h, q_out, dq_out)
        a0 = plant.ddq(q, dq)
        p0 = plant.mass(q) @ dq
        q1 = q + h * dq + h * h * a0          # predictor: a semi-implicit Euler step
        v1 = dq + h * a0
        p1 = plant.mass(q1) @ v1
        for it in range(1, self.max_iter + 1):
            qm = 0.5 * (q + q1)
            pm = 0.5 * (p0 + p1)
            vm = np.linalg.solve(plant.mass(qm), pm)
            q_new = q + h * vm
            p_new: FloatArray = p0 + h * plant.momentum_rate(qm, np.asarray(vm, dtype=float))
            dq_err = np.max(np.abs(q_new - q1) / (1.0 + np.abs(q_new)))
            dp_err = np.max(np.abs(p_new - p1) / (1.0 + np.abs(p_new)))
            q1, p1 = q_new, p_new
            if dq_err <= self.tol and dp_err <= self.tol:
                break
            if not (np.isfinite(dq_err) and np.isfinite(dp_err)):
                it = self.max_iter + 1
                break
        else:
            it = self.max_iter + 1
        finish_midpoint(plant, it, self.tol, self.max_iter, q1, p1, q_out, dq_out)
        return a0
