"""A link's geometry as mass properties: volume, centroid, unit-density inertia, oriented boxes.

What the plausibility rules (:mod:`urdfdyn.lint.rules_plausibility`) compare a link's declared
``<inertial>`` with. A link's geometry is its ``<collision>`` elements, or its ``<visual>``
elements when it has no collision geometry. Boxes, cylinders, spheres and capsules are computed
in closed form (no extra import); meshes are read with trimesh (imported only then), scaled by
their ``scale``. A mesh that is not watertight has no enclosed volume: its volume, centroid and
inertia are unknown (``None``), only its bounding box is used. Overlapping parts are counted
twice: every number here is an estimate.

Every quantity is in the link frame: positions [m], volume [m³], inertia at unit density
(1 kg/m³) about the centroid [kg·m² per kg/m³ = m⁵].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Part", "LinkGeometry", "link_geometry", "equivalent_box", "equivalent_ellipsoid",
           "box_distance", "rpy_matrix"]


@dataclass
class Part:
    """One ``<collision>`` or ``<visual>`` element, in the link frame.

    Attributes:
        what: how messages name it (``"collision box"``, ``"collision mesh 'x.stl'"``).
        rotation: orientation of its local bounding box, (3, 3).
        centre: centre of its local bounding box [m], (3,).
        half: half extents of that box [m], (3,).
        volume: enclosed volume [m³], or ``None`` (a mesh that is not watertight).
        centroid: centre of that volume [m], (3,), or ``None``.
        inertia: unit-density inertia about ``centroid`` in link axes [m⁵], (3, 3), or ``None``.
    """

    what: str
    rotation: np.ndarray
    centre: np.ndarray
    half: np.ndarray
    volume: float | None = None
    centroid: np.ndarray | None = None
    inertia: np.ndarray | None = None

    def corners(self) -> np.ndarray:
        """The 8 corners of its oriented bounding box in the link frame [m], (8, 3)."""
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        return self.centre + (signs * self.half) @ self.rotation.T


@dataclass
class LinkGeometry:
    """A link's parts, combined.

    Attributes:
        source: ``"collision"`` or ``"visual"``: which elements were used.
        parts: the :class:`Part` list.
        skipped: why some element could not be read (a mesh not found, not readable), one
            line each; the link's geometry is then incomplete and the rules skip it.
        unknown_volume: the parts whose volume is unknown (non-watertight meshes).
    """

    source: str
    parts: list[Part] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    unknown_volume: list[str] = field(default_factory=list)

    @property
    def volume(self) -> float | None:
        """Sum of the parts' volumes [m³] (``None`` when one is unknown)."""
        if self.unknown_volume or not self.parts:
            return None
        return float(sum(p.volume for p in self.parts if p.volume is not None))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) [m], (3,) each: the link-frame box around every part's corners."""
        points = np.concatenate([p.corners() for p in self.parts])
        return points.min(axis=0), points.max(axis=0)

    def mass_properties(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(centroid [m] (3,), unit-density inertia about it in link axes [m⁵] (3, 3)).

        Parallel-axis sum of the parts; ``None`` when a volume is unknown or the total is 0.
        """
        total = self.volume
        known = [(p.volume, p.centroid, p.inertia) for p in self.parts
                 if p.volume is not None and p.centroid is not None and p.inertia is not None]
        if total is None or total <= 0 or len(known) != len(self.parts):
            return None
        centroid = np.sum([v * c for v, c, _ in known], axis=0) / total
        inertia = np.zeros((3, 3))
        for v, c, i in known:
            d = c - centroid
            inertia += i + v * (d @ d * np.eye(3) - np.outer(d, d))
        return centroid, inertia


def rpy_matrix(rpy) -> np.ndarray:
    """Rotation matrix (3, 3) of URDF roll-pitch-yaw angles [rad]: Rz(y) Ry(p) Rx(r)."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _primitive(tag: str, values: dict) -> tuple | None:
    """(half extents (3,), volume, unit-density inertia (3, 3)) of a primitive, centred."""
    if tag == "box":
        a, b, c = values["size"]
        v = a * b * c
        return (np.array([a, b, c]) / 2, v,
                np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * v / 12)
    if tag == "sphere":
        r = values["radius"][0]
        v = 4 / 3 * math.pi * r ** 3
        return np.full(3, r), v, np.eye(3) * 0.4 * v * r * r
    if tag == "cylinder":
        r, length = values["radius"][0], values["length"][0]
        v = math.pi * r * r * length
        side = v * (3 * r * r + length * length) / 12
        return np.array([r, r, length / 2]), v, np.diag([side, side, v * r * r / 2])
    if tag == "capsule":   # a cylinder of `length` between two half spheres
        r, length = values["radius"][0], values["length"][0]
        vc, vs = math.pi * r * r * length, 4 / 3 * math.pi * r ** 3
        side = (vc * (length ** 2 / 12 + r * r / 4)
                + vs * (0.4 * r * r + length ** 2 / 4 + 3 * length * r / 8))
        return (np.array([r, r, length / 2 + r]), vc + vs,
                np.diag([side, side, vc * r * r / 2 + vs * 0.4 * r * r]))
    return None


def _mesh_part(path: str, scale, cache: dict) -> tuple:
    """(local box centre, half extents, volume, centroid, unit inertia) of a mesh file, scaled.

    The last three are ``None`` for a mesh that is not watertight.
    """
    key = (path, tuple(float(s) for s in scale))
    if key not in cache:
        import trimesh

        mesh: Any = trimesh.load(path, force="mesh")
        if len(mesh.faces) == 0:
            raise ValueError("it has no triangles")
        mesh.apply_transform(np.diag([*key[1], 1.0]))
        low, high = mesh.bounds
        centre, half = (low + high) / 2, (high - low) / 2
        if mesh.is_watertight and abs(mesh.volume) > 0:
            sign = 1.0 if mesh.volume > 0 else -1.0   # inverted winding (a mirrored mesh)
            cache[key] = (centre, half, abs(float(mesh.volume)),
                          np.array(mesh.center_mass, dtype=float),
                          sign * np.array(mesh.moment_inertia, dtype=float))
        else:
            cache[key] = (centre, half, None, None, None)
    return cache[key]


def link_geometry(element, resolve, numbers, cache: dict | None = None) -> LinkGeometry | None:
    """The geometry of one ``<link>`` element; ``None`` when it has none.

    Args:
        element: the lxml ``<link>``.
        resolve: ``filename -> (path or None, why not)``: where a mesh file is (see
            :func:`urdfdyn.model.meshes.locate_mesh`).
        numbers: ``(element, attr, count, default) -> array or None``: the URDF's numbers
            (urdfdom's grammar; ``None`` when unreadable, already reported by other rules).
        cache: meshes already read, shared across links.
    """
    cache = {} if cache is None else cache
    source = "collision" if element.find("collision") is not None else "visual"
    parts = list(element.iterchildren(source))
    if not parts:
        return None
    out = LinkGeometry(source)
    for part in parts:
        origin = part.find("origin")
        xyz = numbers(origin, "xyz", 3, [0, 0, 0])
        rpy = numbers(origin, "rpy", 3, [0, 0, 0])
        shapes = part.find("geometry")
        shape = shapes[0] if shapes is not None and len(shapes) else None
        if xyz is None or rpy is None or shape is None or not isinstance(shape.tag, str):
            out.skipped.append(f"a {source} element without readable geometry")
            continue
        rotation, what = rpy_matrix(rpy), f"{source} {shape.tag}"
        if shape.tag == "mesh":
            filename = shape.get("filename") or ""
            what = f"{source} mesh {filename.rsplit('/', 1)[-1]!r}"
            path, why = resolve(filename)
            scale = numbers(shape, "scale", 3, [1, 1, 1])
            if path is None or scale is None:
                out.skipped.append(f"{what}: {why or 'unreadable scale'}")
                continue
            try:
                centre, half, volume, centroid, inertia = _mesh_part(path, scale, cache)
            except Exception as exc:   # trimesh raises many kinds on a file it cannot read
                out.skipped.append(f"{what}: trimesh cannot read it ({type(exc).__name__}: "
                                   f"{' '.join(str(exc).split())[:80]})")
                continue
            if volume is None:
                out.unknown_volume.append(what)
        else:
            sizes = {attr: numbers(shape, attr, count, [0] * count)
                     for attr, count in (("size", 3), ("radius", 1), ("length", 1))}
            if any(v is None for v in sizes.values()):
                out.skipped.append(f"{what}: unreadable size")
                continue
            try:
                with np.errstate(all="ignore"):   # overflowing sizes are refused below
                    found = _primitive(shape.tag, {k: [float(x) for x in v]
                                                   for k, v in sizes.items()})
            except OverflowError:   # r ** 3 of a huge radius
                found = (np.full(3, np.inf), np.inf, np.full((3, 3), np.inf))
            if found is None:
                out.skipped.append(f"{what}: a shape urdfdyn cannot measure")
                continue
            half, volume, inertia = found
            centre = centroid = np.zeros(3)
        with np.errstate(all="ignore"):   # overflowing sizes are refused just below
            made = Part(what, rotation, rotation @ centre + xyz, np.asarray(half, float),
                        volume, None if centroid is None else rotation @ centroid + xyz,
                        None if inertia is None else rotation @ inertia @ rotation.T)
        if not _measurable(made):
            out.skipped.append(f"{what}: sizes that are not positive finite numbers (or "
                               "too large to measure)")
            continue
        out.parts.append(made)
    return out


def _measurable(part: Part) -> bool:
    """Every number finite, sizes >= 0, and products far from float64 overflow."""
    values = [part.centre, part.half] + [v for v in (part.centroid, part.inertia) if v is not None]
    if part.volume is not None:
        values.append(np.array([part.volume]))
    finite = all(np.all(np.isfinite(v)) and np.all(np.abs(v) < 1e100) for v in values)
    return bool(finite and np.all(part.half >= 0) and (part.volume is None or part.volume >= 0))


def box_distance(point, part: Part) -> float:
    """Distance [m] from ``point`` (link frame, (3,)) to ``part``'s oriented box (0 inside)."""
    local = part.rotation.T @ (np.asarray(point, float) - part.centre)
    return float(np.linalg.norm(np.maximum(np.abs(local) - part.half, 0.0)))


def equivalent_box(mass: float, moments) -> np.ndarray:
    """Sides [m], (3,), of the uniform box with ``mass`` [kg] and principal ``moments`` [kg·m²].

    ``I₁ = m (b² + c²) / 12`` and its permutations, so ``a² = 6 (I₂ + I₃ − I₁) / m``; a moment
    set at the triangle limit gives a zero side (clipped at 0, never NaN).
    """
    i = np.asarray(moments, float)
    if not mass > 0:
        return np.zeros(3)
    return np.sqrt(np.maximum(6.0 * (i.sum() - 2 * i) / mass, 0.0))


def equivalent_ellipsoid(mass: float, moments) -> np.ndarray:
    """Semi-axes [m], (3,), of the uniform ellipsoid with ``mass`` and principal ``moments``.

    ``I₁ = m (b² + c²) / 5``, so ``a² = 5 (I₂ + I₃ − I₁) / (2 m)``.
    """
    i = np.asarray(moments, float)
    if not mass > 0:
        return np.zeros(3)
    return np.sqrt(np.maximum(2.5 * (i.sum() - 2 * i) / mass, 0.0))
