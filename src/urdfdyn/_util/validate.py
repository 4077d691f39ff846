"""Validation of per-joint vectors given by users (library arguments and CLI values)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInput

__all__ = ["joint_vector"]


def joint_vector(value: Any, n: int, what: str, *, scalar: bool = True, nonnegative: bool = False,
                 allow_inf: bool = False) -> NDArray[np.float64]:
    """``value`` as a float vector of shape (n,), one entry per joint.

    Args:
        value: a number (broadcast to every joint when ``scalar``) or n numbers.
        n: number of joints.
        what: the argument's name, for messages (``"q0"``, ``"--kp"``).
        scalar: accept one number for every joint.
        nonnegative: refuse negative entries.
        allow_inf: accept ``±inf`` (e.g. "no torque limit"); NaN is always refused.

    Returns:
        A new array of shape (n,).

    Raises:
        InvalidInput: not numbers, the wrong count, NaN (or inf), or a negative entry.
    """
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be {'a number or ' if scalar else ''}{n} numbers "
                           f"(one per joint), got {value!r}") from None
    if arr.ndim == 0 and scalar:
        arr = np.full(n, float(arr))
    elif arr.shape != (n,):
        raise InvalidInput(f"{what} must have {n} entries (one per joint) for this {n}-DOF "
                           f"model, got shape {arr.shape}")
    if np.isnan(arr).any() or (not allow_inf and not np.isfinite(arr).all()):
        raise InvalidInput(f"{what} must be finite, got {arr.tolist()}")
    if nonnegative and (arr < 0).any():
        raise InvalidInput(f"{what} must be >= 0, got {arr.tolist()}")
    return arr
