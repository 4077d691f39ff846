"""Report rows: :func:`compare`, :func:`error_row`, the pass rule :func:`within`, the κ split.

:func:`solve_rows` is for quantities found through a solve with M (``ddq``, ``FD(ID)``).

A solve with M loses up to about :data:`ROUNDING_PER_KAPPA` · κ(M) relative accuracy in any
algorithm, the reference's too. Widening the tolerance of every state by the worst κ would let an
engine that is wrong everywhere pass on a robot with one nearly massless link (a forward dynamics
returning zeros has relative error 1). Instead the states are split:

* well-conditioned states (κ ≤ :data:`KAPPA_ILL`) are judged with the row's normal tolerance;
* ill-conditioned ones (κ > :data:`KAPPA_ILL`) get a row of their own, ``"ddq (ill-conditioned)"``,
  that names their count and largest κ and is judged with the κ-scaled tolerance
  ``min(max(tol, ROUNDING_PER_KAPPA · κ_max), ILL_TOLERANCE_CAP)``.

Whatever the tolerance, a relative error of 1 or more never passes (:func:`within`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .report import Row

__all__ = ["compare", "error_row", "within", "solve_rows", "KAPPA_ILL", "ROUNDING_PER_KAPPA",
           "ILL_TOLERANCE_CAP", "ILL_SUFFIX", "ill_tolerance", "all_ill_warning"]

FloatArray = NDArray[np.float64]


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


KAPPA_ILL = 1e8
"""κ(M) above which a state is ill-conditioned. At κ = 1e8, κ·eps ≈ 2e-8 reaches the normal
``ddq`` / ``FD(ID)`` tolerance 1e-8; below it exact engines agree far inside that tolerance (their
observed error is ~1e-16·κ: 1e-11 on talos_legs at κ ≈ 1e5, 2e-14 on a 3-link arm at κ ≈ 1e11)."""

ROUNDING_PER_KAPPA = 1e-14
"""Relative accuracy a solve with M may lose per unit of κ(M) (≈ 45 eps, a backward-stable
Cholesky solve's bound with room for a chain of tens of links)."""

ILL_TOLERANCE_CAP = 1e-3
"""Largest tolerance an ill-conditioned row is held to: an engine whose accelerations are wrong
by more than 0.1 % of their size is wrong at any conditioning (a forward dynamics returning zeros
has relative error 1)."""

ILL_SUFFIX = " (ill-conditioned)"
"""Appended to the quantity of the row of ill-conditioned states (``"ddq (ill-conditioned)"``)."""

def ill_tolerance(tol: float, kappa_max: float) -> float:
    """The tolerance of the ill-conditioned states: ``tol`` raised to 1e-14·κ, capped below 1."""
    return float(min(max(tol, ROUNDING_PER_KAPPA * kappa_max), ILL_TOLERANCE_CAP))


def solve_rows(quantity: str, detail: str, unit: str, e: Any, r: Any, tol: float,
               states: dict[str, FloatArray], kappa: FloatArray, *, kind: str = "reference",
               floor: float = 0.0) -> list[Row]:
    """One row for the well-conditioned states and one for the ill-conditioned ones.

    Args:
        quantity: the row name (``"ddq"``, ``"FD(ID)"``).
        detail: what was compared, in words.
        unit: unit of the errors.
        e: engine values, shape (B, n).
        r: reference values, shape (B, n).
        tol: the row's normal relative tolerance (< 1).
        states: the sampled states by name, each (B, n).
        kappa: κ(M) of the reference's M per state, shape (B,).
        kind: the rows' kind (``"reference"`` or ``"structure"``).
        floor: lower bound of the relative error's scale (see :func:`~.rows.compare`).

    Returns:
        The well-conditioned row (absent when every state is ill-conditioned), then the
        ill-conditioned row (absent when none is); each row's ``kappa`` is the largest κ of its
        states and ``worst`` indexes all sampled states.
    """
    e, r = np.asarray(e), np.asarray(r)
    kappa = np.where(np.isfinite(kappa), kappa, np.inf)
    ill = kappa > KAPPA_ILL
    rows = []
    for mask, suffix in ((~ill, ""), (ill, ILL_SUFFIX)):
        index = np.flatnonzero(mask)
        if not index.size:
            continue
        k_max = float(np.max(kappa[index]))
        row_tol = tol if not suffix else ill_tolerance(tol, k_max)
        row = compare(quantity + suffix, detail, unit, e[index], r[index], row_tol,
                      {k: v[index] for k, v in states.items()}, kind=kind, floor=floor)
        row.worst = int(index[row.worst]) if row.worst is not None else None
        row.kappa = k_max
        if suffix:
            row.detail = f"{detail}, states with κ(M) > {KAPPA_ILL:.0e}"
            row.diagnosis.append(
                f"{index.size} of {len(kappa)} states have κ(M) > {KAPPA_ILL:.0e} (up to "
                f"{k_max:.3g}): judged apart with tolerance {row_tol:.1e} = "
                f"max({tol:.0e}, {ROUNDING_PER_KAPPA:.0e}·κ) capped at {ILL_TOLERANCE_CAP:.0e}")
        rows.append(row)
    return rows


def all_ill_warning(kappa: FloatArray) -> str | None:
    """The report's warning when every sampled state is ill-conditioned, else ``None``."""
    kappa = np.where(np.isfinite(kappa), kappa, np.inf)
    if not kappa.size or not np.all(kappa > KAPPA_ILL):
        return None
    return (f"EVERY sampled state is ill-conditioned: κ(M) > {KAPPA_ILL:.0e} (from "
            f"{float(np.min(kappa)):.3g} to {float(np.max(kappa)):.3g}). Accelerations (ddq, "
            "FD(ID)) are judged only with the κ-scaled tolerance, so they say little; the mass "
            "matrix is nearly singular (a link with almost no mass or inertia?)")
