"""Hand-written Lagrangian dynamics of a planar N-link arm, from the link Jacobians.

With ``J_i`` the Jacobian of link i's centre of mass and ``Jω_i`` that of its angle,

.. math::
    M = \\sum_i m_i J_i^T J_i + I_i J_{\\omega i}^T J_{\\omega i}, \\qquad
    g = \\partial V / \\partial q, \\qquad
    C_{jk} = \\sum_p \\Gamma_{jkp} \\dot q_p,\\;
    \\Gamma_{jkp} = \\tfrac12 (\\partial_p M_{jk} + \\partial_k M_{jp} - \\partial_j M_{kp}).

Column j of ``J_i`` is ``axis × (c_i − p_j)`` for j ≤ i, i.e. ``i·(c_i − p_j)`` with points of the
plane as complex numbers; its derivative is analytic: ``∂J_i[:, j]/∂q_p = i·J_i[:, max(j, p)]``.
``coriolis_matrix`` builds the Christoffel symbols from that analytic ∂M/∂q (no finite
differences). ``inverse_dynamics`` evaluates the same Lagrange equations in Jacobian-factored form,
``τ = Σ J_iᵀ m_i (J_i q̈ + J̇_i q̇ + g ẑ) + I_i Jωᵀ Jω q̈``, where ``J̇_i q̇`` is the centripetal
acceleration of the COM; a test shows that ``C(q, q̇)·q̇`` from the Christoffel symbols is the same.
"""

from __future__ import annotations

import numpy as np

from .base import as_states, restore
from ._planar import PlanarChain

__all__ = ["LagrangianDynamics"]

_CHUNK = 256  # states per block for the (B, n, n, n) Christoffel tensors (bounds memory)


class LagrangianDynamics:
    """Closed-form Lagrangian dynamics of a :class:`~urdfdyn.arm.PlanarArm`, any number of links.

    Args:
        arm: a PlanarArm, or any object with ``.links`` (mass, length, inertia, com_ratio) and
            ``.gravity`` such as the article's ``RobotModel``.
    """

    name = "lagrangian"

    def __init__(self, arm):
        self.chain = chain = PlanarChain(arm)
        self.arm = chain.arm
        self.robot = self.arm  # the article's attribute name
        self.n_dof = n = chain.n
        self.joint_names = chain.joint_names
        idx = np.arange(n)
        self._max = np.maximum.outer(idx, idx)                       # max(j, k)
        self._lower = (idx[:, None] >= idx[None, :]).astype(float)   # [i, j]: j <= i
        suffix_I = np.cumsum(chain.I[::-1])[::-1]                    # Σ_{i>=s} I_i
        self._I_rot = suffix_I[self._max]                            # Σ_i I_i Jωᵀ Jω
        self._w2 = np.concatenate([chain.m, chain.m])                # weights of [Re; Im] rows

    def __repr__(self) -> str:
        return f"LagrangianDynamics({self.arm.name!r}, n_dof={self.n_dof})"

    # ------------------------------------------------------------------ kinematics
    def _jacobians(self, Q):
        """COM Jacobians, complex (B, n_links, n_joints): ``J[b, i, j] = i (c_i − p_j)``, j ≤ i."""
        z, p, c = self.chain.positions(Q)
        J = 1j * (c[:, :, None] - p[:, None, :]) * self._lower
        return z, c, J

    def _jdot_dq(self, z, dq):
        """``J̇_i q̇``: centripetal acceleration of each COM, complex (B, n)."""
        ch = self.chain
        w2 = np.cumsum(dq, axis=1) ** 2
        a_joint = np.zeros_like(z)
        np.cumsum(-(w2 * z * ch.L)[:, :-1], axis=1, out=a_joint[:, 1:])
        return a_joint - w2 * z * ch.r

    def _mass(self, J):
        Jr = np.concatenate([J.real, J.imag], axis=1)                # (B, 2n, n)
        return np.matmul(np.swapaxes(Jr * self._w2[:, None], 1, 2), Jr) + self._I_rot

    def _bias(self, z, J, dq):
        """C·dq + g, both from the Jacobians, (B, n)."""
        ch = self.chain
        f = ch.m * (self._jdot_dq(z, dq) + 1j * ch.g)
        return np.einsum("bij,bi->bj", J.conj(), f).real

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q):
        """M(q) = Σ mᵢ Jᵢᵀ Jᵢ + Iᵢ Jωᵢᵀ Jωᵢ [kg·m²], shape (..., n, n)."""
        shape, Q = as_states(self.n_dof, q)
        return restore(shape, self._mass(self._jacobians(Q)[2]))

    def mass_matrix_derivative(self, q):
        """Analytic ∂M/∂q [kg·m²/rad], shape (..., n, n, n); entry [j, k, p] is ∂M_jk/∂q_p."""
        shape, Q = as_states(self.n_dof, q)
        return restore(shape, np.concatenate(
            [self._dM(self._jacobians(Q[s:s + _CHUNK])[2]) for s in range(0, len(Q), _CHUNK)]))

    def _dM(self, J):
        dJ = 1j * J[:, :, self._max]                                  # [b, i, j, p]
        X = np.einsum("bijp,bik,i->bjkp", dJ.conj(), J, self.chain.m).real
        return X + np.swapaxes(X, 1, 2)

    def christoffel_symbols(self, q):
        """Γ_jkp = ½(∂_p M_jk + ∂_k M_jp − ∂_j M_kp) [kg·m²], shape (..., n, n, n)."""
        dM = self.mass_matrix_derivative(q)
        return 0.5 * (dM + np.swapaxes(dM, -1, -2) - np.moveaxis(dM, -1, -3))

    def coriolis_matrix(self, q, dq):
        """C(q, dq)_jk = Σ_p Γ_jkp dq_p [kg·m²/s], shape (..., n, n); Ṁ − 2C is skew-symmetric."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        out = np.empty((len(Q), self.n_dof, self.n_dof))
        for s in range(0, len(Q), _CHUNK):
            dM = self._dM(self._jacobians(Q[s:s + _CHUNK])[2])
            v = V[s:s + _CHUNK]
            out[s:s + _CHUNK] = 0.5 * (np.einsum("bjkp,bp->bjk", dM, v)
                                       + np.einsum("bjpk,bp->bjk", dM, v)
                                       - np.einsum("bkpj,bp->bjk", dM, v))
        return restore(shape, out)

    def gravity_vector(self, q):
        """g(q) = ∂V/∂q = Σ mᵢ g ∂zᵢ/∂q [N·m], shape (..., n)."""
        shape, Q = as_states(self.n_dof, q)
        J = self._jacobians(Q)[2]
        return restore(shape, self.chain.g * np.einsum("i,bij->bj", self.chain.m, J.imag))

    def bias_forces(self, q, dq):
        """C(q, dq)·dq + g(q) [N·m], shape (..., n)."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        z, _, J = self._jacobians(Q)
        return restore(shape, self._bias(z, J, V))

    def inverse_dynamics(self, q, dq, ddq):
        """τ = M ddq + C dq + g [N·m], shape (..., n)."""
        shape, Q, V, A = as_states(self.n_dof, q, dq, ddq)
        ch = self.chain
        z, _, J = self._jacobians(Q)
        acc = np.einsum("bij,bj->bi", J, A) + self._jdot_dq(z, V) + 1j * ch.g
        tau = np.einsum("bij,bi->bj", J.conj(), ch.m * acc).real + A @ self._I_rot
        return restore(shape, tau)

    def forward_dynamics(self, q, dq, tau):
        """ddq = M⁻¹ (τ − C dq − g) [rad/s²] by a linear solve, shape (..., n)."""
        shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))
        z, _, J = self._jacobians(Q)
        rhs = T - self._bias(z, J, V)
        return restore(shape, np.linalg.solve(self._mass(J), rhs[..., None])[..., 0])

    def kinetic_energy(self, q, dq):
        """½ Σ mᵢ |vᵢ|² + Iᵢ ωᵢ² [J], shape (...)."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        J = self._jacobians(Q)[2]
        v = np.einsum("bij,bj->bi", J, V)
        omega = np.cumsum(V, axis=1)
        ch = self.chain
        return restore(shape, 0.5 * (np.abs(v) ** 2 @ ch.m + omega ** 2 @ ch.I))

    def potential_energy(self, q):
        """V = Σ mᵢ g zᵢ [J], shape (...); zero when every COM is at the base height."""
        shape, Q = as_states(self.n_dof, q)
        c = self.chain.positions(Q)[2]
        return restore(shape, self.chain.g * (c.imag @ self.chain.m))
