r"""Articulated-body forward dynamics of a planar chain: q̈ in O(n) per state, no mass matrix.

Notation of :mod:`~urdfdyn.engines.newton_euler` (points of the x–z plane as 2-vectors, link i
with direction u_i, joint point p_i, COM at ρ_i = r_i u_i from it, next joint at l_i = L_i u_i):
``a_i`` is the (classical) acceleration of joint point i, α_i the absolute angular acceleration
of link i, ``e_i = i l_i`` and ``s_i = i ρ_i`` (so ``l × x = e·x``, ``ρ × x = s·x``),
``w_i = −ω_i² l_i`` and ``w'_i = −ω_i² ρ_i`` the centripetal terms. Then
``a_{i+1} = a_i + α_i e_i + w_i`` and the COM acceleration is ``a_i + α_i s_i + w'_i``.

The subtree of links ≥ i is a pinned chain driven by the acceleration of its pin: given the
torques, the force it takes through joint i is affine in ``a_i``, ``f_i = K_i a_i + k_i``
(K_i the 2×2 articulated inertia, symmetric). The moment balance of link i about joint i,
``τ_i − τ_{i+1} = D_i α_i + U_i·a_i + b_i`` with

.. math::
    D_i = I_i + m_i r_i^2 + e_i^T K_{i+1} e_i, \quad U_i = m_i s_i + K_{i+1} e_i, \quad
    b_i = e_i^T (K_{i+1} w_i + k_{i+1}),

gives α_i, and its force balance the recursion (tip to base, ``K_{n+1} = 0``, ``k_{n+1} = 0``)

.. math::
    K_i = m_i 1 + K_{i+1} − U_i U_i^T / D_i, \quad
    k_i = m_i w'_i + K_{i+1} w_i + k_{i+1} + U_i (τ_i − τ_{i+1} − b_i) / D_i.

The outward pass starts from ``a_1 = +g ẑ`` (gravity as an upward base acceleration) and
``α_0 = 0``: ``α_i = (τ_i − τ_{i+1} − b_i − U_i·a_i) / D_i``, ``q̈_i = α_i − α_{i−1}``. Every
quantity is taken about a joint point, so nothing cancels at large n. D_i is the articulated
inertia about joint i (> 0 for any arm with mass). The same inward loop carries the composite
inertia ``diag M_ii = Σ_{k≥i} I_k + m_k |c_k − p_i|²`` for the engine's singular-M policy.

Batches are processed link-major, (n, B) arrays in chunks of :func:`chunk_states` states so
temporaries stay within a few MiB whatever the batch; each step of a loop over the links is one
vector operation over the chunk.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ._planar import PlanarChain
from .base import FloatArray

__all__ = ["CHUNK_BYTES", "RNEA_BYTES", "chunk_states", "rnea_states", "state_blocks", "aba",
           "aba_one"]

CHUNK_BYTES = 2 << 20
"""Target size [bytes] of the (n, B) rows the two passes share (6 float64 per link and state):
small enough to stay in cache between the inward and the outward pass (at n = 100, chunks of
2,048 states were ~1.5 × slower per state than chunks of 512)."""
RNEA_BYTES = 16 << 20
"""Target size [bytes] of the temporaries of one block of the Newton–Euler recursions."""


def chunk_states(n: int) -> int:
    """States per chunk for an n-link arm: ``CHUNK_BYTES / (48 n)``, clamped to [512, 8192]."""
    return int(min(8192, max(512, CHUNK_BYTES // (48 * max(n, 1)))))


def rnea_states(n: int) -> int:
    """States per block of the O(n) Newton–Euler recursions: ``RNEA_BYTES / (128 n)``.

    About 128 bytes of temporaries per link and state; clamped to [256, 16384].
    """
    return int(min(16384, max(256, RNEA_BYTES // (128 * max(n, 1)))))


def state_blocks(total: int, size: int) -> list[slice]:
    """Slices covering ``range(total)`` in blocks of ``size`` states."""
    return [slice(s, min(s + size, total)) for s in range(0, total, size)] or [slice(0, 0)]


def aba(chain: PlanarChain, Q: FloatArray, V: FloatArray, T: FloatArray,
        out: FloatArray, diag: FloatArray) -> None:
    """Forward dynamics of a chunk of states, written into ``out``; diag(M) into ``diag``.

    Args:
        chain: the arm's constants.
        Q: joint angles [rad], shape (B, n).
        V: joint rates [rad/s], shape (B, n).
        T: joint torques [N·m], shape (B, n).
        out: q̈ [rad/s²], shape (B, n), filled.
        diag: the diagonal of M(q) [kg·m²], shape (B, n), filled.
    """
    n = chain.n
    m, L, r, inertia = (x.tolist() for x in (chain.m, chain.L, chain.r, chain.I))
    phi = np.cumsum(Q.T, axis=0)                     # (n, B)
    ux, uz = np.cos(phi), np.sin(phi)
    del phi
    omega2 = np.cumsum(V.T, axis=0)
    omega2 *= omega2                                  # ω_i²
    tau = np.ascontiguousarray(T.T)
    c = np.empty_like(ux)                             # (τ_i − τ_{i+1} − b_i) / D_i
    gx, gz = np.empty_like(ux), np.empty_like(ux)     # U_i / D_i
    B = Q.shape[0]
    kxx, kxz, kzz, kx, kz = (np.zeros(B) for _ in range(5))
    hx, hz, second = np.zeros(B), np.zeros(B), np.zeros(B)   # composite moments about p_{i+1}
    m_out = i_out = 0.0
    dtau = np.zeros(B)
    for i in range(n - 1, -1, -1):                    # inward
        ex, ez = -L[i] * uz[i], L[i] * ux[i]          # e_i = i l_i
        kex, kez = kxx * ex + kxz * ez, kxz * ex + kzz * ez     # K_{i+1} e_i
        wx, wz = -L[i] * omega2[i] * ux[i], -L[i] * omega2[i] * uz[i]   # w_i
        D = ex * kex + ez * kez
        D += inertia[i] + m[i] * r[i] * r[i]
        Ux, Uz = kex - m[i] * r[i] * uz[i], kez + m[i] * r[i] * ux[i]
        b = kex * wx + kez * wz + ex * kx + ez * kz
        if i + 1 < n:
            np.subtract(tau[i], tau[i + 1], out=dtau)
        else:
            dtau = tau[i].copy()
        np.divide(dtau - b, D, out=c[i])
        np.divide(Ux, D, out=gx[i])
        np.divide(Uz, D, out=gz[i])
        # k_i = m_i w'_i + K_{i+1} w_i + k_{i+1} + U_i c_i, then K_i (old K used first)
        kx += kxx * wx + kxz * wz + Ux * c[i] - m[i] * r[i] * omega2[i] * ux[i]
        kz += kxz * wx + kzz * wz + Uz * c[i] - m[i] * r[i] * omega2[i] * uz[i]
        kxx += m[i] - Ux * gx[i]
        kxz -= Ux * gz[i]
        kzz += m[i] - Uz * gz[i]
        # composite inertia about joint i: shift from p_{i+1} by l_i, then add link i
        lx, lz = L[i] * ux[i], L[i] * uz[i]
        second += 2.0 * (lx * hx + lz * hz) + m_out * L[i] * L[i] + m[i] * r[i] * r[i]
        hx += m_out * lx + m[i] * r[i] * ux[i]
        hz += m_out * lz + m[i] * r[i] * uz[i]
        m_out += m[i]
        i_out += inertia[i]
        diag[:, i] = second + i_out
    ax, az = np.zeros(B), np.full(B, chain.g)         # a_1 = +g ẑ
    alpha_prev = np.zeros(B)
    for i in range(n):                                # outward
        alpha = c[i] - gx[i] * ax - gz[i] * az
        np.subtract(alpha, alpha_prev, out=out[:, i])
        ax += -L[i] * (alpha * uz[i] + omega2[i] * ux[i])
        az += L[i] * (alpha * ux[i] - omega2[i] * uz[i])
        alpha_prev = alpha


def aba_one(links: Sequence[tuple[float, float, float, float]], g: float, q: FloatArray,
            dq: FloatArray, tau: FloatArray) -> tuple[FloatArray, list[float]]:
    """The same recursion for one state in plain Python floats.

    Args:
        links: ``(m, L, r, I)`` per link.
        g: gravity along −z [m/s²].
        q: joint angles [rad], shape (n,).
        dq: joint rates [rad/s], shape (n,).
        tau: joint torques [N·m], shape (n,).

    Returns:
        ``(ddq, diag)``: q̈ [rad/s²] of shape (n,) and the diagonal of M(q) [kg·m²], n floats.
    """
    n = len(links)
    phi = om = 0.0
    u: list[tuple[float, float]] = []
    w2: list[float] = []
    for qi, vi in zip(q.tolist(), dq.tolist(), strict=True):
        phi += qi
        om += vi
        u.append((math.cos(phi), math.sin(phi)))
        w2.append(om * om)
    t = tau.tolist() + [0.0]
    kxx = kxz = kzz = kx = kz = 0.0
    hx = hz = second = m_out = i_out = 0.0
    cs, gxs, gzs = [0.0] * n, [0.0] * n, [0.0] * n
    diag = [0.0] * n
    for i in range(n - 1, -1, -1):
        m, L, r, inertia = links[i]
        ux, uz = u[i]
        ex, ez = -L * uz, L * ux
        kex, kez = kxx * ex + kxz * ez, kxz * ex + kzz * ez
        wx, wz = -L * w2[i] * ux, -L * w2[i] * uz
        D = ex * kex + ez * kez + (inertia + m * r * r)
        Ux, Uz = kex - m * r * uz, kez + m * r * ux
        b = kex * wx + kez * wz + ex * kx + ez * kz
        c = (t[i] - t[i + 1] - b) / D
        gx, gz = Ux / D, Uz / D
        cs[i], gxs[i], gzs[i] = c, gx, gz
        kx += kxx * wx + kxz * wz + Ux * c - m * r * w2[i] * ux
        kz += kxz * wx + kzz * wz + Uz * c - m * r * w2[i] * uz
        kxx += m - Ux * gx
        kxz -= Ux * gz
        kzz += m - Uz * gz
        lx, lz = L * ux, L * uz
        second += 2.0 * (lx * hx + lz * hz) + m_out * L * L + m * r * r
        hx += m_out * lx + m * r * ux
        hz += m_out * lz + m * r * uz
        m_out += m
        i_out += inertia
        diag[i] = second + i_out
    ax, az, alpha_prev = 0.0, g, 0.0
    ddq = np.empty(n)
    for i in range(n):
        _, L, _, _ = links[i]
        ux, uz = u[i]
        alpha = cs[i] - gxs[i] * ax - gzs[i] * az
        ddq[i] = alpha - alpha_prev
        ax -= L * (alpha * uz + w2[i] * ux)
        az += L * (alpha * ux - w2[i] * uz)
        alpha_prev = alpha
    return ddq, diag
