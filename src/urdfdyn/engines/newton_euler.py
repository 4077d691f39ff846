"""Hand-written recursive Newton–Euler dynamics of a planar N-link arm, O(n) per state.

Outward pass (base to tip), for link i with absolute angle φ_i and direction u_i = exp(iφ_i):
ω_i = ω_{i−1} + q̇_i, α_i = α_{i−1} + q̈_i, COM acceleration
a_ci = a_i + (iα_i − ω_i²) r_i u_i, next joint a_{i+1} = a_i + (iα_i − ω_i²) L_i u_i, starting
from a_0 = +g ẑ (gravity as an upward base acceleration). Inward pass (tip to base): the force
link i−1 exerts on link i is f_i = m_i a_ci + f_{i+1}; the moment about joint i is
n_i = I_i α_i + (r_i u_i) × m_i a_ci + (L_i u_i) × f_{i+1} + n_{i+1}, and τ_i = n_i.
In the plane rotations commute, so every recursion is a running sum over links: ``np.cumsum``
along the link axis (forward outward, reversed inward), each step one vector operation over the
whole batch. Nothing loops over states.

The mass matrix is RNEA with unit accelerations, q̇ = 0 and no gravity, all n columns carried
side by side in one pass over the links (column j moves only links i ≥ j, and by symmetry only
columns j ≤ i are needed at link i): O(n²) per state, no repeated kinematics.

Forward dynamics is the articulated-body recursion of :mod:`~urdfdyn.engines._planar_aba`,
O(n) per state without forming M (the Cholesky solve it equals stays as the reference).

One state given as float64 ndarrays of shape (n,) runs the same recursion and composite-body M
as jitted scalar loops (:mod:`urdfdyn.engines._planar_kernels`, numba, imported on first use);
this numpy code stays the reference they are tested against.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._planar import PlanarEngine, blocks, cross
from ._planar_aba import rnea_states, state_blocks
from ._planar_derivatives import PlanarDerivatives
from ._planar_forward import ArticulatedForward
from ._planar_jit import JitLinks
from ._single import vector, vectors
from .base import FloatArray, ModelIdentity
from .batching import as_states, restore, thread_count

__all__ = ["NewtonEulerDynamics"]

_SMALL_MASS = 1024  # B·n below which _mass_small (fewer, larger numpy calls) is faster
_SCALAR_RNEA = 24   # n up to which one state goes through the scalar recursion (no numpy)
_SCALAR_MASS = 10   # n up to which one state's M is summed in plain floats (O(n²) Python ops)


class NewtonEulerDynamics(PlanarDerivatives, ArticulatedForward, JitLinks, PlanarEngine):
    """Recursive Newton–Euler dynamics of a :class:`~urdfdyn.model.arm.PlanarArm`.

    Args:
        arm: a PlanarArm, or any object with ``.links`` and ``.gravity`` (the article's model).
        threads: ``None`` (default): batched forward dynamics by the readable numpy recursion.
            An int >= 1: by the compiled kernel of
            :mod:`~urdfdyn.engines._planar_batch_kernels` on that many threads (capped at the
            machine's cores; numba is imported at the first batched call). Results agree with
            the numpy recursion to rounding (same formulas, same order).
    """

    name = "newton-euler"

    def __init__(self, arm: Any, *, joint_names: Sequence[str] | None = None,
                 identity: ModelIdentity | None = None, threads: int | None = None):
        super().__init__(arm, joint_names=joint_names, identity=identity)
        self.threads = thread_count(threads, allow_none=True)
        chain = self.chain
        self._eye = np.eye(chain.n)
        lower = np.tril(np.ones((chain.n, chain.n)))[:, :, None]   # [i, j, 1]: j <= i
        self._lower_m = lower * chain.m[:, None, None]
        self._lower_I = lower * chain.I[:, None, None]
        self._tril = lower[:, :, 0].astype(bool)
        m, L, r, I = (x.tolist() for x in (chain.m, chain.L, chain.r, chain.I))
        self._links: tuple[tuple[float, float, float, float], ...] = tuple(
            zip(m, L, r, I, strict=True))

    def _rnea(self, Q: FloatArray, V: FloatArray, A: FloatArray, gravity: bool = True,
              scalar: bool = True) -> FloatArray:
        """τ for (B, n) arrays, by running sums over the links.

        ``gravity=False`` drops the base acceleration; ``scalar=False`` keeps one state on the
        vectorized path (bitwise the same as a row of a batch).

        Planar rotations commute, so each recursion is a running sum along the link axis:
        ``a_{i+1} = a_i + spin_i L_i`` outward and ``f_i = f_{i+1} + F_i``,
        ``n_i = n_{i+1} + (moment of link i)`` inward are ``np.cumsum`` over links (forward and
        reversed), evaluated on (n, B) arrays so each step of the recursion is one contiguous
        vector operation over the batch. O(n) per state.
        """
        if scalar and len(Q) == 1 and self.n_dof <= _SCALAR_RNEA:
            return self._rnea_one(Q[0], V[0], A[0], gravity)[None]
        ch = self.chain
        u = np.exp(1j * np.cumsum(Q.T, axis=0))      # (n, B): exp(iφ_i)
        omega = np.cumsum(V.T, axis=0)
        alpha = np.cumsum(A.T, axis=0)
        spin = (1j * alpha - omega * omega) * u        # second derivative of u_i
        # outward: a_com_i = a_i + spin_i r_i, a_i = a_0 + Σ_{k<i} spin_k L_k
        a_com = np.cumsum(spin * ch.L_col, axis=0)
        a_com -= spin * ch.L_minus_r_col
        if gravity:
            a_com += 1j * ch.g                         # a_0 = +g ẑ
        F = a_com * ch.m_col                           # m_i a_ci
        f_next = np.zeros_like(F)                      # f_{i+1} = Σ_{k>i} F_k
        np.cumsum(F[:0:-1], axis=0, out=f_next[-2::-1])
        moment = cross(u, F * ch.r_col + f_next * ch.L_col)
        moment += alpha * ch.I_col
        tau = np.empty_like(moment)                    # τ_i = n_i = Σ_{k>=i} moment_k
        np.cumsum(moment[::-1], axis=0, out=tau[::-1])
        return tau.T

    def _rnea_one(self, q: FloatArray, dq: FloatArray, ddq: FloatArray,
                  gravity: bool = True) -> FloatArray:
        """The same recursion for one state in plain Python floats, (n,) -> (n,).

        For a single state numpy's per-call overhead (~1 µs per operation on tiny arrays)
        dominates; a scalar loop over the links is several times faster up to a few dozen links.
        """
        phi = omega = alpha = 0.0
        a = 1j * self.chain.g if gravity else 0j
        outward: list[tuple[complex, float, complex]] = []
        for (m, L, r, _), qi, vi, ai in zip(self._links, q.tolist(), dq.tolist(), ddq.tolist(),
                                            strict=True):
            phi += qi
            omega += vi
            alpha += ai
            u = complex(math.cos(phi), math.sin(phi))
            spin = complex(-omega * omega, alpha) * u
            outward.append((u, alpha, m * (a + spin * r)))   # (u_i, α_i, m_i a_ci)
            a += spin * L
        tau = np.empty(len(outward))
        f, moment = 0j, 0.0
        for i in range(len(outward) - 1, -1, -1):
            _, L, r, I = self._links[i]
            u, alpha, F = outward[i]
            x = r * F + L * f
            moment += I * alpha + (u.real * x.imag - u.imag * x.real)   # u × x
            f += F
            tau[i] = moment
        return tau

    def _rnea_blocks(self, Q: FloatArray, V: FloatArray | None, A: FloatArray | None,
                     ) -> FloatArray:
        """:meth:`_rnea` over blocks of :func:`rnea_states` states into one (B, n) output.

        ``None`` for V or A means zeros (made per block): temporaries stay O(block · n).
        """
        B, n = Q.shape
        if B <= rnea_states(n):
            zero = np.zeros_like(Q) if V is None or A is None else Q
            return self._rnea(Q, zero if V is None else V, zero if A is None else A)
        out = np.empty((B, n))
        for s in state_blocks(B, rnea_states(n)):
            zero = np.zeros_like(Q[s])
            out[s] = self._rnea(Q[s], zero if V is None else V[s], zero if A is None else A[s])
        return out

    # ------------------------------------------------------------------ the protocol
    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """τ = RNEA(q, dq, ddq) [N·m], shape (..., n)."""
        if vectors(q, dq, ddq) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                return jit.ne_rnea(self._jit_links, self.chain.g, q, dq, ddq)
            except ValueError:   # not n long: the general path says what is wrong
                pass
        shape, Q, V, A = as_states(self.n_dof, q, dq, ddq)
        return restore(shape, self._rnea_blocks(Q, V, A))

    compute_torques = inverse_dynamics  # the article's name

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """g(q) = RNEA(q, 0, 0) [N·m], shape (..., n)."""
        if vector(q) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                return jit.ne_gravity(self._jit_links, self.chain.g, q)
            except ValueError:   # not n long: the general path says what is wrong
                pass
        shape, Q = as_states(self.n_dof, q)
        return restore(shape, self._rnea_blocks(Q, None, None))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) = RNEA(q, dq, 0) [N·m], shape (..., n)."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        return restore(shape, self._rnea_blocks(Q, V, None))

    def _mass(self, Q: FloatArray) -> FloatArray:
        """M for (B, n) angles: RNEA(q, 0, e_j) without gravity for every column j at once."""
        B, n = Q.shape
        if B == 1 and n <= _SCALAR_MASS:
            return self._mass_one(Q[0])[None]
        return self._mass_small(Q) if B * n < _SMALL_MASS else self._mass_columns(Q)

    def _mass_columns(self, Q: FloatArray) -> FloatArray:
        """The unit-acceleration RNEA with the n columns as a (B, n) axis, a loop over links.

        For unit acceleration of joint j every link i ≥ j has α_i = 1 and ω_i = 0, so the COM
        acceleration is ``a_i + i u_i r_i`` with ``a`` the accumulated ``i u_k L_k`` of the links
        between j and i; links i < j stay at rest. The inward pass gives ``M[i, j]`` for j ≤ i
        (the lower triangle), mirrored to the upper one. Fastest for large batches.
        """
        ch = self.chain
        B, n = Q.shape
        u = np.exp(1j * np.cumsum(Q, axis=1))
        u_conj = u.conj()
        du = 1j * u                                   # d u_i / d φ_i
        a = np.zeros((B, n), dtype=complex)           # joint-i acceleration, one column per j
        forces = []
        for i in range(n):                            # outward: columns j <= i move
            a_i, du_i = a[:, :i + 1], du[:, i, None]
            forces.append(ch.m[i] * (a_i + du_i * ch.r[i]))
            a_i += du_i * ch.L[i]
        M = np.empty((B, n, n))
        f = np.zeros((B, n), dtype=complex)
        moment = np.zeros((B, n))
        for i in range(n - 1, -1, -1):                # inward: columns j <= i
            f_i, moment_i = f[:, :i + 1], moment[:, :i + 1]
            moment_i += ch.I[i] + (u_conj[:, i, None] * (ch.r[i] * forces[i]
                                                           + ch.L[i] * f_i)).imag
            f_i += forces[i]
            M[:, i, :i + 1] = moment_i
            M[:, :i, i] = moment_i[:, :i]
        return M

    def _mass_one(self, q: FloatArray) -> FloatArray:
        """M for one state in plain Python floats, (n,) -> (n, n).

        The inward pass of the unit-acceleration RNEA collapses into composite-body sums: for
        j ≤ i, ``M[i, j] = Σ_{k≥i} I_k + m_k (c_k − p_i)·(c_k − p_j)``
        ``= D_i + (p_i − p_j)·H_i`` with ``H_i = Σ_{k≥i} m_k (c_k − p_i)`` and
        ``D_i = Σ_{k≥i} I_k + m_k |c_k − p_i|² = M[i, i]``, both carried from joint i+1 to
        joint i by the shift ``d = L_i u_i`` (O(n²) per state, no numpy per-call overhead).
        """
        n = len(q)
        phi, joint = 0.0, 0j
        p: list[complex] = []
        u: list[complex] = []
        for (_, L, _, _), qi in zip(self._links, q.tolist(), strict=True):
            phi += qi
            u.append(complex(math.cos(phi), math.sin(phi)))
            p.append(joint)
            joint += L * u[-1]
        rows = [[0.0] * n for _ in range(n)]
        H, K, m_out, I_out = 0j, 0.0, 0.0, 0.0     # composite of links > i about joint i + 1
        for i in range(n - 1, -1, -1):
            m, L, r, I = self._links[i]
            d = L * u[i]
            K += 2.0 * (d.real * H.real + d.imag * H.imag) + m_out * L * L
            H += m_out * d                           # now about joint i
            K += m * r * r
            H += m * r * u[i]
            m_out += m
            I_out += I
            D = I_out + K
            rows[i][i] = D
            p_i = p[i]
            for j in range(i):
                x = p_i - p[j]
                rows[i][j] = rows[j][i] = D + x.real * H.real + x.imag * H.imag
        return np.array(rows)

    def _mass_small(self, Q: FloatArray) -> FloatArray:
        """The same recursion as running sums over links, on (n, n, B) arrays.

        The fewest numpy calls, for one state or a few (the column loop's per-link overhead
        dominates there).
        """
        ch = self.chain
        u = np.exp(1j * np.cumsum(Q.T, axis=0))      # (n, B)
        du = 1j * u
        before = np.cumsum(du * ch.L_col, axis=0)
        before -= du * ch.L_col                        # Σ_{k<i} du_k L_k
        # unit acceleration of joint j: a_com[i, j] = Σ_{j<=k<i} du_k L_k + du_i r_i (j <= i)
        F = (before + du * ch.r_col)[:, None] - before[None, :]
        F *= self._lower_m
        f_next = np.zeros_like(F)
        np.cumsum(F[:0:-1], axis=0, out=f_next[-2::-1])
        moment = cross(u[:, None], F * ch.r_col[:, None] + f_next * ch.L_col[:, None])
        moment += self._lower_I
        M = np.empty_like(moment)
        np.cumsum(moment[::-1], axis=0, out=M[::-1])
        M = M.transpose(2, 0, 1)
        return np.where(self._tril, M, np.swapaxes(M, 1, 2))  # exactly symmetric

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q) column by column from unit accelerations [kg·m²], shape (..., n, n)."""
        if vector(q) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                return jit.ne_mass(self._jit_links, q)
            except ValueError:   # not n long: the general path says what is wrong
                pass
        shape, Q = as_states(self.n_dof, q)
        n = self.n_dof
        out = np.empty((len(Q), n, n))
        for s in blocks(len(Q), self.n_dof):
            out[s] = self._mass(Q[s])
        return restore(shape, out)

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """The Christoffel C(q, dq) [kg·m²/s] by polarization of RNEA, shape (..., n, n).

        ``h(u) = RNEA(q, u, 0) − g(q)`` is the quadratic form ``Γ(u, u)`` with Γ symmetric in its
        two velocity slots, so column k of C is ``Γ(e_k, dq) = ½[h(e_k + dq) − h(e_k) − h(dq)]``:
        exact (no finite differences), n + 2 recursions per state.
        """
        shape, Q, V = as_states(self.n_dof, q, dq)
        B, n = Q.shape
        C = np.empty((B, n, n))
        for s in state_blocks(B, rnea_states(n)):
            Qs, Vs = Q[s], V[s]
            zero = np.zeros_like(Vs)

            # vectorized even for one state: C has exact zeros up to cancellation, and a single
            # state must give bitwise the batch's numbers (crosscheck compares them)
            def h(vel: FloatArray, Qs: FloatArray = Qs, zero: FloatArray = zero) -> FloatArray:
                return self._rnea(Qs, vel, zero, gravity=False, scalar=False)

            hv = h(Vs)
            Cs = C[s]
            for k in range(n):
                Cs[:, :, k] = 0.5 * (h(Vs + self._eye[k])
                                     - h(np.broadcast_to(self._eye[k], Vs.shape)) - hv)
        return restore(shape, C)

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Ddq by the articulated-body recursion [rad/s²], O(n) per state, shape (..., n).

        See :mod:`~urdfdyn.engines._planar_aba` (no mass matrix is formed; the solve
        ``M⁻¹ (τ − RNEA(q, dq, 0))`` it equals is :meth:`_forward_by_solve`).

        Raises:
            InvalidModel: a joint moves no mass (see :meth:`Engine.singular_error`).
        """
        if vectors(q, dq, tau) and (jit := self._kernels()) is not None:   # one state: jitted
            try:
                ddq, ok = jit.ne_forward(self._jit_links, self.chain.g, q, dq, tau)
            except ValueError:   # not n long: the general path says what is wrong
                ok = False
            if ok:   # else the general path applies the singular-M policy
                return ddq
        shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))
        return restore(shape, self._forward_aba(Q, V, T))

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Σ ½ mᵢ |v_ci|² + ½ Iᵢ ωᵢ² from the outward velocity recursion [J], shape (...)."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        out = np.empty(len(Q))
        for s in state_blocks(len(Q), rnea_states(self.n_dof)):
            out[s] = self._kinetic(Q[s], V[s])
        return restore(shape, out)

    def _kinetic(self, Q: FloatArray, V: FloatArray) -> FloatArray:
        """Kinetic energy [J] of (B, n) states, shape (B,)."""
        ch = self.chain
        u = np.exp(1j * np.cumsum(Q, axis=1))
        omega = np.cumsum(V, axis=1)
        turn = 1j * omega * u
        v = np.zeros(len(Q), dtype=complex)
        energy = np.zeros(len(Q))
        for i in range(self.n_dof):
            v_com = v + turn[:, i] * ch.r[i]
            energy += 0.5 * (ch.m[i] * np.abs(v_com) ** 2 + ch.I[i] * omega[:, i] ** 2)
            v = v + turn[:, i] * ch.L[i]
        return energy

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """V = Σ mᵢ g zᵢ [J], shape (...)."""
        shape, Q = as_states(self.n_dof, q)
        ch, out = self.chain, np.empty(len(Q))
        for s in state_blocks(len(Q), rnea_states(self.n_dof)):
            out[s] = ch.g * (ch.positions(Q[s])[2].imag @ ch.m)
        return restore(shape, out)
