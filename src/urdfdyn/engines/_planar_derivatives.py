r"""Analytic derivatives of a planar chain's inverse and forward dynamics, O(n²) per state.

With points of the x–z plane as complex numbers (:mod:`~urdfdyn.engines._planar`), ``p_j`` the
joint positions, ``c_i`` the centres of mass, ``A_i = c̈_i + i g`` the COM accelerations with
gravity as an upward base acceleration, ``a × b = Im(ā b)`` and ``a · b = Re(ā b)``, the joint
torques are the moments about each joint of the links beyond it:

.. math::
    \tau_j = \sum_{i \ge j} m_i\,(c_i - p_j) \times A_i + I_i \alpha_i .

Rotating joint p turns every point beyond it about ``p_p``: ``∂c_i/∂q_p = i (c_i − p_p)`` and
``∂c̈_i/∂q_p = i (c̈_i − p̈_p)`` for p ≤ i (and ``∂(c_i − p_j)/∂q_p = i (c_i − p_s)``,
``s = max(j, p)``); a joint rate enters the centripetal terms only,
``∂c̈_i/∂q̇_p = 2 i (ċ_i − ṗ_p)``. Since ``(i a) × b = −a · b`` and ``a × (i b) = a · b``:

.. math::
    \frac{\partial\tau_j}{\partial q_p} = \sum_{i \ge s} m_i\,[\,(c_i - p_j)\cdot(\ddot c_i -
    \ddot p_p) - (c_i - p_s)\cdot A_i\,], \qquad
    \frac{\partial\tau_j}{\partial \dot q_p} = 2 \sum_{i \ge s} m_i\,(c_i - p_j)\cdot(\dot c_i -
    \dot p_p),

and ``∂τ/∂q̈ = M``. Every sum over ``i ≥ s`` is a suffix sum over links of terms bilinear in one
link's and one joint's quantities, so each entry costs O(1) after O(n) running sums: O(n²) per
state, vectorized over the batch. The forward dynamics' derivatives follow at τ fixed from
``M(q) q̈ + h(q, q̇) = τ``: ``∂q̈/∂x = −M⁻¹ ∂τ/∂x`` evaluated at ``q̈ = FD(q, q̇, τ)``, and
``∂q̈/∂τ = M⁻¹``.

:class:`PlanarDerivatives` gives both planar engines ``rnea_derivatives`` and
``aba_derivatives`` (the names and shapes of
:class:`~urdfdyn.engines.pinocchio.PinocchioDynamics`'); ``tests/test_derivatives.py`` checks
them against Pinocchio's analytical derivatives and central finite differences.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .base import FloatArray
from .batching import as_states, restore

if TYPE_CHECKING:
    from ..errors import InvalidModel
    from ._planar import ComplexArray, PlanarChain

__all__ = ["PlanarDerivatives", "torque_derivatives"]

Triple = tuple[FloatArray, FloatArray, FloatArray]


def _dot(a: ComplexArray, b: ComplexArray) -> FloatArray:
    """Planar dot product ``Re(ā b)`` of complex arrays."""
    return a.real * b.real + a.imag * b.imag


def _suffix(x: np.ndarray) -> np.ndarray:
    """``Σ_{i ≥ s} x[:, i]`` for every s, along axis 1 (shape kept)."""
    return np.cumsum(x[:, ::-1], axis=1)[:, ::-1]


def torque_derivatives(chain: PlanarChain, Q: FloatArray, V: FloatArray,
                       A: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(∂τ/∂q, ∂τ/∂dq)`` of a planar chain for (B, n) states, (B, n, n) each.

    Args:
        chain: the arm's constants.
        Q: joint angles [rad] (B, n).
        V: joint rates [rad/s] (B, n).
        A: joint accelerations [rad/s²] (B, n).

    Returns:
        ``∂τ/∂q`` [N·m/rad] and ``∂τ/∂dq`` [N·m·s/rad]; entry [b, j, p] is ∂τ_j/∂x_p.
    """
    n = chain.n
    idx = np.arange(n)
    s = np.maximum.outer(idx, idx)                       # [j, p] -> max(j, p)
    z, p, c = chain.positions(Q)
    omega, dp, dc = chain.velocities(z, V)
    alpha = np.cumsum(A, axis=1)
    spin = (1j * alpha - omega * omega) * z              # d²/dt² of each link direction
    ddp = np.zeros_like(z)
    np.cumsum((spin * chain.L)[:, :-1], axis=1, out=ddp[:, 1:])
    ddc = ddp + spin * chain.r
    m = chain.m
    Sm = _suffix(np.broadcast_to(m, Q.shape))[:, s]      # Σ_{i≥s} m_i, (B, n, n)
    Smc = _suffix(m * c)[:, s]                           # Σ_{i≥s} m_i c_i

    def pair_sum(X: ComplexArray, Y: ComplexArray) -> FloatArray:
        """Σ_{i≥s} m_i (c_i − p_j) · (X_i − Y_p), (B, n, n) over [j, p]."""
        pj, Yp = p[:, :, None], Y[:, None, :]
        return (_suffix(m * _dot(c, X))[:, s] - _dot(Smc, Yp)
                - _dot(pj, _suffix(m * X)[:, s]) + _dot(pj, Yp) * Sm)

    acc = ddc + 1j * chain.g                              # A_i, with gravity
    ps = p[:, s]                                          # p_{max(j, p)}
    rotated = _suffix(m * _dot(c, acc))[:, s] - _dot(ps, _suffix(m * acc)[:, s])
    dtau_dq = pair_sum(ddc, ddp) - rotated
    dtau_dv = 2.0 * pair_sum(dc, dp)
    return dtau_dq, dtau_dv


class PlanarDerivatives:
    """Mixin of the planar engines: analytic ``rnea_derivatives`` and ``aba_derivatives``.

    The host class is a :class:`~urdfdyn.engines._planar.PlanarEngine` (``chain``, ``n_dof``,
    ``mass_matrix``, ``forward_dynamics``, ``check_mass``, ``singular_error``).
    """

    chain: PlanarChain
    n_dof: int
    if TYPE_CHECKING:   # provided by the host engine
        def mass_matrix(self, q: ArrayLike) -> FloatArray: ...
        def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike
                             ) -> FloatArray: ...
        def check_mass(self, mass_matrix: FloatArray) -> None: ...
        def singular_error(self, mass_matrix: FloatArray | None = None) -> InvalidModel: ...

    def rnea_derivatives(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> Triple:
        """``(∂τ/∂q, ∂τ/∂dq, ∂τ/∂ddq = M)``, analytic (module docstring), (..., n, n) each.

        Args:
            q: joint angles [rad] (..., n).
            dq: joint rates [rad/s] (..., n).
            ddq: joint accelerations [rad/s²] (..., n).

        Returns:
            ``∂τ/∂q`` [N·m/rad], ``∂τ/∂dq`` [N·m·s/rad], ``M`` [kg·m²].
        """
        shape, Q, V, A = as_states(self.n_dof, q, dq, ddq)
        dtau_dq, dtau_dv = torque_derivatives(self.chain, Q, V, A)
        M = np.asarray(self.mass_matrix(Q), dtype=float)
        return restore(shape, dtau_dq), restore(shape, dtau_dv), restore(shape, M)

    def aba_derivatives(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> Triple:
        """``(∂ddq/∂q, ∂ddq/∂dq, ∂ddq/∂τ = M⁻¹)`` at τ fixed, (..., n, n) each.

        ``∂ddq/∂x = −M⁻¹ ∂τ/∂x`` at ``ddq = forward_dynamics(q, dq, tau)``.

        Args:
            q: joint angles [rad] (..., n).
            dq: joint rates [rad/s] (..., n).
            tau: joint torques [N·m] (..., n).

        Returns:
            ``∂ddq/∂q`` [1/s²], ``∂ddq/∂dq`` [1/s], ``M⁻¹`` [1/(kg·m²)].

        Raises:
            InvalidModel: M(q) is singular (see :meth:`Engine.singular_error`).
        """
        shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))
        ddq = np.asarray(self.forward_dynamics(Q, V, T), dtype=float)
        M = np.asarray(self.mass_matrix(Q), dtype=float)
        self.check_mass(M)
        dtau_dq, dtau_dv = torque_derivatives(self.chain, Q, V, ddq)
        eye = np.broadcast_to(np.eye(self.n_dof), M.shape)
        try:
            Minv = np.linalg.solve(M, eye)
        except np.linalg.LinAlgError:
            raise self.singular_error(M) from None
        Minv = 0.5 * (Minv + np.swapaxes(Minv, 1, 2))
        return (restore(shape, -Minv @ dtau_dq), restore(shape, -Minv @ dtau_dv),
                restore(shape, Minv))
