"""Which calls take an engine's single-state fast path: one float64 vector per argument.

The public methods accept array-likes of shape ``(n,)`` or ``(..., n)``. A call whose arguments
are native float64 ndarrays with one dimension (a control loop's call) may skip the general
path's validation and reshaping; anything else (lists, other dtypes, batches) takes the general
path, which validates and gives the same errors as before. The length is checked by the fast
path itself (a kernel's own argument check, or an explicit one): a vector of another length
goes to the general path too.

These tests are a few attribute reads (tens of nanoseconds): ``a.shape == (n,)`` alone would
cost more than the rest (it builds a tuple).
"""

from __future__ import annotations

import numpy as np

__all__ = ["F64", "vector", "vectors"]

F64 = np.dtype(np.float64)
"""The native float64 dtype; ``a.dtype is F64`` is the cheapest exact test (a byte-swapped
float64 array has another dtype object and takes the general path)."""

_ND = np.ndarray


def vector(a: object) -> bool:
    """Whether ``a`` is a native float64 ndarray with one dimension."""
    return type(a) is _ND and a.ndim == 1 and a.dtype is F64


def vectors(a: object, b: object, c: object) -> bool:
    """Whether ``a``, ``b`` and ``c`` are native float64 ndarrays with one dimension each."""
    return (type(a) is type(b) is type(c) is _ND
            and a.ndim == b.ndim == c.ndim == 1
            and a.dtype is b.dtype is c.dtype is F64)
