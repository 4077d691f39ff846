"""What a URDF says about each link and joint, with the line of every element: :func:`read_props`.

The values are read from urdfdyn's strict lxml tree (line numbers kept) with urdfdom's number
grammar (:func:`urdfdyn.model.urdfdom_numbers.read_numbers`) and urdfdom's defaults: a link
without ``<inertial>`` is massless (mass 0, centre of mass 0, tensor 0; the URDF spec), an
absent ``<origin>`` is the identity, an absent ``<axis>`` is ``1 0 0``, an absent
``<dynamics>`` has damping 0 and friction 0, an absent ``<mimic>`` multiplier is 1 and offset 0.
The file is one :func:`urdfdyn.load` accepted (so every number here is one urdfdom reads).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InvalidUrdf
from ..model.urdf_text import UrdfText
from ..model.urdfdom_numbers import read_numbers

__all__ = ["LinkProps", "JointProps", "UrdfProps", "read_props", "rpy_matrix"]


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw rotation ``Rz(yaw) Ry(pitch) Rx(roll)``, shape (3, 3)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@dataclass
class LinkProps:
    """A link's mass properties in its own frame.

    Attributes:
        name: the link name.
        line: the ``<link>`` line.
        has_inertial: whether the link has an ``<inertial>``.
        mass: [kg].
        com: the centre of mass in the link frame [m], shape (3,).
        inertia: the tensor about the centre of mass, rotated into the link frame
            (``R I Rᵀ`` with ``R`` the inertial ``rpy``) [kg·m²], shape (3, 3).
        lines: per field (``mass``, ``com``, ``inertia``) the line of the element that gives it
            (the ``<link>`` line when the element is absent).
    """

    name: str
    line: int | None
    has_inertial: bool = False
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    lines: dict[str, int | None] = field(default_factory=dict)


@dataclass
class JointProps:
    """A joint as urdfdom reads it.

    Attributes:
        name, type, parent, child: as written.
        line: the ``<joint>`` line.
        origin: the pose of the joint frame in the parent link's frame, shape (4, 4).
        axis: the unit axis in the joint frame, shape (3,) (``1 0 0`` when absent).
        limit: ``lower``, ``upper`` [rad or m], ``velocity`` [rad/s or m/s], ``effort``
            [N·m or N]; a key is absent when the attribute is (no key without ``<limit>``).
        dynamics: ``damping`` [N·m·s/rad], ``friction`` [N·m] (0 when absent).
        mimic: ``joint``, ``multiplier``, ``offset`` (``None`` without ``<mimic>``).
        lines: per field (``type``, ``parent``, ``child``, ``origin``, ``axis``, ``limit``,
            ``dynamics``, ``mimic``) the line of its element (the ``<joint>`` line when absent).
    """

    name: str
    line: int | None
    type: str = ""
    parent: str = ""
    child: str = ""
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    limit: dict[str, float] = field(default_factory=dict)
    dynamics: dict[str, float] = field(default_factory=dict)
    mimic: dict[str, Any] | None = None
    lines: dict[str, int | None] = field(default_factory=dict)


@dataclass
class UrdfProps:
    """Every link and joint of one URDF, by name (file order kept).

    Attributes:
        where: the file name for messages.
        links: link name -> :class:`LinkProps`.
        joints: joint name -> :class:`JointProps`.
    """

    where: str
    links: dict[str, LinkProps]
    joints: dict[str, JointProps]


class _Reader:
    def __init__(self, urdf: UrdfText):
        self.urdf = urdf

    def numbers(self, element: Any, attr: str, count: int, default: list[float]) -> np.ndarray:
        if element is None or element.get(attr) is None:
            return np.array(default, float)
        text = self.urdf.raw_value(attr, element.get(attr))
        values, reason = read_numbers(text, count)
        if values is None:   # load() refuses these first; a safety net with the line
            raise InvalidUrdf(f"<{element.tag} {attr}={text!r}>: {reason}",
                              path=self.urdf.where, line=element.sourceline)
        return np.array(values, float)

    def number(self, element: Any, attr: str, default: float) -> float:
        return float(self.numbers(element, attr, 1, [default])[0])

    def origin(self, element: Any) -> np.ndarray:
        pose = np.eye(4)
        pose[:3, :3] = rpy_matrix(self.numbers(element, "rpy", 3, [0.0, 0.0, 0.0]))
        pose[:3, 3] = self.numbers(element, "xyz", 3, [0.0, 0.0, 0.0])
        return pose


def _line(element: Any, fallback: int | None) -> int | None:
    return fallback if element is None else element.sourceline


def _link(read: _Reader, el: Any) -> LinkProps:
    props = LinkProps(name=el.get("name"), line=el.sourceline)
    inertial = el.find("inertial")
    props.lines = {"mass": props.line, "com": props.line, "inertia": props.line}
    if inertial is None:
        return props
    props.has_inertial = True
    origin, mass, tensor = inertial.find("origin"), inertial.find("mass"), inertial.find("inertia")
    props.mass = read.number(mass, "value", 0.0)
    pose = read.origin(origin)
    props.com = pose[:3, 3].copy()
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    xx, xy, xz, yy, yz, zz = (read.number(tensor, n, 0.0) for n in names)
    local = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    rotation = pose[:3, :3]
    props.inertia = rotation @ local @ rotation.T
    props.lines = {"mass": _line(mass, inertial.sourceline),
                   "com": _line(origin, inertial.sourceline),
                   "inertia": _line(tensor, inertial.sourceline)}
    return props


def _joint(read: _Reader, el: Any) -> JointProps:
    line = el.sourceline
    parent, child = el.find("parent"), el.find("child")
    props = JointProps(name=el.get("name"), line=line, type=el.get("type") or "",
                       parent=parent.get("link") if parent is not None else "",
                       child=child.get("link") if child is not None else "")
    origin, axis, limit = el.find("origin"), el.find("axis"), el.find("limit")
    dynamics, mimic = el.find("dynamics"), el.find("mimic")
    props.origin = read.origin(origin)
    raw_axis = read.numbers(axis, "xyz", 3, [1.0, 0.0, 0.0])
    norm = float(np.linalg.norm(raw_axis))
    props.axis = raw_axis / norm if norm > 0 else raw_axis
    if limit is not None:
        keys = ("lower", "upper", "velocity", "effort")
        props.limit = {k: read.number(limit, k, 0.0) for k in keys if limit.get(k) is not None}
    props.dynamics = {k: read.number(dynamics, k, 0.0) for k in ("damping", "friction")}
    if mimic is not None:
        props.mimic = {"joint": mimic.get("joint"),
                       "multiplier": read.number(mimic, "multiplier", 1.0),
                       "offset": read.number(mimic, "offset", 0.0)}
    props.lines = {"type": line, "parent": _line(parent, line), "child": _line(child, line),
                   "origin": _line(origin, line), "axis": _line(axis, line),
                   "limit": _line(limit, line), "dynamics": _line(dynamics, line),
                   "mimic": _line(mimic, line)}
    return props


def read_props(urdf: UrdfText) -> UrdfProps:
    """Every named link and joint of ``urdf`` with its values and lines (see the module doc).

    Raises:
        InvalidUrdf: a number urdfdom would not read (``load`` refuses such a file first).
    """
    read = _Reader(urdf)
    links = {el.get("name"): _link(read, el) for el in urdf.root.iterchildren("link")
             if el.get("name")}
    joints = {el.get("name"): _joint(read, el) for el in urdf.root.iterchildren("joint")
              if el.get("name")}
    return UrdfProps(where=urdf.where, links=links, joints=joints)
