r"""Derivatives of an engine's dynamics and the linearised state-space model: :func:`linearize`.

Engines that have analytic derivatives give two methods with the same shapes (batched: states
``(..., n)`` in, matrices ``(..., n, n)`` out; entry ``[i, j]`` is the derivative of the i-th
output with respect to the j-th input):

* ``rnea_derivatives(q, dq, ddq) -> (∂τ/∂q, ∂τ/∂dq, ∂τ/∂ddq = M)``;
* ``aba_derivatives(q, dq, tau) -> (∂ddq/∂q, ∂ddq/∂dq, ∂ddq/∂τ = M⁻¹)``, at τ fixed.

:class:`~urdfdyn.engines.pinocchio.PinocchioDynamics` has them from Pinocchio
(``computeRNEADerivatives``, ``computeABADerivatives``), the planar
:class:`~urdfdyn.engines.newton_euler.NewtonEulerDynamics` and
:class:`~urdfdyn.engines.lagrangian.LagrangianDynamics` analytically
(:mod:`~urdfdyn.engines._planar_derivatives`). The :class:`~urdfdyn.engines.base.Engine` base
class has no derivatives: :func:`finite_differences` computes them for any engine by central
finite differences of ``inverse_dynamics`` / ``forward_dynamics`` (a fallback and a test
oracle, not a substitute: its error is ~1e-10 relative, see :data:`FD_STEP`), and
:func:`linearize` uses it for engines without ``aba_derivatives`` (``method="auto"``).

Derivatives are taken with respect to the engine's joint angles; for Pinocchio and a floating
base they are in Pinocchio's tangent convention (see
:mod:`~urdfdyn.engines._pinocchio_derivatives`), which :func:`finite_differences` on angles does
not reproduce for the base.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from ..errors import EngineError, InvalidInput
from .base import FloatArray
from .batching import as_states, restore

__all__ = ["linearize", "finite_differences", "has_derivatives", "FD_STEP"]

FD_STEP = 1e-5
"""Step [rad, rad/s, rad/s², N·m] of the central differences, ≈ eps^(1/3): the truncation error
(h²/6 · f''') and the rounding error (eps · |f| / h) are both ~1e-10 relative for arms of unit
size, the optimum of a central difference in float64."""

Triple = tuple[FloatArray, FloatArray, FloatArray]


def has_derivatives(engine: object) -> bool:
    """Whether ``engine`` has both ``rnea_derivatives`` and ``aba_derivatives``."""
    return all(callable(getattr(engine, m, None))
               for m in ("rnea_derivatives", "aba_derivatives"))


def finite_differences(engine: Any, q: ArrayLike, dq: ArrayLike, x: ArrayLike, *,
                       of: Literal["rnea", "aba"] = "rnea", step: float = FD_STEP) -> Triple:
    """Derivatives of ``inverse_dynamics`` (``of="rnea"``) or ``forward_dynamics`` (``"aba"``).

    Central differences, one batched call of the method per ± step and input coordinate
    (6n calls in all), in the engine's joint angles.

    Args:
        engine: any engine (``inverse_dynamics`` or ``forward_dynamics`` batched).
        q: joint angles [rad] (..., n).
        dq: joint rates [rad/s] (..., n).
        x: ``ddq`` [rad/s²] for ``"rnea"``, ``tau`` [N·m] for ``"aba"``, (..., n).
        of: which function to differentiate.
        step: the central-difference step (default :data:`FD_STEP`).

    Returns:
        The three (..., n, n) matrices of ``rnea_derivatives`` / ``aba_derivatives``.
    """
    if of not in ("rnea", "aba"):
        raise InvalidInput(f"of must be 'rnea' or 'aba', got {of!r}")
    n = int(engine.n_dof)
    third = "ddq" if of == "rnea" else "tau"
    shape, Q, V, X = as_states(n, q, dq, x, names=("q", "dq", third))
    fn = engine.inverse_dynamics if of == "rnea" else engine.forward_dynamics
    B = len(Q)
    out = tuple(np.empty((B, n, n)) for _ in range(3))
    for k, base in enumerate((Q, V, X)):
        for j in range(n):
            plus, minus = [Q, V, X], [Q, V, X]
            hi, lo = base.copy(), base.copy()
            hi[:, j] += step
            lo[:, j] -= step
            plus[k], minus[k] = hi, lo
            diff = np.asarray(fn(*plus), float) - np.asarray(fn(*minus), float)
            out[k][:, :, j] = diff / (2.0 * step)
    return restore(shape, out[0]), restore(shape, out[1]), restore(shape, out[2])


def linearize(engine: Any, q: ArrayLike, dq: ArrayLike, tau: ArrayLike, *,
              method: Literal["auto", "analytic", "finite-differences"] = "auto"
              ) -> tuple[FloatArray, FloatArray]:
    r"""The linearised model ``δẋ = A δx + B δu`` of ``ẋ = f(x, u)`` at a state.

    With ``x = (q, dq)`` (2n) and ``u = τ`` (n), ``f(x, u) = (dq, FD(q, dq, τ))``:

    .. math::
        A = \begin{bmatrix} 0 & I \\ \partial\ddot q/\partial q & \partial\ddot q/\partial\dot q
        \end{bmatrix}, \qquad
        B = \begin{bmatrix} 0 \\ M^{-1} \end{bmatrix}.

    Args:
        engine: an engine; with ``aba_derivatives`` (Pinocchio, the planar engines) the
            derivatives are analytic, else central finite differences of ``forward_dynamics``.
        q: joint angles [rad] (..., n).
        dq: joint rates [rad/s] (..., n).
        tau: joint torques [N·m] (..., n), the operating point's input.
        method: ``"auto"`` (analytic when the engine has ``aba_derivatives``), ``"analytic"``
            (required) or ``"finite-differences"``.

    Returns:
        ``A`` (..., 2n, 2n) and ``B`` (..., 2n, n).

    Raises:
        InvalidInput: unknown ``method``.
        EngineError: ``method="analytic"`` for an engine without ``aba_derivatives``.
    """
    if method not in ("auto", "analytic", "finite-differences"):
        raise InvalidInput(f"method must be 'auto', 'analytic' or 'finite-differences', got "
                           f"{method!r}")
    analytic = callable(getattr(engine, "aba_derivatives", None))
    if method == "analytic" and not analytic:
        raise EngineError(f"{type(engine).__name__} has no aba_derivatives; use "
                          "method='finite-differences' (or 'auto')")
    n = int(engine.n_dof)
    shape, Q, V, T = as_states(n, q, dq, tau, names=("q", "dq", "tau"))
    if analytic and method != "finite-differences":
        dq_, dv_, minv = engine.aba_derivatives(Q, V, T)
    else:
        dq_, dv_, minv = finite_differences(engine, Q, V, T, of="aba")
    B = len(Q)
    A = np.zeros((B, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = dq_
    A[:, n:, n:] = dv_
    Bm = np.zeros((B, 2 * n, n))
    Bm[:, n:] = minv
    return restore(shape, A), restore(shape, Bm)
