"""Lint rules on each ``<joint>``: its links, type, origin, axis, limits and mimic."""

from __future__ import annotations

import difflib
import math

import numpy as np

from .context import LintContext
from .registry import rule

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
"""The URDF joint types."""
_AXIS_TYPES = ("revolute", "continuous", "prismatic")


@rule("missing-element", "dangling-joint", "bad-joint-type")
def joint_links_and_type(ctx: LintContext) -> None:
    """A ``<parent>``/``<child>`` naming a defined link, and a URDF joint type."""
    for row in ctx.joints:
        info, line = row.info, row.el.sourceline
        for tag in ("parent", "child"):
            value = info[tag]
            if value is None:
                ctx.add("error", "missing-element", f"joint has no <{tag} link=...>",
                        line=line, joint=info["name"])
            elif value not in ctx.link_names:
                ctx.add("error", "dangling-joint", f"{tag} link {value!r} is not defined",
                        line=line, joint=info["name"])
        row.parsed["ok"] = info["type"] in JOINT_TYPES
        if not row.parsed["ok"]:
            ctx.add("error", "bad-joint-type", f"type {info['type']!r} is not a URDF joint type; "
                    f"valid: {', '.join(JOINT_TYPES)}", line=line, joint=info["name"])


@rule("bad-number", "non-finite")
def joint_origin(ctx: LintContext) -> None:
    """Read each joint's origin into the joint table (xyz [m], rpy [rad])."""
    for row in _known(ctx):
        origin, name = row.el.find("origin"), row.info["name"]
        xyz = ctx.numbers(origin, "xyz", 3, [0, 0, 0], "origin", joint=name)
        rpy = ctx.numbers(origin, "rpy", 3, [0, 0, 0], "origin", joint=name)
        row.info["xyz"] = None if xyz is None else xyz.tolist()
        row.info["rpy"] = None if rpy is None else rpy.tolist()


@rule("unsupported-joint")
def unsupported_joint(ctx: LintContext) -> None:
    """Floating and planar joints: Pinocchio models them, the hand engines do not."""
    for row in _known(ctx):
        kind = row.info["type"]
        if kind in ("floating", "planar"):
            ctx.add("warning", "unsupported-joint", f"a {kind} joint: Pinocchio models it, "
                    "urdfdyn's hand engines do not", line=row.el.sourceline,
                    joint=row.info["name"])


@rule("bad-number", "non-finite", "zero-axis", "non-unit-axis")
def joint_axis(ctx: LintContext) -> None:
    """The axis of a revolute, continuous or prismatic joint: not zero, of unit length."""
    for row in _moving(ctx):
        name, axis_el = row.info["name"], row.el.find("axis")
        axis = ctx.numbers(axis_el, "xyz", 3, [1, 0, 0], "axis", joint=name)
        if axis is None or row.info["type"] not in _AXIS_TYPES:
            continue
        row.info["axis"] = axis.tolist()
        norm = float(np.linalg.norm(axis))
        line = axis_el.sourceline if axis_el is not None else row.el.sourceline
        if norm == 0:
            ctx.add("error", "zero-axis", "axis is (0, 0, 0): the joint moves nothing "
                    "(Pinocchio accepts it and M gets a zero row)", line=line, joint=name)
        elif abs(norm - 1) > 1e-9:
            ctx.add("warning", "non-unit-axis", f"axis {axis.tolist()} has length "
                    f"{norm:.6g}; Pinocchio (urdfdom) normalises it", line=line, joint=name)


@rule("missing-limit", "bad-limit", "bad-number", "non-finite", "continuous-joint")
def joint_limits(ctx: LintContext) -> None:
    """``<limit>``: needed on revolute/prismatic joints, effort/velocity >= 0, lower <= upper."""
    for row in _moving(ctx):
        kind, name, line = row.info["type"], row.info["name"], row.el.sourceline
        limit = row.el.find("limit")
        if kind in ("revolute", "prismatic"):
            if limit is None:
                ctx.add("error", "missing-limit", f"a {kind} joint needs <limit> (urdfdom "
                        "rejects it without one)", line=line, joint=name)
            else:
                _check_limit(ctx, limit, name)
        if kind == "continuous":
            ctx.add("info", "continuous-joint", "continuous: Pinocchio stores it as (cos, sin), "
                    "nq = 2 for nv = 1; urdfdyn takes its angle", line=line, joint=name)
        if limit is not None:
            row.info["limit"] = {k: limit.get(k) for k in ("lower", "upper", "effort",
                                                           "velocity")}


def _check_limit(ctx: LintContext, limit, name: str) -> None:
    values: dict[str, float | None] = {}
    for key in ("lower", "upper", "effort", "velocity"):
        v = ctx.numbers(limit, key, 1, [math.nan], "limit", joint=name)
        values[key] = None if v is None else float(v[0])
    line = limit.sourceline
    for key in ("effort", "velocity"):
        if limit.get(key) is None:
            ctx.add("warning", "bad-limit", f"<limit> has no {key} (urdfdom requires it)",
                    line=line, joint=name)
        elif (value := values[key]) is not None and value < 0:
            ctx.add("error", "bad-limit", f"{key} limit {value:g} is negative",
                    line=line, joint=name)
    lo, hi = values["lower"], values["upper"]
    if lo is not None and hi is not None and lo > hi:   # a NaN (absent) compares False
        ctx.add("error", "bad-limit", f"lower limit {lo:g} > upper limit {hi:g}",
                line=line, joint=name)


@rule("mimic-joint", "bad-mimic", "bad-number", "non-finite")
def joint_mimic(ctx: LintContext) -> None:
    """A mimic joint naming a defined joint; with ``mimic="coupled"``, one Pinocchio couples.

    Coupled (:mod:`urdfdyn.model.mimic`), a mimic joint is an ``info`` (it follows its master and
    has no DOF of its own) and an error (``bad-mimic``) when Pinocchio cannot couple it: a master
    that is itself a mimic joint (a chain), or either joint not revolute or prismatic.
    Independent, it is a ``warning``: the file's coupling is ignored. Either way a ``<mimic>``
    without ``joint=`` or naming an undefined joint (with a did-you-mean from the joint names) is
    an error, and one on a fixed joint a warning (it is ignored). (The order of master and mimic
    in the tree is checked with the tree, :func:`urdfdyn.lint.rules_tree.mimic_order`.)
    """
    from ..model.mimic import COUPLABLE, MimicJoint

    coupled = ctx.mimic == "coupled"
    mimics = []
    for row in _known(ctx):
        mimic, name = row.el.find("mimic"), row.info["name"]
        if mimic is None:
            continue
        if row.info["type"] == "fixed":   # Pinocchio merges the joint away, <mimic> and all
            ctx.add("warning", "mimic-joint", "is fixed: its <mimic> is ignored (only revolute "
                    "and prismatic joints follow a master)", line=mimic.sourceline, joint=name)
            continue
        target = mimic.get("joint")
        if target is None:
            ctx.add("error", "bad-mimic", "<mimic> has no joint attribute (the joint it follows: "
                    '<mimic joint="master" multiplier="1" offset="0"/>)',
                    line=mimic.sourceline, joint=name)
            continue
        row.info["mimic"] = target
        factor = ctx.numbers(mimic, "multiplier", 1, [1], "mimic", joint=name)
        offset = ctx.numbers(mimic, "offset", 1, [0], "mimic", joint=name)
        rule = (MimicJoint(name, str(target), float(factor[0]), float(offset[0])).describe()
                if factor is not None and offset is not None else f"follows {target!r}")
        if coupled:
            ctx.add("info", "mimic-joint", f"mimics {target!r} ({rule}): coupled, it moves with "
                    "it and has no DOF of its own (--mimic independent frees it)",
                    line=mimic.sourceline, joint=name)
        else:
            ctx.add("warning", "mimic-joint", f"mimics {target!r} ({rule}) but moves as an "
                    "independent joint (--mimic independent; the default, coupled, follows the "
                    "file)", line=mimic.sourceline, joint=name)
        mimics.append((row.info, target, mimic.sourceline))
    types = {row.info["name"]: row.info["type"] for row in ctx.joints}
    mimicking = {info["name"] for info, _, _ in mimics}
    for info, target, line in mimics:
        name = info["name"]
        if target not in types:
            others = [n for n, kind in types.items()
                      if isinstance(n, str) and n != name and kind != "fixed"]
            ctx.add("error", "bad-mimic", f"mimics joint {target!r}, which is not defined"
                    + _joint_choices(target, others), joint=name, line=line)
            continue
        if not coupled:
            continue
        problem = None
        if target == name:
            problem = "mimics itself"
        elif target in mimicking:
            problem = (f"mimics {target!r}, itself a mimic joint: Pinocchio does not couple a "
                       "chain of mimics (make both mimic the first joint)")
        elif info["type"] not in COUPLABLE or types[target] not in COUPLABLE:
            problem = (f"is {info['type']} and mimics {target!r}, which is {types[target]}: "
                       "Pinocchio couples revolute and prismatic joints only")
        if problem:
            ctx.add("error", "bad-mimic", f"{problem}; --mimic independent loads it as a free "
                    "joint", joint=name, line=line)


def _joint_choices(typed: str, names: list[str], shown: int = 8) -> str:
    """``" (did you mean 'finger'?)"`` from the moving joints' ``names``, else the names."""
    close = difflib.get_close_matches(typed, names, n=3, cutoff=0.6)
    if close:
        return " (did you mean " + " or ".join(map(repr, close)) + "?)"
    if not names:
        return " (the file defines no other moving joint)"
    more = f", ... ({len(names)} in all)" if len(names) > shown else ""
    return " (joints: " + ", ".join(names[:shown]) + more + ")"


def _known(ctx: LintContext):
    return [row for row in ctx.joints if row.parsed.get("ok")]


def _moving(ctx: LintContext):
    return [row for row in _known(ctx) if row.info["type"] != "fixed"]
