"""Recognising common mistakes in a failed comparison.

:func:`describe` compares an engine's values ``e`` with the reference's ``r`` (arrays over sampled
states, optionally with a joint axis) and names the pattern per joint: agreement, a sign flip, a
constant scale factor, a missing term (the engine gives ~0), a constant offset, or no simple
pattern.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pattern", "describe", "PATTERN_TOL"]

PATTERN_TOL = 1e-6
"""Relative residual below which a pattern (sign, scale, offset) is taken as exact."""


def pattern(e: np.ndarray, r: np.ndarray, tol: float, *, offsets: bool = False) -> str | None:
    """Name how ``e`` differs from ``r`` (1-D arrays over states); ``None`` if they agree.

    Args:
        e, r: engine and reference values, same shape.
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
