"""Planar arms <-> URDF, through yourdfpy's data model (read: :mod:`urdfdyn.model.urdf_lite`).

Emitted structure (``N`` links)::

    base_link --joint1--> link1 --joint2--> link2 ... --jointN--> linkN --tip_joint (fixed)--> tip

``joint{i}`` sits at the end of ``link{i-1}`` (``origin xyz = (L_{i-1}, 0, 0)``, no rotation),
axis ``(0, -1, 0)``; ``continuous`` without position limits, ``revolute`` with them. The
``tip_joint`` origin carries the last link's length. Each link's inertial origin is at
``(com_ratio·L, 0, 0)`` with a full tensor diag(I/10, I, I): a square-section box of length
``sqrt(12·I/m − 0.6·I/m)`` and side ``sqrt(0.6·I/m)``, which satisfies the triangle inequality
for any positive ``I`` (so the pseudo-inertia is positive definite).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from ..errors import InvalidUrdf, UnsupportedJoint
from .link import Link
from .urdf_lite import robot_model
from .urdf_text import UrdfText, read_urdf
from .urdf_tree import UrdfTree

__all__ = ["arm_to_urdf", "arm_from_urdf_parts", "AXIS", "CROSS_RATIO"]

AXIS = np.array([0.0, -1.0, 0.0])
CROSS_RATIO = 0.1
"""Ixx / Iyy of the emitted tensor (the moment about the link's own long axis)."""

_PALETTE = [
    (0.90, 0.35, 0.20), (0.20, 0.55, 0.90), (0.30, 0.75, 0.35), (0.95, 0.75, 0.15),
    (0.60, 0.35, 0.80), (0.15, 0.75, 0.75), (0.85, 0.30, 0.55), (0.55, 0.55, 0.55),
]
_TOL = 1e-12


def _translation(x: float, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = (x, y, z)
    return pose


def _material(yd, name: str, rgb) -> "object":
    return yd.Material(name=name, color=yd.Color(rgba=np.array([*rgb, 1.0])))


class ArmLike(Protocol):
    """What :func:`arm_to_urdf` reads of an arm (a :class:`~urdfdyn.model.arm.PlanarArm`)."""

    @property
    def name(self) -> str: ...

    @property
    def links(self) -> Sequence[Link]: ...

    @property
    def gravity(self) -> float: ...


def arm_to_urdf(arm: ArmLike) -> str:
    """URDF text of ``arm`` (deterministic: the same arm always gives the same bytes).

    Args:
        arm: a validated arm (its ``name``, ``links`` and ``gravity`` [m/s²] are read).
    """
    import yourdfpy as yd
    from lxml import etree

    grey = _material(yd, "base_grey", (0.35, 0.35, 0.38))
    joint_grey = _material(yd, "joint_grey", (0.15, 0.15, 0.18))
    base_size = 2.2 * arm.links[0].radius
    links = [yd.Link(name="base_link", visuals=[yd.Visual(
        name="base_visual", origin=_translation(0.0, 0.0, -base_size / 2),
        geometry=yd.Geometry(box=yd.Box(size=np.array([base_size, base_size, base_size]))),
        material=grey)])]
    joints = []
    materials = [grey, joint_grey]
    parent, offset = "base_link", 0.0
    for i, link in enumerate(arm.links, start=1):
        rgb = _PALETTE[(i - 1) % len(_PALETTE)]
        colour = _material(yd, f"link{i}_colour", rgb)
        materials.append(colour)
        inertia = np.diag([CROSS_RATIO * link.inertia, link.inertia, link.inertia])
        width = 2.0 * link.radius
        visuals = [
            yd.Visual(name=f"link{i}_body", origin=_translation(link.length / 2),
                      geometry=yd.Geometry(box=yd.Box(size=np.array(
                          [link.length, 0.8 * width, width]))), material=colour),
            yd.Visual(name=f"joint{i}_ball", origin=_translation(0.0),
                      geometry=yd.Geometry(sphere=yd.Sphere(radius=1.25 * link.radius)),
                      material=joint_grey),
        ]
        links.append(yd.Link(
            name=f"link{i}",
            inertial=yd.Inertial(origin=_translation(link.com_ratio * link.length),
                                 mass=link.mass, inertia=inertia),
            visuals=visuals,
            collisions=[yd.Collision(name=f"link{i}_collision",
                                     origin=_translation(link.length / 2),
                                     geometry=yd.Geometry(box=yd.Box(size=np.array(
                                         [link.length, 0.8 * width, width]))))]))
        limit = None
        if link.effort is not None or link.velocity is not None or not link.continuous:
            # URDF requires effort and velocity on a <limit>; 0 is unlimited for the readers.
            limit = yd.Limit(effort=link.effort if link.effort is not None else 0.0,
                             velocity=link.velocity if link.velocity is not None else 0.0,
                             lower=link.lower, upper=link.upper)
        dynamics = None
        if link.damping or link.friction:
            dynamics = yd.Dynamics(damping=link.damping, friction=link.friction)
        joints.append(yd.Joint(name=f"joint{i}", type="continuous" if link.continuous
                               else "revolute", parent=parent, child=f"link{i}",
                               origin=_translation(offset), axis=AXIS.copy(), limit=limit,
                               dynamics=dynamics))
        parent, offset = f"link{i}", link.length
    links.append(yd.Link(name="tip"))
    joints.append(yd.Joint(name="tip_joint", type="fixed", parent=parent, child="tip",
                           origin=_translation(offset)))
    urdf = yd.URDF(robot=yd.Robot(name=arm.name, links=links, joints=joints,
                                  materials=materials),
                   build_scene_graph=False, load_meshes=False)
    xml = etree.tostring(urdf.write_xml(), pretty_print=True, xml_declaration=True,
                         encoding="utf-8").decode("utf-8")
    note = (f"<!-- planar arm emitted by urdfdyn: x-z plane, joint axes (0,-1,0), "
            f"gravity -z ({arm.gravity} m/s^2 is not stored in URDF) -->\n")
    head, _, body = xml.partition("\n")
    return f"{head}\n{note}{body}"


def _fail(urdf: UrdfText, message: str, *, joint: str | None = None,
          link: str | None = None, unsupported: bool = False) -> None:
    """Raise "not a urdfdyn planar chain: message" at the joint's (or link's) line."""
    line = (urdf.line_of("joint", joint) if joint else
            urdf.line_of("link", link) if link else None)
    cls = UnsupportedJoint if unsupported else InvalidUrdf
    raise cls(f"not a urdfdyn planar chain: {message}", path=urdf.where, line=line, joint=joint,
              link=link)


def _check_pose(urdf, pose, expected_x: float | None, what: str, joint: str | None):
    pose = np.eye(4) if pose is None else np.asarray(pose, dtype=float)
    if not np.allclose(pose[:3, :3], np.eye(3), atol=_TOL, rtol=0):
        _fail(urdf, f"{what} is rotated; planar chains use no rotation (rpy 0 0 0)", joint=joint)
    x, y, z = pose[:3, 3]
    if abs(y) > _TOL or abs(z) > _TOL:
        _fail(urdf, f"{what} is offset off the link's x axis (y={y}, z={z})", joint=joint)
    if expected_x is not None and abs(x - expected_x) > _TOL:
        _fail(urdf, f"{what} is at x={x}, expected {expected_x}", joint=joint)
    return x


def arm_from_urdf_parts(source: str | os.PathLike | UrdfText) -> tuple[str, list[Link]]:
    """Recover a planar arm's name and links from a planar-chain URDF (see the module doc).

    :meth:`urdfdyn.model.arm.PlanarArm.from_urdf` builds the arm from them.

    Returns:
        ``(robot name, validated links from the base outwards)``.

    Raises:
        InvalidUrdf: unreadable, unsafe or malformed file, or not a planar chain.
        UnsupportedJoint: a joint that is not revolute/continuous about (0, -1, 0).
    """
    urdf = source if isinstance(source, UrdfText) else read_urdf(source)
    model = robot_model(urdf)   # yourdfpy's reading, without importing it where it can
    link_map = {link.name: link for link in model.links}
    joint_map = {joint.name: joint for joint in model.joints}
    tree = UrdfTree.build(link_map, ((j.name, j.parent, j.child) for j in model.joints))
    if len(tree.roots) != 1:
        _fail(urdf, f"expected one root link, found {len(tree.roots)}: "
                    f"{', '.join(tree.roots) or 'none'}")
    current = tree.roots[0]
    chain: list = []   # yourdfpy Joints, base to tip
    while True:
        out = [joint_map[e.joint] for e in tree.children(current)]
        if len(out) > 1:
            _fail(urdf, f"link {current!r} has {len(out)} child joints "
                        f"({', '.join(j.name for j in out)}); a planar chain has one",
                  joint=out[1].name, link=current)
        if not out or out[0].child in {j.child for j in chain}:
            break
        chain.append(out[0])
        current = out[0].child
    movable = [j for j in chain if j.type != "fixed"]
    if not movable:
        _fail(urdf, "no revolute or continuous joint found")
    for j in chain:
        if j.type not in ("revolute", "continuous", "fixed"):
            _fail(urdf, f"joint {j.name!r} is {j.type!r}; planar arms use revolute or "
                        "continuous joints (and a fixed tip joint)", joint=j.name,
                  unsupported=True)
    if chain[0].type == "fixed" or chain[-1].type != "fixed":
        bad = chain[0] if chain[0].type == "fixed" else chain[-1]
        _fail(urdf, "expected base_link -> revolute/continuous joints -> one fixed tip joint, "
                    f"but joint {bad.name!r} breaks that order", joint=bad.name)
    if any(j.type == "fixed" for j in chain[:-1]):
        bad = next(j for j in chain[:-1] if j.type == "fixed")
        _fail(urdf, f"fixed joint {bad.name!r} inside the chain; only the tip joint may be fixed",
              joint=bad.name, unsupported=True)
    _check_pose(urdf, chain[0].origin, 0.0, f"joint {chain[0].name!r} origin", chain[0].name)
    links = []
    for k, joint in enumerate(movable):
        axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
        if not np.allclose(axis, AXIS, atol=_TOL, rtol=0):
            shown = ", ".join(f"{x:g}" for x in axis)
            _fail(urdf, f"joint {joint.name!r} axis is ({shown}); planar arms use (0, -1, 0)",
                  joint=joint.name, unsupported=True)
        if joint.mimic is not None:
            _fail(urdf, f"joint {joint.name!r} is a mimic joint", joint=joint.name,
                  unsupported=True)
        nxt = chain[k + 1]
        length = _check_pose(urdf, nxt.origin, None, f"joint {nxt.name!r} origin", nxt.name)
        body = link_map[joint.child]
        if body.inertial is None or body.inertial.mass is None:
            _fail(urdf, f"link {body.name!r} (child of {joint.name!r}) has no <inertial>",
                  joint=joint.name, link=body.name)
        com_x = _check_pose(urdf, body.inertial.origin, None,
                            f"link {body.name!r} inertial origin", joint.name)
        tensor = np.asarray(body.inertial.inertia, dtype=float)
        limit, dyn = joint.limit, joint.dynamics
        lower = upper = None
        if joint.type == "revolute":
            if limit is None or limit.lower is None or limit.upper is None:
                _fail(urdf, f"revolute joint {joint.name!r} needs <limit lower= upper=>",
                      joint=joint.name)
            lower, upper = limit.lower, limit.upper
        effort = limit.effort if limit is not None and limit.effort else None
        velocity = limit.velocity if limit is not None and limit.velocity else None
        try:
            links.append(Link(
                mass=body.inertial.mass, length=length, inertia=tensor[1, 1],
                com_ratio=com_x / length if length > 0 else float("nan"),
                lower=lower, upper=upper, effort=effort, velocity=velocity,
                damping=(dyn.damping or 0.0) if dyn is not None else 0.0,
                friction=(dyn.friction or 0.0) if dyn is not None else 0.0,
                radius=_visual_radius(body)).validated(k))
        except Exception as exc:
            _fail(urdf, f"link {body.name!r} (joint {joint.name!r}): {exc}", joint=joint.name,
                  link=body.name)
    return model.name, links


def _visual_radius(body) -> float:
    for visual in body.visuals:
        if visual.geometry is not None and visual.geometry.box is not None:
            return float(visual.geometry.box.size[2]) / 2.0
    return Link.radius
