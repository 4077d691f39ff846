"""Batching helpers shared by the engines: state validation, reshaping, batched SPD solves.

Shapes: a single state is ``(n,)``; a batch is ``(..., n)`` and results keep the leading axes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, cast, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInput
from .base import FloatArray

__all__ = ["as_states", "restore", "solve_spd", "in_blocks", "thread_count"]


_NAMES = ("q", "dq", "ddq")


@overload
def as_states(n: int, q: ArrayLike, /, *,
              names: Sequence[str] = ...) -> tuple[tuple[int, ...], FloatArray]: ...
@overload
def as_states(n: int, q: ArrayLike, dq: ArrayLike, /, *,
              names: Sequence[str] = ...) -> tuple[tuple[int, ...], FloatArray, FloatArray]: ...
@overload
def as_states(n: int, q: ArrayLike, dq: ArrayLike, x: ArrayLike, /, *,
              names: Sequence[str] = ...
              ) -> tuple[tuple[int, ...], FloatArray, FloatArray, FloatArray]: ...
@overload
def as_states(n: int, *arrays: ArrayLike, names: Sequence[str] = ...) -> tuple[Any, ...]: ...
def as_states(n: int, *arrays: ArrayLike, names: Sequence[str] = _NAMES) -> tuple[Any, ...]:
    """Validate state arrays of last dimension ``n`` and flatten them to ``(B, n)``.

    Args:
        n: expected last dimension.
        *arrays: array-likes of shape ``(n,)`` or ``(..., n)``; they must share their batch shape.
        names: the argument names, for messages.

    Returns:
        ``(batch_shape, flat_arrays...)``, each flat array of shape ``(B, n)``, float64, C order.

    Raises:
        InvalidInput: wrong last dimension, mismatched batch shapes, or non-numeric values.
    """
    out: list[FloatArray] = []
    shape: tuple[int, ...] | None = None
    for i, value in enumerate(arrays):  # names may outnumber the arrays
        name = names[i]
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInput(f"{name} must be numeric, got {type(value).__name__}") from None
        if arr.ndim == 0 or arr.shape[-1] != n:
            raise InvalidInput(f"{name} must have shape (..., {n}) for this {n}-DOF model, "
                               f"got {arr.shape}")
        if shape is None:
            shape = arr.shape[:-1]
        elif arr.shape[:-1] != shape:
            raise InvalidInput(f"{name} has batch shape {arr.shape[:-1]} but {names[0]} has "
                               f"{shape}; give states with the same leading shape")
        # explicit batch size: reshape(-1, 0) is ambiguous for a model without joints (n = 0)
        out.append(np.ascontiguousarray(arr.reshape(arr.size // n if n else
                                                    math.prod(arr.shape[:-1]), n)))
    return (shape, *out)


@overload
def thread_count(threads: int, *, allow_none: bool = ...) -> int: ...
@overload
def thread_count(threads: None, *, allow_none: bool = ...) -> None: ...
def thread_count(threads: int | None, *, allow_none: bool = False) -> int | None:
    """An engine's ``threads`` setting, checked: an int >= 1 (or ``None`` where allowed).

    Raises:
        InvalidInput: anything else (a bool, a float, 0, a negative number), naming the choices.
    """
    if threads is None and allow_none:
        return None
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        choices = "None or an int >= 1" if allow_none else "an int >= 1"
        raise InvalidInput(f"threads must be {choices}, got {threads!r}")
    return int(threads)


def restore(batch_shape: tuple[int, ...], flat: NDArray[Any]) -> FloatArray:
    """Reshape a ``(B, ...)`` result back to ``batch_shape + (...)``."""
    return flat.reshape(batch_shape + flat.shape[1:])


def in_blocks(fn: Callable[..., FloatArray], *arrays: FloatArray | None,
              size: int) -> FloatArray:
    """``fn(*arrays)`` over blocks of ``size`` rows, into one output.

    ``None`` arrays are passed as is. The output is preallocated from the first block's shape
    and each block written into it (no list of blocks, no concatenated copy).
    """
    B = len(cast(FloatArray, arrays[0]))
    if B <= size:
        return fn(*arrays)
    out = None
    for s in range(0, B, size):
        part = fn(*(None if a is None else a[s:s + size] for a in arrays))
        out = np.empty((B, *part.shape[1:])) if out is None else out
        out[s:s + size] = part
    return cast(FloatArray, out)


_SMALL_BATCH = 32  # below this, LAPACK's per-matrix solve beats the Python loop over columns
_MAX_BATCHED_N = 12  # above this, LAPACK's O(n³) kernels beat n² elementwise passes


def solve_spd(M: FloatArray, b: FloatArray) -> FloatArray:
    """Solve ``M x = b`` for a batch of symmetric positive-definite matrices.

    For many small systems: a Cholesky factorization ``M = L Lᵀ`` and two triangular solves
    written over the batch axis (loops over the n columns, each step vectorized over the B
    states, entries laid out contiguously in B), 2–4× faster than ``np.linalg.solve`` on stacks
    of small matrices. Otherwise, and for any state whose M is not numerically positive
    definite, ``np.linalg.solve`` (which raises ``LinAlgError`` for a singular M).

    Args:
        M: shape (B, n, n), symmetric (the Cholesky path reads the lower triangle).
        b: shape (B, n).

    Returns:
        x, shape (B, n).
    """
    B, n = b.shape
    if B < _SMALL_BATCH or n == 1 or n > _MAX_BATCHED_N:
        return cast(FloatArray, np.linalg.solve(M, b[..., None])[..., 0])
    with np.errstate(invalid="ignore", divide="ignore"):  # non-SPD states: re-solved below
        y = _cholesky_solve(M, b)
    x = y.T
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():
        x = np.array(x)
        x[bad] = np.linalg.solve(M[bad], b[bad][..., None])[..., 0]
    return x


def _cholesky_solve(M: FloatArray, b: FloatArray) -> FloatArray:
    """Cholesky solve over the batch axis; returns x transposed, shape (n, B)."""
    n = b.shape[1]
    A = np.ascontiguousarray(M.transpose(1, 2, 0))       # (n, n, B), overwritten by L
    y = np.ascontiguousarray(b.T)                         # (n, B), overwritten by y, then x
    for j in range(n):                                    # right-looking Cholesky, L y = b
        d = np.sqrt(A[j, j])
        A[j, j] = d
        col = A[j + 1:, j]
        col /= d
        y[j] /= d
        if j + 1 < n:
            y[j + 1:] -= col * y[j]
            for i in range(j + 1, n):                     # lower triangle of the trailing block
                A[i, j + 1:i + 1] -= col[i - j - 1] * col[:i - j]
    for j in range(n - 1, -1, -1):                        # Lᵀ x = y
        if j + 1 < n:
            y[j] -= np.einsum("kb,kb->b", A[j + 1:, j], y[j + 1:])
        y[j] /= A[j, j]
    return y
