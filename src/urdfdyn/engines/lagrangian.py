r"""Hand-written Lagrangian dynamics of a planar N-link arm, from the link Jacobians.

With ``J_i`` the Jacobian of link i's centre of mass and ``Jω_i`` that of its angle,

.. math::
    M = \sum_i m_i J_i^T J_i + I_i J_{\omega i}^T J_{\omega i}, \qquad
    g = \partial V / \partial q, \qquad
    C_{jk} = \sum_p \Gamma_{jkp} \dot q_p,\;
    \Gamma_{jkp} = \tfrac12 (\partial_p M_{jk} + \partial_k M_{jp} - \partial_j M_{kp}).

Column j of ``J_i`` is ``axis × (c_i − p_j)`` for j ≤ i, i.e. ``i·(c_i − p_j)`` with points of the
plane as complex numbers; its derivative is analytic: ``∂J_i[:, j]/∂q_p = i·J_i[:, max(j, p)]``.
``christoffel_symbols`` builds Γ from that analytic ∂M/∂q (no finite differences), O(n⁴) per
state. ``coriolis_matrix`` returns the same Christoffel C in O(n³): for a planar chain Jω is
constant and ``C = Σ_i m_i J_iᵀ J̇_i`` with ``J̇_i[:, j] = i (ċ_i − ṗ_j)`` equals ``Σ_p Γ_jkp q̇_p``
entry by entry (a test checks it against the tensor). ``inverse_dynamics`` evaluates the same
Lagrange equations in Jacobian-factored form, ``τ = Σ J_iᵀ m_i (J_i q̈ + J̇_i q̇ + g ẑ) +
I_i Jωᵀ Jω q̈``, where ``J̇_i q̇`` is the centripetal acceleration of the COM, O(n²) per state; a
test shows that ``C(q, q̇)·q̇`` from the Christoffel symbols is the same.

Internally the Jacobians are real, mass-weighted and stacked, ``G = √m [Re J; Im J]`` of shape
(B, 2n, n), so that ``M = Gᵀ G + Σ I_i Jωᵀ Jω`` is one batched real matmul; large batches are
processed in blocks (:func:`~urdfdyn.engines._planar.block_states`) to bound memory.

One state given as float64 ndarrays of shape (n,) runs the same Jacobian formulas as a jitted scalar
loop (:mod:`urdfdyn.engines._planar_kernels`, numba, imported on first use); this numpy code
stays the reference it is tested against.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._planar import ComplexArray, PlanarEngine, blocks, real_jacobian
from ._planar_derivatives import PlanarDerivatives
from ._planar_jit import JitLinks
from ._single import vector, vectors
from .base import FloatArray, ModelIdentity
from .batching import as_states, restore, solve_spd

__all__ = ["LagrangianDynamics"]

_CHUNK = 256  # states per block for the (B, n, n, n) Christoffel tensors (bounds memory)


class LagrangianDynamics(PlanarDerivatives, JitLinks, PlanarEngine):
    """Closed-form Lagrangian dynamics of a planar arm with any number of links.

    The arm is a :class:`~urdfdyn.model.arm.PlanarArm` (or an object that converts to one).

    Args:
        arm: a PlanarArm, or any object with ``.links`` (mass, length, inertia, com_ratio) and
            ``.gravity`` such as the article's ``RobotModel``.
    """

    name = "lagrangian"

    def __init__(self, arm: Any, *, joint_names: Sequence[str] | None = None,
                 identity: ModelIdentity | None = None):
        super().__init__(arm, joint_names=joint_names, identity=identity)
        chain = self.chain
        n = self.n_dof
        idx = np.arange(n)
        self._max = np.maximum.outer(idx, idx)                       # max(j, k)
        self._lower = (idx[:, None] >= idx[None, :]).astype(float)   # [i, j]: j <= i
        suffix_I = np.cumsum(chain.I[::-1])[::-1]                    # Σ_{i>=s} I_i
        self._I_rot = suffix_I[self._max]                            # Σ_i I_i Jωᵀ Jω
        self._sqrt_m = np.sqrt(chain.m)
        self._wmask = self._sqrt_m[:, None] * self._lower            # √m_i [j <= i]
        self._g_w = 1j * chain.g * self._sqrt_m                      # √m_i g ẑ, complex (n,)

    # ------------------------------------------------------------------ kinematics
    def _jacobians(self, Q: FloatArray) -> tuple[ComplexArray, ComplexArray, ComplexArray]:
        """COM Jacobians, complex (B, n_links, n_joints): ``J[b, i, j] = i (c_i − p_j)``, j ≤ i."""
        z, p, c = self.chain.positions(Q)
        J = 1j * (c[:, :, None] - p[:, None, :]) * self._lower
        return z, c, J

    def _G(self, Q: FloatArray) -> tuple[ComplexArray, FloatArray]:
        """``(z, G)``: unit link directions (B, n) and ``G = √m [Re J; Im J]``, (B, 2n, n)."""
        z, p, c = self.chain.positions(Q)
        return z, real_jacobian(c, p, self._wmask)

    def _jdot_dq(self, z: ComplexArray, dq: FloatArray) -> ComplexArray:
        """``J̇_i q̇``: centripetal acceleration of each COM, complex (B, n).

        ``−Σ_{k<i} ω_k² L_k u_k − ω_i² r_i u_i``, written as one running sum.
        """
        ch = self.chain
        omega = np.cumsum(dq, axis=1)
        w2z = omega * omega * z
        acc = np.cumsum(w2z * ch.L, axis=1)
        acc -= w2z * ch.L_minus_r
        return np.negative(acc, out=acc)

    @staticmethod
    def _stack(w: ComplexArray) -> FloatArray:
        """Complex (B, n) -> real (B, 2n, 1) ``[Re w; Im w]``, the row layout of ``G``."""
        return np.concatenate([w.real, w.imag], axis=1)[..., None]

    def _mass(self, G: FloatArray) -> FloatArray:
        return np.matmul(np.swapaxes(G, 1, 2), G) + self._I_rot

    def _bias(self, z: ComplexArray, G: FloatArray, dq: FloatArray) -> FloatArray:
        """C·dq + g = Σ J_iᵀ m_i (J̇_i q̇ + g ẑ), both from the Jacobians, (B, n)."""
        f = self._stack(self._sqrt_m * self._jdot_dq(z, dq) + self._g_w)
        return np.matmul(np.swapaxes(G, 1, 2), f)[..., 0]

    def _blockwise(self, fn: Callable[..., NDArray[Any]], out: FloatArray,
                   *arrays: FloatArray) -> FloatArray:
        """``out[s] = fn(*(a[s] for a in arrays))`` over blocks of states; returns ``out``."""
        for s in blocks(len(out), self.n_dof):
            out[s] = fn(*(a[s] for a in arrays))
        return out

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q) = Σ mᵢ Jᵢᵀ Jᵢ + Iᵢ Jωᵢᵀ Jωᵢ [kg·m²], shape (..., n, n)."""
        if vector(q) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                return jit.lag_mass(self._jit_links, q)
            except ValueError:   # not n long: the general path says what is wrong
                pass
        shape, Q = as_states(self.n_dof, q)
        n = self.n_dof
        return restore(shape, self._blockwise(lambda x: self._mass(self._G(x)[1]),
                                              np.empty((len(Q), n, n)), Q))

    def mass_matrix_derivative(self, q: ArrayLike) -> FloatArray:
        """Analytic ∂M/∂q [kg·m²/rad], shape (..., n, n, n); entry [j, k, p] is ∂M_jk/∂q_p."""
        shape, Q = as_states(self.n_dof, q)
        return restore(shape, np.concatenate(
            [self._dM(self._jacobians(Q[s:s + _CHUNK])[2]) for s in range(0, len(Q), _CHUNK)]))

    def _dM(self, J: ComplexArray) -> FloatArray:
        dJ = 1j * J[:, :, self._max]                                  # [b, i, j, p]
        X = np.einsum("bijp,bik,i->bjkp", dJ.conj(), J, self.chain.m).real
        return X + np.swapaxes(X, 1, 2)

    def christoffel_symbols(self, q: ArrayLike) -> FloatArray:
        """Γ_jkp = ½(∂_p M_jk + ∂_k M_jp − ∂_j M_kp) [kg·m²], shape (..., n, n, n)."""
        dM = self.mass_matrix_derivative(q)
        return 0.5 * (dM + np.swapaxes(dM, -1, -2) - np.moveaxis(dM, -1, -3))

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Christoffel C(q, dq)_jk = Σ_p Γ_jkp dq_p [kg·m²/s], shape (..., n, n).

        Evaluated as ``Σ_i m_i J_iᵀ J̇_i`` (equal entry by entry for a planar chain, whose
        angular Jacobians are constant), O(n³) per state instead of the tensor's O(n⁴);
        Ṁ − 2C is skew-symmetric.
        """
        shape, Q, V = as_states(self.n_dof, q, dq)
        n = self.n_dof
        ch, wmask = self.chain, self._wmask

        def block(x: FloatArray, v: FloatArray) -> FloatArray:
            z, p, c = ch.positions(x)
            _, dp, dc = ch.velocities(z, v)
            G, Gdot = real_jacobian(c, p, wmask), real_jacobian(dc, dp, wmask)
            return np.matmul(np.swapaxes(G, 1, 2), Gdot)

        return restore(shape, self._blockwise(block, np.empty((len(Q), n, n)), Q, V))

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """g(q) = ∂V/∂q = Σ mᵢ g ∂zᵢ/∂q [N·m], shape (..., n)."""
        if vector(q) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                return jit.lag_gravity(self._jit_links, self.chain.g, q)
            except ValueError:   # not n long: the general path says what is wrong
                pass
        shape, Q = as_states(self.n_dof, q)
        f = self._stack(np.broadcast_to(self._g_w, Q.shape))[0]

        def block(x: FloatArray) -> FloatArray:
            G = self._G(x)[1]
            return np.matmul(np.swapaxes(G, 1, 2), f)[..., 0]

        return restore(shape, self._blockwise(block, np.empty(Q.shape), Q))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) [N·m], shape (..., n)."""
        shape, Q, V = as_states(self.n_dof, q, dq)

        def block(x: FloatArray, v: FloatArray) -> FloatArray:
            z, G = self._G(x)
            return self._bias(z, G, v)

        return restore(shape, self._blockwise(block, np.empty(Q.shape), Q, V))

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """τ = Σ Jᵢᵀ mᵢ (Jᵢ ddq + J̇ᵢ dq + g ẑ) + Iᵢ Jωᵢᵀ Jωᵢ ddq [N·m], shape (..., n)."""
        if vectors(q, dq, ddq) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                return jit.lag_inverse(self._jit_links, self.chain.g, q, dq, ddq)
            except ValueError:   # not n long: the general path says what is wrong
                pass
        shape, Q, V, A = as_states(self.n_dof, q, dq, ddq)

        def block(x: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
            z, G = self._G(x)
            # √m_i (J_i ddq + J̇_i dq + g ẑ) in G's real row layout, (B, 2n, 1)
            acc = np.matmul(G, a[..., None])
            acc += self._stack(self._sqrt_m * self._jdot_dq(z, v) + self._g_w)
            return np.matmul(np.swapaxes(G, 1, 2), acc)[..., 0] + a @ self._I_rot

        return restore(shape, self._blockwise(block, np.empty(Q.shape), Q, V, A))

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Ddq = M⁻¹ (τ − C dq − g) [rad/s²] by a Cholesky solve, shape (..., n).

        Raises:
            InvalidModel: a joint moves no mass (see :meth:`Engine.singular_error`).
        """
        if vectors(q, dq, tau) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                ddq, ok = jit.lag_forward(self._jit_links, self.chain.g, q, dq, tau)
            except ValueError:   # not n long: the general path says what is wrong
                ok = False
            if ok:   # else the general path applies the singular-M policy
                return ddq
        shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))

        def block(x: FloatArray, v: FloatArray, t: FloatArray) -> FloatArray:
            z, G = self._G(x)
            M = self._mass(G)
            self.check_mass(M)
            try:
                return solve_spd(M, t - self._bias(z, G, v))
            except np.linalg.LinAlgError:
                raise self.singular_error(M) from None

        return restore(shape, self._blockwise(block, np.empty(Q.shape), Q, V, T))

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """½ Σ mᵢ |vᵢ|² + Iᵢ ωᵢ² [J], shape (...)."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        I = self.chain.I

        def block(x: FloatArray, v: FloatArray) -> FloatArray:
            Gv = np.matmul(self._G(x)[1], v[..., None])[..., 0]    # √m_i v_i, (B, 2n)
            return 0.5 * (np.einsum("bi,bi->b", Gv, Gv) + np.cumsum(v, axis=1) ** 2 @ I)

        return restore(shape, self._blockwise(block, np.empty(len(Q)), Q, V))

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """V = Σ mᵢ g zᵢ [J], shape (...); zero when every COM is at the base height."""
        shape, Q = as_states(self.n_dof, q)
        ch = self.chain
        return restore(shape, self._blockwise(lambda x: ch.g * (ch.positions(x)[2].imag @ ch.m),
                                              np.empty(len(Q)), Q))
