"""yourdfpy's reading of a URDF, taken from urdfdyn's strict lxml tree without importing yourdfpy.

Importing yourdfpy costs more than half a second (it brings trimesh, networkx and scipy), and
``urdfdyn check`` of a planar arm needs only the few numbers :mod:`urdfdyn.model.arm_urdf`
reads. :func:`lite_robot` reads the same elements yourdfpy's ``URDF.load`` parses, with the
same conversions on the same attribute strings (``float``, ``np.array(..., dtype=float64)``),
and gives the parts of yourdfpy's data model that urdfdyn reads (same attribute names; the
``<dynamics>`` values stay text, as yourdfpy keeps them).

It answers only where it is sure to agree with yourdfpy: :func:`lite_robot` returns ``None``
when any conversion fails (yourdfpy would raise there: its own message is the one to show),
when an ``<origin>`` is not three finite ``xyz`` and three finite ``rpy`` numbers, or when a
joint's or inertial's origin is rotated (its pose is exact only for ``rpy`` all zero: then
yourdfpy's pose is exactly the translation). The caller then asks yourdfpy itself
(:meth:`~urdfdyn.model.urdf_text.UrdfText.to_yourdfpy`). :func:`yourdfpy_reads` says whether
yourdfpy surely reads the file (rotations included). So when this returns a model, yourdfpy reads
the file without error and gives the same values (``tests/test_urdf_lite.py`` compares the two on
the URDFs of the repository and of example-robot-data and on random mutations of them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .urdf_text import UrdfText

__all__ = ["lite_robot", "robot_model", "yourdfpy_reads", "LiteRobot", "LiteLink", "LiteJoint",
           "LiteMimic"]


@dataclass
class LiteBox:
    """``<box size>`` [m], shape (k,)."""

    size: np.ndarray


@dataclass
class LiteGeometry:
    """A ``<geometry>``; only a box is kept (the arm's visual radius)."""

    box: LiteBox | None = None


@dataclass
class LiteVisual:
    """A ``<visual>``'s geometry."""

    geometry: LiteGeometry


@dataclass
class LiteInertial:
    """``<inertial>``: origin (4, 4), mass [kg] or ``None``, inertia [kg·m²] (3, 3) or ``None``."""

    origin: np.ndarray | None
    mass: float | None
    inertia: np.ndarray | None


@dataclass
class LiteLink:
    """A ``<link>``: name, inertial, visuals."""

    name: str
    inertial: LiteInertial | None
    visuals: list[LiteVisual] = field(default_factory=list)


@dataclass
class LiteLimit:
    """``<limit>``: each ``float`` or ``None``."""

    effort: float | None
    velocity: float | None
    lower: float | None
    upper: float | None


@dataclass
class LiteDynamics:
    """``<dynamics>``: the attribute texts (yourdfpy does not convert them)."""

    damping: str | None
    friction: str | None


@dataclass
class LiteMimic:
    """``<mimic>``: the mimicked joint's name (``None`` when the attribute is missing)."""

    joint: str | None


@dataclass
class LiteJoint:
    """A ``<joint>`` as yourdfpy holds it (origin (4, 4) or ``None``, axis (k,))."""

    name: str
    type: str | None
    parent: str | None
    child: str | None
    origin: np.ndarray | None
    axis: np.ndarray
    limit: LiteLimit | None
    dynamics: LiteDynamics | None
    mimic: LiteMimic | None


@dataclass
class LiteRobot:
    """The robot: name, links and joints in file order."""

    name: str
    links: list[LiteLink]
    joints: list[LiteJoint]


def _float(value: Any) -> float | None:
    return float(value) if value is not None else None   # yourdfpy's _str2float


class _Reader:
    """One reading of a URDF; ``exact`` turns false at an ``<origin>`` not computed here."""

    def __init__(self) -> None:
        self.exact = True

    def origin(self, element: Any, kept: bool = True) -> np.ndarray | None:
        """The pose (4, 4) yourdfpy gives an ``<origin>`` (``None`` without one; see module doc).

        ``kept=False`` for a pose that is checked but not handed on (a visual's): its rotation
        need not be computed.
        """
        if element is None:
            return None
        xyz = list(map(float, element.get("xyz", default="0 0 0").split()))
        rpy = list(map(float, element.get("rpy", default="0 0 0").split()))
        if len(xyz) != 3 or len(rpy) != 3 or not all(map(math.isfinite, xyz + rpy)):
            # yourdfpy may fail, warn or compute nan there: caught in _read, which asks it
            raise ValueError("an origin not computed here")
        pose = np.eye(4)
        pose[:3, 3] = xyz
        if any(rpy) and kept:
            self.exact = False   # yourdfpy composes the rotation with trimesh: not redone here
        return pose

def _geometry(element: Any) -> LiteGeometry:
    child = element[0]   # yourdfpy reads the first child (None or childless: it raises)
    if child.tag == "box":
        size = child.attrib["size"].replace(",", " ").split()
        return LiteGeometry(box=LiteBox(size=np.array(size, dtype=np.float64)))
    if child.tag == "cylinder":
        float(child.attrib["radius"]), float(child.attrib["length"])
    elif child.tag == "sphere":
        float(child.attrib["radius"])
    elif child.tag == "mesh":
        scale = child.get("scale")
        if scale is not None:
            list(map(float, scale.replace(",", " ").split()))
    else:
        raise ValueError(f"Unknown tag: {child.tag}")
    return LiteGeometry()


def _material(element: Any) -> None:
    if element is None:
        return
    color = element.find("color")
    if color is not None:
        list(map(float, color.get("rgba", default="1 1 1 1").split()))


def _link(element: Any, read: _Reader) -> LiteLink:
    name = element.attrib["name"]
    inertial = None
    found = element.find("inertial")
    if found is not None:
        origin = read.origin(found.find("origin"))
        inertia = None
        x = found.find("inertia")
        if x is not None:
            inertia = np.array([
                [x.get("ixx", default=1.0), x.get("ixy", default=0.0), x.get("ixz", default=0.0)],
                [x.get("ixy", default=0.0), x.get("iyy", default=1.0), x.get("iyz", default=0.0)],
                [x.get("ixz", default=0.0), x.get("iyz", default=0.0), x.get("izz", default=1.0)],
            ], dtype=np.float64)
        mass_element = found.find("mass")
        mass = None if mass_element is None else _float(mass_element.get("value", default=0.0))
        inertial = LiteInertial(origin=origin, mass=mass, inertia=inertia)
    visuals = []
    for visual in element.findall("visual"):
        geometry = _geometry(visual.find("geometry"))
        read.origin(visual.find("origin"), kept=False)
        _material(visual.find("material"))
        visuals.append(LiteVisual(geometry=geometry))
    for collision in element.findall("collision"):
        _geometry(collision.find("geometry"))
        read.origin(collision.find("origin"), kept=False)
    return LiteLink(name=name, inertial=inertial, visuals=visuals)


def _joint(element: Any, read: _Reader) -> LiteJoint:
    name = element.attrib["name"]
    kind = element.get("type", default=None)
    parent = element.find("parent").get("link")
    child = element.find("child").get("link")
    origin = read.origin(element.find("origin"))
    axis_element = element.find("axis")
    axis = (np.array([1.0, 0, 0]) if axis_element is None else
            np.array(list(map(float, axis_element.get("xyz", "1 0 0").split()))))
    found = element.find("limit")
    limit = None if found is None else LiteLimit(
        effort=_float(found.get("effort")), velocity=_float(found.get("velocity")),
        lower=_float(found.get("lower")), upper=_float(found.get("upper")))
    found = element.find("dynamics")
    dynamics = None if found is None else LiteDynamics(damping=found.get("damping"),
                                                      friction=found.get("friction"))
    found = element.find("mimic")
    mimic = None
    if found is not None:
        _float(found.get("multiplier", 1.0)), _float(found.get("offset", 0.0))
        mimic = LiteMimic(joint=found.get("joint"))
    for tag, names in (("calibration", ("rising", "falling")),
                       ("safety_controller", ("soft_lower_limit", "soft_upper_limit",
                                              "k_position", "k_velocity"))):
        found_extra = element.find(tag)
        if found_extra is not None:
            for attr in names:
                _float(found_extra.get(attr))
    return LiteJoint(name=name, type=kind, parent=parent, child=child, origin=origin, axis=axis,
                     limit=limit, dynamics=dynamics, mimic=mimic)


def _read(urdf: UrdfText) -> tuple[LiteRobot, bool] | None:
    """The reading and whether every pose in it is yourdfpy's; ``None`` when unsure."""
    root = urdf.root
    read = _Reader()
    try:
        name = root.attrib["name"]
        links = [_link(element, read) for element in root.findall("link")]
        joints = [_joint(element, read) for element in root.findall("joint")]
        for element in root.findall("material"):
            _material(element)
    except Exception:   # yourdfpy raises here too, or an origin not computed here: ask it
        return None
    return LiteRobot(name=name, links=links, joints=joints), read.exact


def lite_robot(urdf: UrdfText) -> LiteRobot | None:
    """The model yourdfpy makes of ``urdf`` (the parts urdfdyn reads), or ``None``: ask yourdfpy.

    Args:
        urdf: a screened, strictly parsed URDF.

    Returns:
        The robot as yourdfpy reads it; ``None`` when yourdfpy would reject the file or when an
        ``<origin>`` is rotated, non-finite or not three numbers (see the module doc).
    """
    found = _read(urdf)
    return found[0] if found is not None and found[1] else None


def yourdfpy_reads(urdf: UrdfText) -> bool:
    """True when yourdfpy surely reads ``urdf`` without error (rotated origins included).

    False means "not sure": ask yourdfpy (it may still read the file).
    """
    return _read(urdf) is not None


def robot_model(urdf: UrdfText) -> Any:
    """The ``Robot`` yourdfpy makes of ``urdf``: :func:`lite_robot`'s, else yourdfpy's own.

    Raises:
        InvalidUrdf: yourdfpy cannot read the file (its message, as
            :meth:`~urdfdyn.model.urdf_text.UrdfText.to_yourdfpy` gives it).
    """
    lite = lite_robot(urdf)
    return lite if lite is not None else urdf.to_yourdfpy().robot
