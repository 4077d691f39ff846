r"""Jitted (numba) batched articulated-body forward dynamics of a planar chain, on k threads.

The kernel behind ``NewtonEulerDynamics(arm, threads=k)``: the recursion of
:mod:`~urdfdyn.engines._planar_aba` (same formulas, same order of operations) written as a scalar
loop over the states and compiled, so a batch costs what its arithmetic costs (about 0.15 µs per
state of a 6-link arm, against ~0.7 µs for the numpy recursion and ~1.4 µs for Pinocchio's
``abaInParallel``). With ``threads > 1`` the batch is cut into that many contiguous slices, run
by :class:`RowThreads` on the engine's own Python threads (the kernel releases the GIL), not by
numba's OpenMP-based ``prange``, which is not fork-safe and changes numba's thread setting.

The numpy recursion stays the reference: ``tests/test_batch_threads.py`` compares both on random
arms. This module imports numba at its top; the engine imports it at its first batched call with
``threads`` set (:func:`kernels`).

Arguments: ``links`` (4, n) masses m [kg], lengths L [m], joint-to-COM distances r [m], COM
inertias I [kg·m²]; ``g`` gravity along −z [m/s²]; ``Q`` [rad], ``V`` [rad/s], ``T`` [N·m] of
shape (B, n), C-contiguous float64; ``out`` (q̈ [rad/s²]) and ``diag`` (diag M(q) [kg·m²]) of
shape (B, n), filled.
"""

from __future__ import annotations

import math
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np

__all__ = ["aba_rows", "RowThreads", "max_threads"]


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


class RowThreads:
    """Runs a ``nogil`` kernel on k contiguous slices of a batch's rows, on k threads.

    k − 1 slices go to this object's own ``ThreadPoolExecutor`` (started on first use, grown when
    a larger k is asked), the last runs on the calling thread; the kernel releases the GIL, so
    the slices run in parallel. No OpenMP and no numba thread pool: a process forked after a
    call starts its own threads at its first call (the executor is tied to the process id), and
    several Python threads may call at once. Pickles as a fresh, idle instance.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._executor: ThreadPoolExecutor | None = None
        self._size = 0
        self._pid = 0

    def __reduce__(self) -> tuple[type[RowThreads], tuple[()]]:
        return RowThreads, ()

    def _pool(self, workers: int) -> ThreadPoolExecutor:
        with self._lock:
            if self._executor is None or self._pid != os.getpid() or self._size < workers:
                old = self._executor if self._pid == os.getpid() else None
                self._executor = ThreadPoolExecutor(workers, thread_name_prefix="urdfdyn-rows")
                self._size, self._pid = workers, os.getpid()
                if old is not None:
                    old.shutdown(wait=False)
            return self._executor

    def run(self, kernel: Any, threads: int, consts: tuple[Any, ...],
            rows: tuple[Any, ...]) -> None:
        """``kernel(*consts, *(r[s:e] for r in rows))`` over ``threads`` slices of the rows.

        Args:
            kernel: a jitted ``nogil`` function writing its outputs in place.
            threads: the number of slices (capped at :func:`max_threads` and the row count).
            consts: the leading arguments, shared.
            rows: arrays with the states as first axis (inputs and outputs), sliced alike.
        """
        B = rows[0].shape[0]
        k = max(1, min(int(threads), max_threads(), B))
        if k == 1:
            kernel(*consts, *rows)
            return
        bounds = [(i * B // k, (i + 1) * B // k) for i in range(k)]
        pool = self._pool(k - 1)
        futures = [pool.submit(kernel, *consts, *(r[s:e] for r in rows))
                   for s, e in bounds[1:]]
        s, e = bounds[0]
        kernel(*consts, *(r[s:e] for r in rows))
        for future in futures:
            future.result()


def max_threads() -> int:
    """The most threads a batch uses: the machine's CPU count."""
    return os.cpu_count() or 1
