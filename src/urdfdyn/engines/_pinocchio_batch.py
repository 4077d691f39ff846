"""PinocchioDynamics' batched calls: rows into preallocated outputs, and the ``InParallel`` calls.

Three helpers of :class:`~urdfdyn.engines.pinocchio.PinocchioDynamics` for (B, ·) rows of states:
:func:`each_row` (one Python-level call per state, e.g. ``computeCoriolisMatrix``),
:func:`mass_rows` (``pin.crba`` straight into the output) and :func:`in_parallel`
(``rneaInParallel`` / ``abaInParallel`` in blocks).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np

from .base import FloatArray

__all__ = ["PARALLEL_BLOCK", "each_row", "mass_rows", "in_parallel"]

PARALLEL_BLOCK = 8192
"""States per call of ``rnea/abaInParallel`` (their (nq, B) inputs are copied to Fortran order)."""


def each_row(fn: Callable[..., Any], *arrays: FloatArray) -> FloatArray:
    """Apply ``fn(*row)`` to every row of the ``(B, k)`` arrays, into one preallocated array.

    Each result is copied straight into its row of the output (no list of B results, no second
    stack of them): peak memory is the output plus one result.
    """
    B = len(arrays[0])
    if not B:
        return np.array([])
    rows = zip(*arrays, strict=True)
    first = np.asarray(fn(*next(rows)), dtype=float)
    out = np.empty((B, *first.shape))
    out[0] = first
    for i, row in enumerate(rows, start=1):
        out[i] = fn(*row)
    return out


def mass_rows(pin: Any, model: Any, data: Any, Q: FloatArray, n: int) -> FloatArray:
    """M of (B, nq) configurations, (B, n, n) [kg·m²]: ``pin.crba`` straight into the output.

    One call per state, written into the preallocated output (no (B, n, n) temporary).
    Pinocchio ≥ 3 returns both triangles from Python; an older one fills the upper triangle
    only: when the first or last state's M is not exactly symmetric, the upper triangle is
    mirrored in place, a few states at a time.
    """
    B = len(Q)
    out = np.empty((B, n, n))
    crba = pin.crba
    for i, x in enumerate(Q):
        out[i] = crba(model, data, x)
    if B and not (np.array_equal(out[0], out[0].T) and np.array_equal(out[-1], out[-1].T)):
        lower = np.tril_indices(n, -1)
        for start in range(0, B, 64):
            block = out[start:start + 64]
            block[:, lower[0], lower[1]] = block[:, lower[1], lower[0]]
    return out


def in_parallel(fn: Callable[..., Any], threads: int, pool: Any, Q: FloatArray, V: FloatArray,
                X: FloatArray, n: int) -> FloatArray:
    """``fn(threads, pool, ...)`` (``rneaInParallel`` / ``abaInParallel``) on (B, ·) rows.

    Args:
        fn: the Pinocchio function.
        threads: its thread count.
        pool: the ``ModelPool`` of the model ``Q`` belongs to.
        Q: configurations (B, nq) of that model (joint angles for a twin model).
        V: joint velocities (B, nv).
        X: accelerations or torques (B, nv).
        n: nv.

    Returns:
        (B, nv). Computed in blocks of :data:`PARALLEL_BLOCK` states, so the (·, B) Fortran
        copies Pinocchio takes stay a few MiB whatever the batch (a C-contiguous (B, k) array's
        transpose is already Fortran-ordered: no copy).
    """
    B = len(Q)
    if B <= PARALLEL_BLOCK:
        out = np.empty((n, B), order="F")
        fn(threads, pool, np.asfortranarray(Q.T), np.asfortranarray(V.T),
           np.asfortranarray(X.T), out)
        return cast(FloatArray, out.T)
    result = np.empty((B, n))
    for s in range(0, B, PARALLEL_BLOCK):
        e = min(s + PARALLEL_BLOCK, B)
        out = np.empty((n, e - s), order="F")
        fn(threads, pool, np.asfortranarray(Q[s:e].T), np.asfortranarray(V[s:e].T),
           np.asfortranarray(X[s:e].T), out)
        result[s:e] = out.T
    return result
