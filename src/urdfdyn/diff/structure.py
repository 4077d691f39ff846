"""Link and joint changes between two URDFs, matched by name: :func:`structural_changes`.

Two values are equal when ``|a − b| <= ATOL + RTOL · max(|a|, |b|)``, per number. A link's
inertia is compared as the tensor rotated into the link frame (``R I Rᵀ``, ``R`` the inertial
``rpy``; scale: the larger tensor's largest entry), so a tensor written in another inertial frame
that is physically the same is not a change. A joint origin is compared as a pose: translation
[m] and rotation angle [rad] (``rpy`` spellings of one rotation are equal); an axis as the unit
vector (``0 0 2`` equals ``0 0 1``). A fixed joint's axis and limits are not compared (urdfdom
ignores them), nor a continuous joint's ``lower``/``upper``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .props import JointProps, LinkProps, UrdfProps
from .report import Change

__all__ = ["structural_changes", "RTOL", "ATOL"]

RTOL = 1e-9
"""Relative tolerance: numbers printed with 9+ significant digits, or rotated in double
precision (rounding ~1e-16 relative), compare equal; any edit a person makes is far larger."""
ATOL = 1e-12
"""Absolute tolerance [SI units]: zeros written as ``0`` or ``1e-17`` compare equal."""


def _close(a: float, b: float, scale: float | None = None) -> bool:
    scale = max(abs(a), abs(b)) if scale is None else scale
    return abs(a - b) <= ATOL + RTOL * scale


def _rotation_angle(r: np.ndarray) -> float:
    """The angle of the rotation ``r`` [rad], in [0, π]."""
    return math.acos(max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0)))


def _pose(pose: np.ndarray) -> dict[str, list[float]]:
    r = pose[:3, :3]
    pitch = math.asin(max(-1.0, min(1.0, -float(r[2, 0]))))
    roll, yaw = math.atan2(float(r[2, 1]), float(r[2, 2])), math.atan2(float(r[1, 0]),
                                                                       float(r[0, 0]))
    return {"xyz": [float(v) for v in pose[:3, 3]], "rpy": [roll, pitch, yaw]}


def _links(name: str, a: LinkProps, b: LinkProps) -> list[Change]:
    out = []

    def add(what: str, va: Any, vb: Any, size: float | None) -> None:
        out.append(Change("link", name, what, va, vb, a.lines[what], b.lines[what], size))

    if not _close(a.mass, b.mass):
        add("mass", a.mass, b.mass, abs(b.mass - a.mass))
    scale = max(float(np.max(np.abs(a.com))), float(np.max(np.abs(b.com))))
    massless = a.mass == 0.0 and b.mass == 0.0   # a massless link's COM moves nothing
    if not massless and not all(_close(x, y, scale) for x, y in zip(a.com, b.com, strict=True)):
        add("com", a.com.tolist(), b.com.tolist(), float(np.linalg.norm(b.com - a.com)))
    scale = max(float(np.max(np.abs(a.inertia))), float(np.max(np.abs(b.inertia))))
    if not all(_close(x, y, scale) for x, y in zip(a.inertia.ravel(), b.inertia.ravel(),
                                                   strict=True)):
        add("inertia", a.inertia.tolist(), b.inertia.tolist(),
            float(np.max(np.abs(b.inertia - a.inertia))))
    # an explicit zero <inertial> against none is no change: both are massless (the URDF spec)
    return out


def _joints(name: str, a: JointProps, b: JointProps) -> list[Change]:
    out = []

    def add(what: str, va: Any, vb: Any, size: float | None, key: str | None = None) -> None:
        key = key or what
        out.append(Change("joint", name, what, va, vb, a.lines[key], b.lines[key], size))

    for what in ("type", "parent", "child"):
        if getattr(a, what) != getattr(b, what):
            add(what, getattr(a, what), getattr(b, what), None)
    shift = float(np.linalg.norm(b.origin[:3, 3] - a.origin[:3, 3]))
    turn = _rotation_angle(a.origin[:3, :3].T @ b.origin[:3, :3])
    scale = max(float(np.max(np.abs(a.origin[:3, 3]))), float(np.max(np.abs(b.origin[:3, 3]))))
    if shift > ATOL + RTOL * scale or turn > ATOL + RTOL:
        add("origin", _pose(a.origin), _pose(b.origin), shift + turn)
    fixed = "fixed" in (a.type, b.type)
    if not fixed and not all(_close(x, y, 1.0) for x, y in zip(a.axis, b.axis, strict=True)):
        angle = math.acos(max(-1.0, min(1.0, float(a.axis @ b.axis))))
        add("axis", a.axis.tolist(), b.axis.tolist(), angle)
    keys = ("velocity", "effort") if "continuous" in (a.type, b.type) else (
        "lower", "upper", "velocity", "effort")
    for key in keys if not fixed else ():
        va, vb = a.limit.get(key), b.limit.get(key)
        if va is None and vb is None:
            continue
        if va is None or vb is None or not _close(va, vb):
            size = None if va is None or vb is None else abs(vb - va)
            add(f"limit.{key}", va, vb, size, "limit")
    for key in ("damping", "friction"):
        va, vb = a.dynamics[key], b.dynamics[key]
        if not _close(va, vb):
            add(f"dynamics.{key}", va, vb, abs(vb - va), "dynamics")
    ma, mb = a.mimic, b.mimic
    if (ma is None) != (mb is None) or (ma is not None and mb is not None and (
            ma["joint"] != mb["joint"] or not _close(ma["multiplier"], mb["multiplier"])
            or not _close(ma["offset"], mb["offset"]))):
        add("mimic", ma, mb, None)
    return out


def structural_changes(a: UrdfProps, b: UrdfProps) -> list[Change]:
    """Every link and joint change from ``a`` to ``b`` (see the module doc for the rules).

    Returns:
        Links first (A's file order, then names only in B), then joints the same way; a name in
        one file only is one ``removed`` or ``added`` change (a renamed link is both).
    """
    out: list[Change] = []
    for name, la in a.links.items():
        lb = b.links.get(name)
        out += [Change("link", name, "removed", line_a=la.line)] if lb is None else \
            _links(name, la, lb)
    out += [Change("link", name, "added", line_b=lb.line)
            for name, lb in b.links.items() if name not in a.links]
    for name, ja in a.joints.items():
        jb = b.joints.get(name)
        out += [Change("joint", name, "removed", line_a=ja.line)] if jb is None else \
            _joints(name, ja, jb)
    out += [Change("joint", name, "added", line_b=jb.line)
            for name, jb in b.joints.items() if name not in a.joints]
    return out
