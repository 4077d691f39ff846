"""Naming what is wrong in a user's derivative matrix: :func:`matrix_findings`, :func:`parts`.

A failed derivative row gets, in order:

* a whole-matrix pattern when there is one: *transposed* (the user's [i, j] is the reference's
  [j, i]), a sign flip or a constant factor of the whole matrix;
* the wrong entries, worst first, each named by joint, ``∂τ[elbow]/∂q[shoulder]``, with the
  pattern of :func:`~urdfdyn.check.diagnosis.pattern` (sign flipped, scaled, missing, none);
  entries that share one pattern are said once;
* for ``∂τ/∂q`` (:func:`parts`): which of its three parts is wrong, by probing at dq = 0 and
  ddq = 0: ``∂g/∂q`` = ∂τ/∂q(q, 0, 0), ``∂(M ddq)/∂q`` and ``∂(C dq)/∂q``;
* for ``∂ddq/∂q``: whether it equals −M⁻¹ ∂τ/∂q at ddq = 0 (the ∂M/∂q·ddq term left out);
* :func:`confusion`: a well-known matrix in the wrong place (C(q, dq) given as ∂τ/∂dq, M given
  as M⁻¹ or the other way round).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..engines.base import FloatArray
from .diagnosis import PATTERN_TOL, pattern

__all__ = ["entry_labels", "matrix_findings", "parts", "missing_acceleration_term", "confusion",
           "MAX_ENTRIES"]

MAX_ENTRIES = 8
"""At most this many wrong entries are listed per row (then a count of the others)."""


def entry_labels(row: str, output: str, variable: str, names: Sequence[str],
                 shape: tuple[int, int]) -> tuple[list[str], list[str]]:
    """Labels of a matrix's rows and columns: ``τ[elbow]`` and ``q[shoulder]``.

    For ``A`` the rows are ẋ = (dq, ddq) and the columns x = (q, dq); for ``B`` the rows are
    ẋ and the columns τ.
    """
    n = len(names)
    if row in ("A", "B"):
        outs = [f"dq[{x}]" for x in names] + [f"ddq[{x}]" for x in names]
        ins = ([f"q[{x}]" for x in names] + [f"dq[{x}]" for x in names] if row == "A"
               else [f"τ[{x}]" for x in names])
        return outs[:shape[0]], ins[:shape[1]]
    return [f"{output}[{x}]" for x in names][:n], [f"{variable}[{x}]" for x in names][:n]


def _close(e: FloatArray, r: FloatArray, scale: float) -> bool:
    return bool(np.max(np.abs(e - r)) <= PATTERN_TOL * scale) if e.size else True


def _whole(e: FloatArray, r: FloatArray, scale: float) -> str | None:
    """A pattern of the whole (B, k, l) matrix, or ``None``."""
    if e.shape[1] == e.shape[2] and _close(e, np.swapaxes(r, 1, 2), scale) and \
            not _close(r, np.swapaxes(r, 1, 2), scale):
        return ("the whole matrix is transposed: your [i, j] is the reference's [j, i] (row i "
                "is the differentiated output, column j the variable)")
    if float(np.max(np.abs(e))) <= PATTERN_TOL * scale:
        return "the whole matrix is missing (yours is ~0 where the reference is not)"
    if _close(e, -r, scale):
        return "the whole matrix has its sign flipped (yours = −reference)"
    k = float(np.vdot(e, r) / max(float(np.vdot(r, r)), 1e-300))
    if abs(k - 1.0) > PATTERN_TOL and _close(e, k * r, scale):
        return f"the whole matrix is scaled by a constant factor {k:.6g}"
    return None


def matrix_findings(e: FloatArray, r: FloatArray, tol: float, outs: Sequence[str],
                    ins: Sequence[str], floor: float = 0.0) -> list[str]:
    """Findings for a failed (B, k, l) derivative: a whole-matrix pattern, then wrong entries.

    Args:
        e: the user's values.
        r: the reference's.
        tol: the row's relative tolerance (an entry is wrong when its error exceeds
            ``tol · max |r|``, the whole matrix's scale).
        outs: the row labels (:func:`entry_labels`).
        ins: the column labels.
        floor: lower bound of the scale (the row's, see
            :func:`~urdfdyn.check.derivatives.check_derivatives`).
    """
    if not np.all(np.isfinite(e)):
        return [f"non-finite values (NaN or inf) in {int(np.sum(~np.isfinite(e)))} entries"]
    scale = max(float(np.max(np.abs(r))) if r.size else 0.0, floor, 1e-300)
    lines = []
    whole = _whole(e, r, scale)
    if whole:
        lines.append(whole)
    err = np.max(np.abs(e - r), axis=0)
    wrong = [(float(err[i, j]), i, j) for i in range(err.shape[0]) for j in range(err.shape[1])
             if err[i, j] > tol * scale]
    wrong.sort(reverse=True)
    found = [(f"∂{outs[i]}/∂{ins[j]}", pattern(e[:, i, j], r[:, i, j], tol) or "agrees")
             for _, i, j in wrong]
    kinds = {kind for _, kind in found}
    if whole is None and len(found) > 1 and len(kinds) == 1:
        who = ("every entry" if len(found) == err.size
               else f"{len(found)} entries ({', '.join(x for x, _ in found[:4])}"
                    f"{', ...' if len(found) > 4 else ''})")
        lines.append(f"{who}: {kinds.pop()}")
    elif whole is None:
        lines += [f"{label}: {kind}" for label, kind in found[:MAX_ENTRIES]]
        if len(found) > MAX_ENTRIES:
            lines.append(f"... and {len(found) - MAX_ENTRIES} more wrong entries")
    if found:
        lines.append(f"{len(found)} of {err.size} entries wrong; the worst is {found[0][0]} "
                     f"(max error {wrong[0][0]:.3g})")
    return lines


def parts(user: Callable[..., FloatArray], reference: Callable[..., FloatArray],
          q: FloatArray, dq: FloatArray, ddq: FloatArray, tol: float, outs: Sequence[str],
          ins: Sequence[str], floor: float = 0.0) -> list[str]:
    """Which part of ``∂τ/∂q`` is wrong: probes at dq = 0 and ddq = 0.

    ``∂τ/∂q(q, 0, 0) = ∂g/∂q``; ``∂τ/∂q(q, 0, ddq) − ∂g/∂q = ∂(M ddq)/∂q``;
    ``∂τ/∂q(q, dq, 0) − ∂g/∂q = ∂(C dq)/∂q``. Each part is judged against the whole
    derivative's scale.

    Args:
        user: the user's ``∂τ/∂q`` on (B, n) states.
        reference: the reference's.
        q: the sampled joint angles [rad] (B, n).
        dq: the sampled joint rates [rad/s] (B, n).
        ddq: the sampled joint accelerations [rad/s²] (B, n).
        tol: the row's relative tolerance.
        outs: the row labels (:func:`entry_labels`).
        ins: the column labels.
        floor: lower bound of the scale (the row's).
    """
    zero = np.zeros_like(q)
    found = [user(*args) for args in ((q, zero, zero), (q, zero, ddq), (q, dq, zero))]
    refs = [reference(*args) for args in ((q, zero, zero), (q, zero, ddq), (q, dq, zero))]
    scale = max(float(np.max(np.abs(reference(q, dq, ddq)))), floor, 1e-300)
    labelled = [("gravity part ∂g/∂q = ∂τ/∂q(q, 0, 0)", found[0], refs[0]),
                ("inertial part ∂(M·ddq)/∂q = ∂τ/∂q(q, 0, ddq) − ∂g/∂q",
                 found[1] - found[0], refs[1] - refs[0]),
                ("velocity part ∂(C·dq)/∂q = ∂τ/∂q(q, dq, 0) − ∂g/∂q",
                 found[2] - found[0], refs[2] - refs[0])]
    lines = []
    for label, e, r in labelled:
        if np.max(np.abs(e - r)) <= tol * scale:
            lines.append(f"{label}: agrees")
            continue
        lines.append(f"{label}: WRONG")
        lines += [f"    {x.replace('the whole matrix', 'this whole part')}"
                  for x in matrix_findings(e, r, tol, outs, ins, max(scale, floor))]
    return lines


def missing_acceleration_term(e: FloatArray, dtau_dq_at_rest: FloatArray, M: FloatArray,
                              tol: float) -> str | None:
    """For ``∂ddq/∂q``: the finding when it equals −M⁻¹ ∂τ/∂q(q, dq, 0), else ``None``.

    Args:
        e: the user's ∂ddq/∂q (B, n, n).
        dtau_dq_at_rest: the reference's ∂τ/∂q at (q, dq, ddq = 0), (B, n, n).
        M: the reference's M (B, n, n).
        tol: the row's tolerance.
    """
    without = -np.linalg.solve(M, dtau_dq_at_rest)
    scale = max(float(np.max(np.abs(without))), 1e-300)
    if float(np.max(np.abs(e - without))) <= max(tol, PATTERN_TOL) * scale:
        return ("equals −M⁻¹·∂τ/∂q evaluated at ddq = 0: the ∂M/∂q·ddq term is missing "
                "(∂ddq/∂q = −M⁻¹·(∂M/∂q·ddq + ∂(C·dq)/∂q + ∂g/∂q) at ddq = FD(q, dq, τ))")
    return None


def confusion(e: FloatArray, candidates: Sequence[tuple[str, FloatArray]]) -> str | None:
    """The finding when ``e`` equals a well-known other matrix (C for ∂τ/∂dq, M for M⁻¹).

    Args:
        e: the user's matrix (B, k, l).
        candidates: ``(finding, matrix)`` pairs, matrices of e's shape; the first whose matrix
            equals ``e`` to :data:`~urdfdyn.check.diagnosis.PATTERN_TOL` (relative) wins.

    Returns:
        That finding, or ``None``.
    """
    for finding, matrix in candidates:
        scale = max(float(np.max(np.abs(matrix))) if matrix.size else 0.0, 1e-300)
        if _close(e, matrix, scale):
            return finding
    return None
