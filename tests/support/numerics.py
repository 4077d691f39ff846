"""Tolerances, relative error and random states shared by the numerical tests.

Tolerances (relative to the largest magnitude of the quantity compared):
- ``EXACT = 1e-10`` for closed-form/recursive engines against Pinocchio: both are exact
  algorithms, so they differ only by rounding (measured ~1e-15; 1e-10 is the issue's bound).
- finite-difference checks use central differences with step 1e-6: truncation O(h²) ~ 1e-12,
  rounding O(eps/h) ~ 1e-10, hence ``FD_TOL = 1e-7``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["EXACT", "FD_TOL", "rel_err", "states"]

EXACT = 1e-10
FD_TOL = 1e-7


def rel_err(actual, expected, floor: float = 0.0) -> float:
    """max |actual − expected| / max(max |expected|, floor).

    ``floor`` is the size of the quantity the compared one is part of, for quantities that can
    vanish identically (C·dq of an arm whose last COM sits on its joint, g without gravity).
    """
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = max(float(np.max(np.abs(expected))), floor)
    return float(np.max(np.abs(actual - expected)) / (scale if scale > 0 else 1.0))


def states(rng: np.random.Generator, n: int, batch: int = 16):
    """Random (q, dq, ddq) batches: q ~ U(−π, π), dq ~ U(−2, 2), ddq ~ U(−5, 5)."""
    return (rng.uniform(-np.pi, np.pi, (batch, n)), rng.uniform(-2, 2, (batch, n)),
            rng.uniform(-5, 5, (batch, n)))
