"""Building report rows: :func:`compare`, :func:`error_row` and the pass rule :func:`within`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .report import Row

__all__ = ["compare", "error_row", "within"]


def within(rel: float, tol: float) -> bool:
    """The pass rule of every row: ``rel <= tol`` and ``rel < 1``.

    A relative error of 1 or more (e.g. an engine returning zeros) never passes, whatever the
    tolerance; NaN never passes.
    """
    return bool(rel <= tol and rel < 1.0)


def compare(quantity: str, detail: str, unit: str, e: Any, r: Any, tol: float,
            states: dict[str, Any], *, kind: str = "reference", floor: float = 0.0) -> Row:
    """A row comparing engine values ``e`` with reference values ``r`` over the states.

    The error is absolute per state (max over entries) and relative to ``max |r|`` over all
    states (at least ``floor``, the size of the whole the quantity belongs to).
    """
    err = np.abs(e - r).reshape(len(e), -1).max(axis=1)
    if not np.all(np.isfinite(e)):
        err = np.where(np.isfinite(e).reshape(len(e), -1).all(axis=1), err, np.inf)
    scale = max(float(np.max(np.abs(r))) if r.size else 0.0, floor)
    worst = int(np.argmax(err))
    max_abs = float(err[worst])
    max_rel = max_abs / scale if scale > 0 else (0.0 if max_abs == 0 else math.inf)
    return Row(quantity=quantity, kind=kind, max_abs=max_abs, max_rel=max_rel, tolerance=tol,
               passed=within(max_rel, tol), unit=unit, worst=worst,
               worst_state={k: v[worst].tolist() for k, v in states.items()}, detail=detail)


def error_row(quantity: str, detail: str, message: str, tol: float,
              kind: str = "reference") -> Row:
    """A failed row for a method that raised or returned something unusable (always required)."""
    return Row(quantity=quantity, kind=kind, max_abs=math.nan, max_rel=math.nan, tolerance=tol,
               passed=False, detail=detail, diagnosis=[message], error=True)
