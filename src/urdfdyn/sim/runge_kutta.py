r"""Explicit Runge–Kutta schemes on ``x = (q, dq)``: one step rule, Butcher tableaux as class data.

For the second-order system ``q̈ = a(q, q̇)`` the stages are linear in
``S = [q, dq, a_1, …, a_s]``: stage i evaluates ``a`` at

.. math:: q_i = q + h c_i \dot q + h^2 (A^2)_{i\cdot}\, a, \qquad
          \dot q_i = \dot q + h A_{i\cdot}\, a,

and the step ends at ``q' = q + h q̇ + h² (BᵀA)·a``, ``q̇' = q̇ + h Bᵀa``. This is exactly the
tableau applied to (q, dq); :meth:`ExplicitRungeKutta.matrices` gives those coefficients for a
step ``h``, so each stage is one small matrix product, in the step rule and in its fast path alike.

On a Lie group (a floating base's configuration, ``plant.space.is_vector`` false) the same tableau
runs as a Runge–Kutta–Munthe-Kaas scheme (:func:`urdfdyn.sim.group_steps.rkmk_step`), which keeps
its order; the fast path is for vector states only.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from .group_steps import rkmk_step
from .integrator import _CHECK_MASK, Integrator

if TYPE_CHECKING:
    from .integrator import FastLoop
    from .plants import Plant
    from .recorder import Recorder

__all__ = ["ExplicitRungeKutta", "ExplicitEuler", "RK4"]

FloatArray = NDArray[np.float64]


class ExplicitRungeKutta(Integrator):
    """Explicit Runge–Kutta with Butcher tableau ``A``, weights ``B`` and nodes ``C``.

    ``A`` is s×s, strictly lower; ``B`` and ``C`` have shape (s,); invariants: ``A.sum(1) == C``,
    ``B.sum() == 1`` (see the module docstring for the matrix form of a step).
    """

    A: ClassVar[FloatArray]
    B: ClassVar[FloatArray]
    C: ClassVar[FloatArray]

    def matrices(self, h: float) -> tuple[list[FloatArray], FloatArray]:
        """Coefficients for step ``h`` [s]: ``(stages, final)``.

        ``stages[i]`` has shape (2, 2 + i) and maps ``S[:2 + i]`` to ``(q_i, dq_i)``; ``final``
        (2, 2 + s) maps ``S`` to the new state. A pure function of the tableau and ``h`` (cached,
        read-only).
        """
        A, B, C = (np.asarray(x, dtype=float) for x in (self.A, self.B, self.C))
        return _matrices(A.tobytes(), A.shape, B.tobytes(), C.tobytes(), float(h))

    @staticmethod
    def _build(A: FloatArray, B: FloatArray, C: FloatArray,
               h: float) -> tuple[list[FloatArray], FloatArray]:
        s = len(B)
        A2, BA = A @ A, B @ A
        stages = []
        for i in range(s):
            M = np.zeros((2, 2 + i))
            M[0, 0], M[0, 1], M[1, 1] = 1.0, h * C[i], 1.0
            M[0, 2:] = h * h * A2[i, :i]
            M[1, 2:] = h * A[i, :i]
            stages.append(M)
        final = np.zeros((2, 2 + s))
        final[0, 0], final[0, 1], final[1, 1] = 1.0, h, 1.0
        final[0, 2:] = h * h * BA
        final[1, 2:] = h * B
        for M in (*stages, final):
            M.setflags(write=False)
        return stages, final

    def _step(self, plant: Plant, q: FloatArray, dq: FloatArray, h: float, q_out: FloatArray,
              dq_out: FloatArray) -> FloatArray:
        if not plant.space.is_vector:
            return rkmk_step(np.asarray(self.A, dtype=float), np.asarray(self.B, dtype=float),
                             plant, q, dq, h, q_out, dq_out)
        stages, final = self.matrices(h)
        s = len(stages)
        S = np.empty((2 + s, q.shape[0]))
        S[0], S[1] = q, dq
        S[2] = plant.ddq(q, dq)
        for i in range(1, s):
            y = np.dot(stages[i], S[:2 + i])
            S[2 + i] = plant.ddq(y[0], y[1])
        y = np.dot(final, S)
        q_out[:] = y[0]
        dq_out[:] = y[1]
        return S[2].copy()

    def _fast_run(self, plant: Plant, recorder: Recorder, loop: FastLoop) -> bool:
        """The step rule's arithmetic on preallocated buffers, straight into the recorder's rows.

        Per step: the controller's torque once (``loop.torque``, held over the step), then the
        stages through ``loop.accel`` (forward dynamics, with the passive torques when there are
        any).
        """
        if not (self._owns_rule(ExplicitRungeKutta) and plant.space.is_vector):
            return False
        settings = recorder.settings
        steps = settings.steps
        Z = recorder.states
        stages, final = self.matrices(settings.dt)
        s, n = len(stages), Z.shape[2]
        S = np.zeros((2 + s, n))
        Y = np.empty((s, 2, n))
        heads = [S[:2 + i] for i in range(s)]
        ins = [(Y[i, 0], Y[i, 1]) for i in range(s)]
        accel, torque, checkpoint = loop.accel, loop.torque, loop.checkpoint
        tau, dot = np.zeros(n), np.dot
        S0, S1, S2 = S[0], S[1], S[:2]
        for k in range(steps):
            z = Z[k]
            S2[...] = z[:2]
            if torque is not None:
                tau = torque(k, z[0], z[1])
            a = accel(S0, S1, tau)
            z[2] = a
            S[2] = a
            for i in range(1, s):
                dot(stages[i], heads[i], out=Y[i])
                q_i, dq_i = ins[i]
                S[2 + i] = accel(q_i, dq_i, tau)
            xn = Z[k + 1, :2]
            dot(final, S, out=xn)
            if not k & _CHECK_MASK:
                checkpoint(k, xn)
        return True


@lru_cache(maxsize=64)
def _matrices(A: bytes, shape: tuple[int, ...], B: bytes, C: bytes,
              h: float) -> tuple[list[FloatArray], FloatArray]:
    """:meth:`ExplicitRungeKutta._build`, cached by the tableau's bytes and ``h``."""
    return ExplicitRungeKutta._build(np.frombuffer(A).reshape(shape), np.frombuffer(B),
                                     np.frombuffer(C), h)


class ExplicitEuler(ExplicitRungeKutta):
    """Forward Euler: q' = q + h dq, dq' = dq + h ddq(q, dq). Order 1; energy grows."""

    name = "explicit_euler"
    order = 1
    A = np.zeros((1, 1))
    B = np.array([1.0])
    C = np.array([0.0])


class RK4(ExplicitRungeKutta):
    """Classical 4-stage Runge–Kutta. Order 4."""

    name = "rk4"
    order = 4
    A = np.array([[0.0, 0.0, 0.0, 0.0],
                  [0.5, 0.0, 0.0, 0.0],
                  [0.0, 0.5, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0]])
    B = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0
    C = np.array([0.0, 0.5, 0.5, 1.0])
