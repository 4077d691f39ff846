"""Lint rules on each ``<link>``: geometry numbers, the ``<inertial>``, mass and inertia.

Inertia consistency (for a link with ``<inertial>``): mass > 0 and the rotational inertia about
the COM positive definite with principal moments satisfying the triangle inequality
``I₁ + I₂ ≥ I₃``, which together are equivalent to a positive-definite pseudo-inertia matrix
(Wensing et al., 2017). Violations beyond :data:`~urdfdyn.lint.findings.INERTIA_RTOL` (relative)
and :data:`~urdfdyn.lint.findings.INERTIA_ATOL` (absolute) are errors; a point mass or thin rod
(a zero principal moment, or equality in the triangle inequality) is a warning.
"""

from __future__ import annotations

import math

import numpy as np

from .context import LintContext
from .findings import INERTIA_ATOL, INERTIA_RTOL
from .registry import rule

_SHAPES = {"box": (("size", 3),), "cylinder": (("radius", 1), ("length", 1)),
           "sphere": (("radius", 1),), "mesh": (("scale", 3),),
           "capsule": (("radius", 1), ("length", 1))}
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


@rule("bad-number", "non-finite", "missing-element")
def geometry(ctx: LintContext) -> None:
    """Numbers of <visual>/<collision>: urdfdom drops an element it cannot read, silently."""
    for row in ctx.links:
        name = row.info["name"]
        for kind in ("visual", "collision"):
            for part in row.el.iterchildren(kind):
                origin = part.find("origin")
                ctx.numbers(origin, "xyz", 3, [0, 0, 0], f"{kind} origin", link=name)
                ctx.numbers(origin, "rpy", 3, [0, 0, 0], f"{kind} origin", link=name)
                shapes = part.find("geometry")
                if shapes is None:
                    ctx.add("error", "missing-element", f"<{kind}> has no <geometry>",
                            link=name, line=part.sourceline)
                    continue
                for shape in shapes:
                    for attr, count in _SHAPES.get(shape.tag, ()):
                        values = ctx.numbers(shape, attr, count, [1] * count,
                                             f"{kind} {shape.tag}", link=name)
                        # a negative mesh scale mirrors the mesh (left/right parts): fine
                        if values is not None and shape.tag != "mesh" and np.any(values < 0):
                            ctx.add("error", "bad-number", f"{kind} {shape.tag} {attr} "
                                    f"{values.tolist()} is negative", link=name,
                                    line=shape.sourceline)


@rule("bad-number", "non-finite", "missing-element")
def inertial(ctx: LintContext) -> None:
    """Read each ``<inertial>`` into the link table (mass [kg], COM [m], inertia [kg·m²])."""
    for row in ctx.links:
        _read_inertial(ctx, row)


def _read_inertial(ctx: LintContext, row) -> None:
    info, name = row.info, row.info["name"]
    inertial_el = row.el.find("inertial")
    if inertial_el is None:
        return
    info["has_inertial"] = True
    origin = inertial_el.find("origin")
    xyz = ctx.numbers(origin, "xyz", 3, [0, 0, 0], "inertial origin", link=name)
    rpy = ctx.numbers(origin, "rpy", 3, [0, 0, 0], "inertial origin", link=name)
    mass_el, inertia_el = inertial_el.find("mass"), inertial_el.find("inertia")
    if mass_el is None or mass_el.get("value") is None:
        ctx.add("error", "missing-element", "<inertial> has no <mass value=...>",
                line=inertial_el.sourceline, link=name)
        return
    mass = ctx.numbers(mass_el, "value", 1, [0], "mass", link=name)
    if inertia_el is None:
        ctx.add("error", "missing-element", "<inertial> has no <inertia>",
                line=inertial_el.sourceline, link=name)
        return
    comps = {}
    for key in _INERTIA_KEYS:
        if inertia_el.get(key) is None:
            ctx.add("error", "missing-element", f"<inertia> has no {key}",
                    line=inertia_el.sourceline, link=name)
            return
        value = ctx.numbers(inertia_el, key, 1, [0], "inertia", link=name)
        if value is None:
            return
        comps[key] = float(value[0])
    if mass is None or xyz is None or rpy is None:
        return
    inertia = np.array([[comps["ixx"], comps["ixy"], comps["ixz"]],
                        [comps["ixy"], comps["iyy"], comps["iyz"]],
                        [comps["ixz"], comps["iyz"], comps["izz"]]])
    rotation = _rpy(rpy)
    moments = np.linalg.eigvalsh(inertia)
    info.update(mass=float(mass[0]), com=xyz.tolist(),
                inertia=(rotation @ inertia @ rotation.T).tolist(),
                principal_moments=moments.tolist())
    row.parsed.update(mass=float(mass[0]), moments=moments, nonzero=bool(np.any(inertia != 0)),
                      mass_line=mass_el.sourceline, inertia_line=inertia_el.sourceline)


@rule("negative-mass", "zero-mass")
def mass(ctx: LintContext) -> None:
    """A negative mass, or a zero mass (an error when the inertia is not zero too)."""
    for row in ctx.links:
        if "mass" not in row.parsed:
            continue
        m, line, name = row.parsed["mass"], row.parsed["mass_line"], row.info["name"]
        if m < 0:
            ctx.add("error", "negative-mass", f"mass {m:g} kg is negative", line=line, link=name)
        elif m == 0 and row.parsed["nonzero"]:
            ctx.add("error", "zero-mass", "mass is 0 but the inertia is not: no physical body "
                    "has that", line=line, link=name)
        elif m == 0:
            ctx.add("info", "zero-mass", "mass 0 (a massless frame)", line=line, link=name)


@rule("inertia-not-positive-definite", "triangle-inequality", "singular-inertia")
def inertia(ctx: LintContext) -> None:
    """Principal moments: positive, and satisfying the triangle inequality (see the module)."""
    for row in ctx.links:
        if "moments" not in row.parsed:
            continue
        moments, line, name = row.parsed["moments"], row.parsed["inertia_line"], row.info["name"]
        scale = max(float(np.max(np.abs(moments))), 1e-300)
        slack = max(INERTIA_RTOL * scale, INERTIA_ATOL)
        low, mid, high = moments
        shown = ", ".join(f"{x:.6g}" for x in moments)
        if row.parsed["mass"] == 0 and scale <= 1e-300:
            continue
        if low < -slack:
            ctx.add("error", "inertia-not-positive-definite", f"inertia has a negative "
                    f"principal moment (principal moments {shown} kg·m²)", link=name, line=line)
        elif low + mid < high - slack:
            ctx.add("error", "triangle-inequality", f"principal moments {shown} kg·m² violate "
                    f"the triangle inequality: {low:.6g} + {mid:.6g} < {high:.6g} (no mass "
                    "distribution has them; the pseudo-inertia is not positive definite)",
                    link=name, line=line)
        elif low <= slack or low + mid <= high + slack:
            ctx.add("warning", "singular-inertia", f"principal moments {shown} kg·m² are at the "
                    "physical limit (a point mass, rod or flat plate): the pseudo-inertia is "
                    "only semi-definite", link=name, line=line)


def _rpy(rpy) -> np.ndarray:
    """Rotation matrix (3, 3) of URDF roll-pitch-yaw angles [rad]: Rz(y) Ry(p) Rx(r)."""
    r, p, y = rpy
    cr, sr, cp, sp = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx
