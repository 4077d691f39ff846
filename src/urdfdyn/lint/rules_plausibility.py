"""Plausibility lint: is a link's declared ``<inertial>`` believable for its geometry?

Warnings, each labelled as an estimate and carrying its numbers (the geometry is the link's
``<collision>`` elements, else its ``<visual>`` ones; see
:mod:`urdfdyn.lint.plausibility_geometry`):

- ``com-outside-geometry``: the centre of mass is farther than :data:`COM_MARGIN` (a fraction
  of the geometry's size, at least :data:`COM_MARGIN_MIN`) from every part's oriented bounding
  box.
- ``inertia-box-too-large``: the inertia-equivalent box (the uniform box with the link's mass and
  principal moments) has a side more than :data:`BOX_FACTOR` times the diagonal of the
  geometry's bounding box.
- ``implausible-density``: mass / enclosed volume outside :data:`DENSITY_RANGE`.
- ``inertia-vs-geometry``: the declared principal moments differ from those of the geometry
  filled uniformly with the declared mass by more than :data:`INERTIA_FACTOR`.
- ``twin-links-differ``: two links whose names differ only by left/right (``left``/``right``,
  ``l_``/``r_``, ``_l``/``_r``, ``L``/``R`` before a capital) have masses or principal moments
  that differ by more than :data:`TWIN_RTOL`.

``geometry-volume-unknown`` (info): a mesh is not watertight, so its volume is unknown; the
density and inertia comparisons are skipped for that link (the others still run).
``plausibility-skipped`` (info): a part of the geometry could not be read (a mesh not found,
outside the allowed folders, or unreadable), so the link is not judged.

Links without geometry, without ``<inertial>``, with a mass <= 0 or with an inertia that the
link rules already reject are not judged. These rules need the mesh files (``needs="meshes"``):
:func:`urdfdyn.load`'s structural lint does not run them.
"""

from __future__ import annotations

import re

import numpy as np

from ..model.meshes import locate_mesh, mesh_roots, package_dirs_for
from .context import LintContext, Row
from .plausibility_geometry import box_distance, equivalent_box, link_geometry
from .registry import rule

__all__ = ["COM_MARGIN", "COM_MARGIN_MIN", "BOX_FACTOR", "DENSITY_RANGE", "INERTIA_FACTOR",
           "MOMENT_FLOOR", "TWIN_RTOL", "twin_key"]

COM_MARGIN = 0.1
"""The COM may lie this fraction of the geometry's bounding-box diagonal outside the geometry:
mesh boxes are loose around curved parts and a COM from CAD sits inside them, rarely far off."""

COM_MARGIN_MIN = 0.005
"""... and at least this far [m] (5 mm: the rounding of a hand-written origin)."""

BOX_FACTOR = 2.0
"""Largest side of the inertia-equivalent box / diagonal of the geometry's bounding box: a body
inside that box has its equivalent box about as large as the box (a thin ring, the worst case,
gives ~1.2); twice the diagonal means mass far outside the part."""

DENSITY_RANGE = (100.0, 25_000.0)
"""Plausible mass / enclosed volume [kg/m³]. Above 25,000 is denser than osmium (22,590, the
densest element): impossible. Below 100 the part would be ~96 % empty even if made of plastic
(~1,000-1,400) or aluminium (2,700): a mass in grams written as kilograms, or a mesh in mm."""

INERTIA_FACTOR = 3.0
"""Declared principal moment / the uniform-density geometry's (same mass), either way: real
parts are not uniform (motors, hollow shells), but rarely by more than this."""

MOMENT_FLOOR = 0.1
"""Moments are compared after adding this fraction of the largest one to both: a thin part's
smallest moment is set by details the geometry does not carry (and written by hand as a round
number), so it is compared only at the scale of the largest."""

TWIN_RTOL = 0.05
"""Left and right twins differ when their masses or principal moments (with the same floor as
:data:`MOMENT_FLOOR`) differ by more than 5 % of the larger: mirrored parts have equal values."""


def _resolver(ctx: LintContext):
    dirs = package_dirs_for(ctx.urdf.path, ctx.package_dirs)
    roots = mesh_roots(ctx.urdf.path, ctx.package_dirs)

    def resolve(filename: str) -> tuple:
        spot = locate_mesh(filename, ctx.urdf.path, dirs, roots) if filename else None
        if spot is None or spot.path is None:
            return None, "not found"
        if spot.kind is not None:
            return None, f"{spot.kind}, not a regular file"
        if spot.outside:
            return None, "outside the allowed folders (not read)"
        return spot.path, None
    return resolve


def _numbers(ctx: LintContext):
    def numbers(element, attr, count, default):
        if element is None or element.get(attr) is None:
            return np.array(default, float)
        from ..model.urdfdom_numbers import read_numbers
        values, _ = read_numbers(ctx.urdf.raw_value(attr, element.get(attr)), count)
        return None if values is None else np.array(values, float)
    return numbers


def _judged(row) -> bool:
    moments = row.parsed.get("moments")
    return bool(moments is not None and row.parsed["mass"] > 0
                and float(np.min(moments)) >= 0 and np.all(np.isfinite(moments)))


def _fmt(values) -> str:
    return "[" + ", ".join(f"{v:.3g}" for v in values) + "]"


@rule("com-outside-geometry", "inertia-box-too-large", "implausible-density",
      "inertia-vs-geometry", "geometry-volume-unknown", "plausibility-skipped", needs="meshes")
def plausible_inertials(ctx: LintContext) -> None:
    """Each link's mass, COM and inertia against its geometry (see the module)."""
    resolve, numbers = _resolver(ctx), _numbers(ctx)
    cache: dict = {}
    for row in ctx.links:
        if not _judged(row):
            continue
        name, line = row.info["name"], row.parsed["inertia_line"]
        geometry = link_geometry(row.el, resolve, numbers, cache)
        if geometry is None:
            continue
        if geometry.skipped or not geometry.parts:
            ctx.add("info", "plausibility-skipped", f"not judged against its geometry: "
                    f"{'; '.join(geometry.skipped) or 'no readable part'}", link=name, line=line)
            continue
        _check_link(ctx, row, geometry, name, line)


def _check_link(ctx: LintContext, row, geometry, name: str, line) -> None:
    mass, moments = row.parsed["mass"], np.sort(row.parsed["moments"])
    com = np.asarray(row.info["com"], float)
    low, high = geometry.bounds()
    diagonal = float(np.linalg.norm(high - low))
    src = f"its {geometry.source} geometry"
    margin = max(COM_MARGIN * diagonal, COM_MARGIN_MIN)
    distance = min(box_distance(com, p) for p in geometry.parts)
    if distance > margin:
        ctx.add("warning", "com-outside-geometry", f"estimate: the centre of mass "
                f"{_fmt(com)} m lies {distance * 1000:.3g} mm outside {src} (the bounding "
                f"box of each part; allowed margin {margin * 1000:.3g} mm, {COM_MARGIN:.0%} of "
                f"the {diagonal:.3g} m diagonal)", link=name, line=line)
    sides = equivalent_box(mass, moments)
    if diagonal > 0 and sides.max() > BOX_FACTOR * diagonal:
        ctx.add("warning", "inertia-box-too-large", f"estimate: the inertia-equivalent box "
                f"(uniform, {mass:.4g} kg) is {_fmt(sides)} m, its longest side "
                f"{sides.max() / diagonal:.3g}× the {diagonal:.3g} m diagonal of {src}'s "
                f"bounding box (more than {BOX_FACTOR:g}×): inertia too large for the part, "
                "or the mass too small", link=name, line=line)
    if geometry.unknown_volume:
        ctx.add("info", "geometry-volume-unknown", f"{', '.join(geometry.unknown_volume)} "
                "is not watertight: its volume is unknown, so the density and the "
                "uniform-density inertia were not estimated", link=name, line=line)
        return
    volume = geometry.volume
    props = geometry.mass_properties()
    if volume is None or volume <= 0 or props is None:
        return
    density = mass / volume
    lo, hi = DENSITY_RANGE
    if not lo <= density <= hi:
        why = ("denser than osmium (22,590 kg/m³), impossible" if density > hi else
               "mostly empty even for plastic: a mass in g written as kg, or a mesh in mm?")
        ctx.add("warning", "implausible-density", f"estimate: mass {mass:.4g} kg / volume "
                f"{volume:.3g} m³ of {src} = {density:.4g} kg/m³, outside {lo:g}..{hi:g} "
                f"kg/m³ ({why})", link=name, line=line)
    uniform = np.sort(np.linalg.eigvalsh(props[1] * (mass / volume)))
    floor = MOMENT_FLOOR * max(float(uniform.max()), float(moments.max()))
    ratio = (moments + floor) / (uniform + floor)
    worst = float(np.max(np.maximum(ratio, 1 / ratio)))
    if worst > INERTIA_FACTOR:
        ctx.add("warning", "inertia-vs-geometry", f"estimate: principal moments "
                f"{_fmt(moments)} kg·m² vs {_fmt(uniform)} kg·m² for {src} filled uniformly "
                f"with {mass:.4g} kg: off by {worst:.3g}× (more than {INERTIA_FACTOR:g}×; "
                f"moments compared above {MOMENT_FLOOR:.0%} of the largest)",
                link=name, line=line)


_SIDE_WORDS = re.compile(r"left|right", re.IGNORECASE)
_SIDE_TOKENS = (re.compile(r"^(?P<s>[lr])(?=[_\-])", re.IGNORECASE),
                re.compile(r"(?<=[_\-])(?P<s>[lr])$", re.IGNORECASE),
                re.compile(r"(?<=[_\-])(?P<s>[lr])(?=[_\-])", re.IGNORECASE),
                re.compile(r"^(?P<s>[LR])(?=[A-Z])"))


def twin_key(name: str) -> tuple[str, str] | None:
    """(the name with its side replaced by ``*``, ``"left"`` or ``"right"``), or ``None``.

    ``left_hip`` -> ``("*_hip", "left")``; ``r_foot``, ``hip_r``, ``RHip`` are right.
    """
    found = _SIDE_WORDS.search(name)
    if found:
        return (name[:found.start()] + "*" + name[found.end():],
                found.group(0).lower())
    for pattern in _SIDE_TOKENS:
        found = pattern.search(name)
        if found:
            side = "left" if found.group("s").lower() == "l" else "right"
            return name[:found.start()] + "*" + name[found.end():], side
    return None


@rule("twin-links-differ", needs="meshes")
def twin_links(ctx: LintContext) -> None:
    """Left/right twins with different masses or principal moments (see the module)."""
    sides: dict[str, dict[str, Row]] = {}
    for row in ctx.links:
        key = twin_key(row.info["name"])
        if key is not None and _judged(row):
            sides.setdefault(key[0].lower(), {}).setdefault(key[1], row)
    for pair in sides.values():
        if len(pair) != 2:
            continue
        left, right = pair["left"], pair["right"]
        ml, mr = left.parsed["mass"], right.parsed["mass"]
        il, ir = np.sort(left.parsed["moments"]), np.sort(right.parsed["moments"])
        floor = MOMENT_FLOOR * max(float(il.max()), float(ir.max()))
        mass_gap = abs(ml - mr) / max(ml, mr)
        moment_gap = float(np.max(np.abs(il - ir) / np.maximum(np.maximum(il, ir) + floor,
                                                                1e-300)))
        if max(mass_gap, moment_gap) > TWIN_RTOL:
            ln, rn = left.info["name"], right.info["name"]
            ctx.add("warning", "twin-links-differ", f"estimate: {ln!r} and {rn!r} look like "
                    f"left/right twins but differ: mass {ml:.4g} vs {mr:.4g} kg "
                    f"({mass_gap:.1%}), principal moments {_fmt(il)} vs {_fmt(ir)} kg·m² "
                    f"({moment_gap:.1%}; more than {TWIN_RTOL:.0%} is reported)", link=rn,
                    line=right.parsed["inertia_line"])
