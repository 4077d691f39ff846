"""What the detectors read from a URDF: links (mass, tensor, inertial frame, geometry) and joints.

Read from the parsed ``<robot>`` element (lxml) with 1-based source lines, so every finding can
name the line at fault; also the user's own ``<mujoco>`` element (the ``<compiler>`` and
``<option>`` settings MuJoCo's URDF importer reads) and the rigid groups of links (links joined
by fixed joints move as one body).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["LinkFacts", "JointFacts", "UrdfFacts", "read_facts", "read_mujoco", "WORLD"]

#: The rigid group of links welded to the world (a fixed base's root and its fixed children).
WORLD = "world"


@dataclass
class LinkFacts:
    """One ``<link>`` as the detectors need it (SI units; lines 1-based)."""

    name: str
    line: int
    inertial_line: int | None = None
    mass: float = 0.0
    mass_line: int | None = None
    inertia: np.ndarray | None = None        # (3, 3) about the COM, in the inertial frame
    inertia_line: int | None = None
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    origin_line: int | None = None
    collisions: int = 0
    visuals: int = 0
    meshes: int = 0
    collision_meshes: int = 0


@dataclass
class JointFacts:
    """One ``<joint>``: its kind, parent, child and ``<dynamics>``."""

    name: str
    line: int
    kind: str
    parent: str
    child: str
    mimic: str | None = None
    damping: float = 0.0
    friction: float = 0.0
    dynamics_line: int | None = None


@dataclass
class UrdfFacts:
    """What the detectors read from a URDF.

    Attributes:
        links: by name, in file order.
        joints: by name, in file order.
        root: the root link's name.
        floating: whether urdfdyn reads the robot with a floating base.
        coupled: whether urdfdyn couples the mimic joints (``--mimic coupled``).
        rotors: the ``<drake:rotor_inertia>`` of the file's transmissions
            (:class:`~urdfdyn.audit.peers._drake_fix.Rotor`).
        mujoco: the user's ``<mujoco>`` settings, ``"compiler.fusestatic"``,
            ``"option.gravity"``, ``"flag.contact"``, ... -> (value, line); see
            :func:`read_mujoco`.
    """

    links: dict[str, LinkFacts]
    joints: dict[str, JointFacts]
    root: str
    floating: bool
    coupled: bool = False
    mujoco: dict[str, tuple[str, int]] = field(default_factory=dict)
    rotors: tuple[Any, ...] = ()

    def group(self) -> dict[str, str]:
        """Link -> the head of its rigid group (the links MuJoCo moves as one weld body).

        The head is the child link of the nearest moving joint above the link (itself
        included), or :data:`WORLD` for a fixed base's root and the links fixed to it (a
        floating root heads its own group).
        """
        parent = {j.child: j for j in self.joints.values()}
        out: dict[str, str] = {}
        for name in self.links:
            link, steps = name, 0
            joint = parent.get(link)
            while joint is not None and joint.kind == "fixed" and steps <= len(parent):
                link, steps = joint.parent, steps + 1
                joint = parent.get(link)
            out[name] = link if joint is not None or self.floating else WORLD
        return out

    def group_parent(self) -> dict[str, str | None]:
        """Group head -> the head of its parent's group.

        ``None`` for :data:`WORLD` and a floating root.
        """
        group = self.group()
        parent = {j.child: j.parent for j in self.joints.values()}
        heads = set(group.values())
        return {h: (group.get(parent[h]) if h in parent else None) for h in heads}


def _floats(text: str | None, n: int) -> tuple[float, ...]:
    """``n`` numbers from an attribute (zeros when absent or unreadable)."""
    try:
        values = tuple(float(v) for v in (text or "").split())
    except ValueError:
        values = ()
    return values if len(values) == n else (0.0,) * n


def _num(text: str | None) -> float:
    try:
        return float(text) if text is not None else 0.0
    except ValueError:
        return 0.0


def _link(el: Any) -> LinkFacts:
    link = LinkFacts(name=el.get("name", ""), line=el.sourceline or 0)
    link.collisions = len(el.findall("collision"))
    link.visuals = len(el.findall("visual"))
    link.collision_meshes = len(el.findall("./collision/geometry/mesh"))
    link.meshes = link.collision_meshes + len(el.findall("./visual/geometry/mesh"))
    inertial = el.find("inertial")
    if inertial is None:
        return link
    link.inertial_line = inertial.sourceline
    mass = inertial.find("mass")
    if mass is not None:
        link.mass, link.mass_line = _num(mass.get("value")), mass.sourceline
    origin = inertial.find("origin")
    if origin is not None:
        link.origin_line = origin.sourceline
        link.xyz = _floats(origin.get("xyz"), 3)  # type: ignore[assignment]
        link.rpy = _floats(origin.get("rpy"), 3)  # type: ignore[assignment]
    inertia = inertial.find("inertia")
    if inertia is not None:
        v = {k: _num(inertia.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        link.inertia = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                                 [v["ixz"], v["iyz"], v["izz"]]])
        link.inertia_line = inertia.sourceline
    return link


def read_mujoco(root: Any) -> dict[str, tuple[str, int]]:
    """The user's ``<mujoco>`` element as MuJoCo's URDF importer reads it.

    Only the first ``<mujoco>`` child of ``<robot>`` and its first ``<compiler>``, ``<option>``
    and ``<option><flag>`` count (MuJoCo reads no other section of it).

    Returns:
        ``"compiler.ATTR"``, ``"option.ATTR"``, ``"flag.ATTR"`` -> (value, 1-based line).
    """
    out: dict[str, tuple[str, int]] = {}
    ext = root.find("mujoco")
    if ext is None:
        return out
    for tag, el in (("compiler", ext.find("compiler")), ("option", ext.find("option"))):
        if el is None:
            continue
        out.update({f"{tag}.{k}": (str(v), el.sourceline or 0) for k, v in el.attrib.items()})
        flag = el.find("flag") if tag == "option" else None
        if flag is not None:
            out.update({f"flag.{k}": (str(v), flag.sourceline or 0)
                        for k, v in flag.attrib.items()})
    return out


def read_facts(root: Any, floating: bool, *, coupled: bool = False) -> UrdfFacts:
    """The links, joints and root of a parsed ``<robot>`` element.

    Args:
        root: the lxml ``<robot>`` element (``Robot.urdf.root``), with source lines.
        floating: whether urdfdyn reads the robot with a floating base.
        coupled: whether urdfdyn couples the mimic joints.
    """
    from urdfdyn.audit.peers._drake_fix import rotor_inertias

    links = {el.get("name", ""): _link(el) for el in root.findall("link")}
    joints: dict[str, JointFacts] = {}
    for el in root.findall("joint"):
        parent, child = el.find("parent"), el.find("child")
        joint = JointFacts(name=el.get("name", ""), line=el.sourceline or 0,
                           kind=el.get("type", ""),
                           parent="" if parent is None else parent.get("link", ""),
                           child="" if child is None else child.get("link", ""))
        mimic = el.find("mimic")
        if mimic is not None:
            joint.mimic = mimic.get("joint")
        dyn = el.find("dynamics")
        if dyn is not None:
            joint.damping, joint.friction = _num(dyn.get("damping")), _num(dyn.get("friction"))
            joint.dynamics_line = dyn.sourceline
        joints[joint.name] = joint
    children = {j.child for j in joints.values()}
    roots = [name for name in links if name not in children]
    return UrdfFacts(links=links, joints=joints, root=roots[0] if roots else "",
                     floating=floating, coupled=coupled, mujoco=read_mujoco(root),
                     rotors=tuple(rotor_inertias(root)))
