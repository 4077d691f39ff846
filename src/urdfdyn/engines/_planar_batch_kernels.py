r"""Jitted (numba) batched articulated-body forward dynamics of a planar chain, on k threads.

The kernel behind ``NewtonEulerDynamics(arm, threads=k)``: the recursion of
:mod:`~urdfdyn.engines._planar_aba` (same formulas, same order of operations) written as a scalar
loop over the states and compiled, so a batch costs what its arithmetic costs (about 0.15 µs per
state of a 6-link arm, against ~0.7 µs for the numpy recursion and ~1.4 µs for Pinocchio's
``abaInParallel``). With ``threads > 1`` the batch is cut into that many contiguous slices run by
numba's ``prange``; numba's thread count (local to the calling thread) is set for this call only
and restored before it returns, so nothing global changes.

The numpy recursion stays the reference: ``tests/test_batch_kernels.py`` compares both on random
arms. This module imports numba at its top; the engine imports it at its first batched call with
``threads`` set (:func:`kernels`).

Arguments: ``links`` (4, n) masses m [kg], lengths L [m], joint-to-COM distances r [m], COM
inertias I [kg·m²]; ``g`` gravity along −z [m/s²]; ``Q`` [rad], ``V`` [rad/s], ``T`` [N·m] of
shape (B, n), C-contiguous float64; ``out`` (q̈ [rad/s²]) and ``diag`` (diag M(q) [kg·m²]) of
shape (B, n), filled.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

__all__ = ["aba_rows", "aba_threads", "max_threads"]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def aba_rows(links: Any, g: float, Q: Any, V: Any, T: Any, out: Any, diag: Any) -> None:
    """q̈ and diag M of every row of (Q, V, T), on the calling thread."""
    B, n = Q.shape
    m, L, r, inertia = links[0], links[1], links[2], links[3]
    ux, uz, w2 = np.empty(n), np.empty(n), np.empty(n)
    cs, gxs, gzs = np.empty(n), np.empty(n), np.empty(n)
    for b in range(B):
        phi = om = 0.0
        for i in range(n):
            phi += Q[b, i]
            om += V[b, i]
            ux[i], uz[i], w2[i] = math.cos(phi), math.sin(phi), om * om
        kxx = kxz = kzz = kx = kz = 0.0
        hx = hz = second = m_out = i_out = 0.0
        for i in range(n - 1, -1, -1):                       # inward
            ex, ez = -L[i] * uz[i], L[i] * ux[i]
            kex, kez = kxx * ex + kxz * ez, kxz * ex + kzz * ez
            wx, wz = -L[i] * w2[i] * ux[i], -L[i] * w2[i] * uz[i]
            D = ex * kex + ez * kez + (inertia[i] + m[i] * r[i] * r[i])
            Ux, Uz = kex - m[i] * r[i] * uz[i], kez + m[i] * r[i] * ux[i]
            bias = kex * wx + kez * wz + ex * kx + ez * kz
            dtau = T[b, i] - T[b, i + 1] if i + 1 < n else T[b, i]
            c = (dtau - bias) / D
            gx, gz = Ux / D, Uz / D
            cs[i], gxs[i], gzs[i] = c, gx, gz
            kx += kxx * wx + kxz * wz + Ux * c - m[i] * r[i] * w2[i] * ux[i]
            kz += kxz * wx + kzz * wz + Uz * c - m[i] * r[i] * w2[i] * uz[i]
            kxx += m[i] - Ux * gx
            kxz -= Ux * gz
            kzz += m[i] - Uz * gz
            lx, lz = L[i] * ux[i], L[i] * uz[i]
            second += 2.0 * (lx * hx + lz * hz) + m_out * L[i] * L[i] + m[i] * r[i] * r[i]
            hx += m_out * lx + m[i] * r[i] * ux[i]
            hz += m_out * lz + m[i] * r[i] * uz[i]
            m_out += m[i]
            i_out += inertia[i]
            diag[b, i] = second + i_out
        ax, az, alpha_prev = 0.0, g, 0.0                     # a_1 = +g ẑ
        for i in range(n):                                   # outward
            alpha = cs[i] - gxs[i] * ax - gzs[i] * az
            out[b, i] = alpha - alpha_prev
            ax -= L[i] * (alpha * uz[i] + w2[i] * ux[i])
            az += L[i] * (alpha * ux[i] - w2[i] * uz[i])
            alpha_prev = alpha


@numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def _aba_parallel(links: Any, g: float, Q: Any, V: Any, T: Any, out: Any, diag: Any,
                  slices: int) -> None:
    """:func:`aba_rows` on ``slices`` contiguous slices of the rows, shared by numba's threads."""
    B = Q.shape[0]
    for k in numba.prange(slices):
        s, e = k * B // slices, (k + 1) * B // slices
        aba_rows(links, g, Q[s:e], V[s:e], T[s:e], out[s:e], diag[s:e])


def max_threads() -> int:
    """The most threads a kernel can use in this process (numba's ``NUMBA_NUM_THREADS``)."""
    return int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]


def aba_threads(links: Any, g: float, Q: Any, V: Any, T: Any, out: Any, diag: Any,
                threads: int) -> None:
    """:func:`aba_rows` split over ``threads`` threads (capped at :func:`max_threads` and B).

    One thread (or one row) runs on the calling thread and never starts numba's thread pool.
    Otherwise numba's thread count, which is local to the calling thread, is set for this call
    and restored before it returns.
    """
    k = max(1, min(int(threads), max_threads(), Q.shape[0]))
    if k == 1:
        aba_rows(links, g, Q, V, T, out, diag)
        return
    before = numba.get_num_threads()
    numba.set_num_threads(k)
    try:
        _aba_parallel(links, g, Q, V, T, out, diag, k)
    finally:
        numba.set_num_threads(before)
