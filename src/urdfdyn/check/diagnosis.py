"""Recognising common mistakes in a failed comparison.

:func:`probe_parts`, :func:`matrix_diagnosis` and :func:`angle_hints` add findings to the failed
rows of a cross-check (probing with dq = 0, ddq = 0; per matrix entry; per zeroed joint angle).

:func:`describe` compares an engine's values ``e`` with the reference's ``r`` (arrays over sampled
states, optionally with a joint axis) and names the pattern per joint: agreement, a sign flip, a
constant scale factor, a missing term (the engine gives ~0), a constant offset, or no simple
pattern.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from .adapter import safe_call

if TYPE_CHECKING:
    from .context import CheckContext

__all__ = ["pattern", "describe", "PATTERN_TOL", "matrix_diagnosis", "angle_hints", "probe_parts"]

PATTERN_TOL = 1e-6
"""Relative residual below which a pattern (sign, scale, offset) is taken as exact."""


def pattern(e: np.ndarray, r: np.ndarray, tol: float, *, offsets: bool = False) -> str | None:
    """Name how ``e`` differs from ``r`` (1-D arrays over states); ``None`` if they agree.

    Args:
        e: engine values.
        r: reference values, same shape as ``e``.
        tol: relative tolerance for agreement (relative to ``max |r|``).
        offsets: also recognise a constant offset (meaningful for energies).
    """
    e = np.asarray(e, dtype=float).ravel()
    r = np.asarray(r, dtype=float).ravel()
    scale = max(float(np.max(np.abs(r))) if r.size else 0.0, 1e-300)
    if not np.all(np.isfinite(e)):
        return f"non-finite values (NaN or inf) in {int(np.sum(~np.isfinite(e)))} states"
    err = float(np.max(np.abs(e - r)))
    if err <= tol * scale:
        return None
    ptol = max(PATTERN_TOL, tol) * scale
    if float(np.max(np.abs(r))) <= 1e-300:
        return f"should be zero but is up to {float(np.max(np.abs(e))):.3g}"
    if float(np.max(np.abs(e))) <= ptol:
        return "missing: the engine gives ~0 where the reference does not"
    if float(np.max(np.abs(e + r))) <= ptol:
        return "sign flipped (engine = −reference)"
    k = float(np.dot(e, r) / np.dot(r, r))
    if float(np.max(np.abs(e - k * r))) <= ptol:
        return f"scaled by a constant factor {k:.6g} (engine = {k:.6g} × reference)"
    if offsets:
        d = e - r
        if float(np.max(np.abs(d - d.mean()))) <= ptol:
            return (f"offset by a constant {d.mean():.6g} (a different zero level, e.g. of the "
                    "potential)")
    return f"wrong with no simple pattern (max error {err:.3g}, {err / scale:.2g} relative)"


def describe(e, r, tol: float, joint_names=(), *, offsets: bool = False) -> list[str]:
    """Per-joint findings for ``(B, n)`` arrays, or one finding for ``(B,)`` arrays.

    Returns:
        Lines such as ``"joint2: sign flipped (engine = −reference)"``; empty if all agree.
    """
    e = np.asarray(e, dtype=float)
    r = np.asarray(r, dtype=float)
    if e.ndim == 1:
        found = pattern(e, r, tol, offsets=offsets)
        return [found] if found else []
    scale = float(np.max(np.abs(r))) if r.size else 0.0
    lines = []
    for j in range(e.shape[-1]):
        name = joint_names[j] if j < len(joint_names) else f"joint {j}"
        col_e, col_r = e[..., j], r[..., j]
        # agreement is judged against the whole quantity's scale (a joint whose values are tiny
        # is not "wrong" because of rounding), patterns against the joint's own values
        if np.max(np.abs(col_e - col_r)) <= tol * max(scale, 1e-300):
            continue
        lines.append(f"{name}: {pattern(col_e, col_r, tol, offsets=offsets)}")
    if len(lines) > 1:
        kinds = {line.split(": ", 1)[1] for line in lines}
        if len(kinds) == 1:
            names = [line.split(": ", 1)[0] for line in lines]
            who = "all joints" if len(names) == e.shape[-1] else "joints " + ", ".join(names)
            return [f"{who}: {kinds.pop()}"]
    return lines


def matrix_diagnosis(ctx: CheckContext) -> None:
    """For a failed M row: which entries and patterns."""
    row = ctx.failed("M")
    if row is None or "M" not in ctx.found:
        return
    e, r, tol, names = ctx.found["M"], ctx.ref["M"], ctx.tol, ctx.names
    n = e.shape[-1]
    lines = []
    for j in range(n):
        for k in range(j, n):
            found_jk = describe(e[:, j, k], r[:, j, k], tol["M"])
            scale = np.max(np.abs(r))
            if found_jk and np.max(np.abs(e[:, j, k] - r[:, j, k])) > tol["M"] * scale:
                lines.append(f"M[{names[j]}, {names[k]}]: {found_jk[0]}")
    row.diagnosis = lines[:12] + ([f"... and {len(lines) - 12} more entries"]
                                  if len(lines) > 12 else [])


def angle_hints(ctx: CheckContext, quantity: str, engine_fn: Callable[..., Any] | None,
                ref_fn: Callable[..., Any]) -> None:
    """For a failed q-only row: does the error vanish whenever one joint angle is zero?

    That is the signature of an angle entering wrongly, e.g. ``cos(q2)`` written for
    ``cos(q1 + q2)`` vanishes in error when q1 = 0.

    Args:
        ctx: the cross-check.
        quantity: the row (``"g"`` or ``"M"``).
        engine_fn: the engine's method for it (``None``: the user did not write it).
        ref_fn: the reference's method.
    """
    row = ctx.failed(quantity)
    if row is None or engine_fn is None or math.isnan(row.max_abs):
        return
    q, tol, names = ctx.q, ctx.tol, ctx.names
    for j in range(q.shape[1]):
        qj = q.copy()
        qj[:, j] = 0.0
        value, error = safe_call(engine_fn, qj, causes=ctx.causes)
        if error:
            return
        reference = ref_fn(qj)
        scale = max(float(np.max(np.abs(reference))), 1e-300)
        if np.max(np.abs(value - reference)) <= tol[quantity] * scale:
            row.diagnosis.append(f"the error vanishes whenever {names[j]} = 0: check how "
                                 f"{names[j]}'s angle enters (e.g. cos(q2) written where "
                                 "cos(q1 + q2), an absolute link angle, belongs)")


def probe_parts(ctx: CheckContext) -> None:
    """For a failed tau row: separate gravity, inertial and velocity parts with dq/ddq = 0."""
    row = ctx.failed("tau")
    if row is None or "tau" not in ctx.found:
        return
    eng, reference, names = ctx.engine, ctx.reference, ctx.names
    q, dq, ddq, zero = ctx.q, ctx.dq, ctx.ddq, ctx.zero
    t = ctx.tol["tau"]
    found = []
    for args in ((q, zero, zero), (q, zero, ddq), (q, dq, zero)):
        value, err = safe_call(eng.inverse_dynamics, *args, causes=ctx.causes)
        if err:
            row.diagnosis.append(f"probe inverse_dynamics{_probe_name(args, zero)} failed: {err}")
            return
        found.append(value)
    g_e = found[0]
    inertial_e, velocity_e = found[1] - g_e, found[2] - g_e
    g_r = reference.gravity_vector(q)
    parts = [("gravity part g(q) = tau(q, 0, 0)", g_e, g_r),
             ("inertial part M(q)·ddq = tau(q, 0, ddq) − tau(q, 0, 0)", inertial_e,
              reference.inverse_dynamics(q, zero, ddq) - g_r),
             ("velocity part C(q, dq)·dq = tau(q, dq, 0) − tau(q, 0, 0)", velocity_e,
              reference.inverse_dynamics(q, dq, zero) - g_r)]
    scale = float(np.max(np.abs(reference.inverse_dynamics(q, dq, ddq))))
    lines = []
    for label, e, r in parts:
        # judged against the full torque's scale: a part is wrong if it moves tau beyond tolerance
        if np.max(np.abs(e - r)) <= t * scale:
            lines.append(f"{label}: agrees")
            continue
        lines.append(f"{label}: WRONG")
        lines += [f"    {x}" for x in describe(e, r, t, names)]
    row.diagnosis = lines


def _probe_name(args: tuple[Any, ...], zero: Any) -> str:
    """``"(q, 0, ddq)"`` for a probe's arguments (``0`` where the argument is ``zero``)."""
    names = ("q", "dq", "ddq")
    return "(" + ", ".join("0" if a is zero else names[i] for i, a in enumerate(args)) + ")"
