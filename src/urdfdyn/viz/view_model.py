"""What ``urdfdyn view`` draws, as plain data: the kinematic tree, sliders and placed nodes.

:func:`view_model` turns a :class:`urdfdyn.Robot` into a :class:`ViewModel`: one entry per
Pinocchio joint (its placement in its parent joint's frame, its kind and axis, the slider or
mimic master that moves it), one :class:`Slider` per independent joint, and one :class:`ViewNode`
per thing to draw (a visual geometry, a centre of mass, an inertia box, a joint triad or axis),
each fixed in one joint's frame. The page's JavaScript (:mod:`urdfdyn.viz.view_page`) computes
forward kinematics from exactly these numbers::

    oMi = oM(parent) · placement · motion(q)       motion: a rotation about, or a shift along, axis
    node = oMi(joint) · node.placement

so what it shows can be compared with Pinocchio's ``oMg`` (the browser test does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .frames import _node_name

__all__ = ["ViewJoint", "ViewNode", "Slider", "ViewModel", "view_model", "principal_frame",
           "LIMITLESS"]

LIMITLESS = (math.pi, 1.0)
"""Slider half-range of a joint without finite limits: ±π rad (revolute) or ±1 m (prismatic)."""


@dataclass(frozen=True)
class Slider:
    """One slider of a joint [rad or m].

    It runs from ``lower`` to ``upper`` and starts at ``value`` (0, or the nearest limit when 0
    is outside them).
    """

    name: str
    lower: float
    upper: float
    value: float
    unit: str


@dataclass(frozen=True)
class ViewJoint:
    """One Pinocchio joint.

    Attributes:
        name: its name.
        parent: index of the parent joint in :attr:`ViewModel.joints`, -1 for the world.
        placement: its frame in the parent joint's frame at q = 0, (4, 4).
        kind: ``"revolute"``, ``"prismatic"`` or ``"fixed"`` (a multi-DOF joint, held at its
            neutral pose).
        axis: unit axis in its own frame, (3,).
        slider: index of its slider, or ``None``.
        mimic: ``(master slider, multiplier, offset)`` for a coupled mimic joint, else ``None``.
    """

    name: str
    parent: int
    placement: np.ndarray
    kind: str
    axis: np.ndarray
    slider: int | None = None
    mimic: tuple | None = None


@dataclass(frozen=True)
class ViewNode:
    """A meshcat node fixed in one joint's frame.

    ``path``, ``joint`` (-1: the world) and its ``placement`` (4, 4) in that frame; ``what``
    says what it shows (``geometry``, ``com``, ``inertia``, ``joint_frames``, ``joint_axes``)
    and ``name`` of which link or joint.
    """

    path: str
    joint: int
    placement: np.ndarray
    what: str = "geometry"
    name: str = ""


@dataclass(frozen=True)
class ViewModel:
    """Everything the view page moves. ``held`` names the multi-DOF joints held at neutral."""

    joints: list[ViewJoint]
    sliders: list[Slider]
    nodes: list[ViewNode] = field(default_factory=list)
    held: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        """Plain lists for the page's JSON (4×4 matrices row-major)."""
        return {
            "joints": [{"name": j.name, "parent": j.parent, "kind": j.kind,
                        "placement": np.asarray(j.placement, float).ravel().tolist(),
                        "axis": np.asarray(j.axis, float).tolist(), "slider": j.slider,
                        "mimic": list(j.mimic) if j.mimic else None} for j in self.joints],
            "sliders": [{"name": s.name, "lower": s.lower, "upper": s.upper,
                         "value": s.value, "unit": s.unit} for s in self.sliders],
            "nodes": [{"path": n.path, "joint": n.joint, "what": n.what, "name": n.name,
                       "placement": np.asarray(n.placement, float).ravel().tolist()}
                      for n in self.nodes]}

    def values(self) -> np.ndarray:
        """The sliders' start values [rad or m], (number of sliders,)."""
        return np.array([s.value for s in self.sliders], float)


def _urdf_joint(robot, joint: str):
    return next((j for j in robot.urdf.root.iterchildren("joint") if j.get("name") == joint),
                None)


def _urdf_axis(robot, joint: str) -> np.ndarray:
    element = _urdf_joint(robot, joint)
    axis_el = element.find("axis") if element is not None else None
    text = axis_el.get("xyz") if axis_el is not None else None
    axis = np.array([float(x) for x in text.split()] if text else [1.0, 0, 0])
    return axis / (np.linalg.norm(axis) or 1.0)


def _limits(model, joint, kind: str) -> tuple[float, float]:
    half = LIMITLESS[0] if kind == "revolute" else LIMITLESS[1]
    if joint.nq != 1:                    # a continuous joint's (cos, sin)
        return -math.pi, math.pi
    lower = float(model.lowerPositionLimit[joint.idx_q])
    upper = float(model.upperPositionLimit[joint.idx_q])
    if not (math.isfinite(lower) and math.isfinite(upper)) or upper - lower > 1e6 or \
            upper <= lower:
        return -half, half
    return lower, upper


def _joints(robot) -> tuple[list[ViewJoint], list[Slider], list[str]]:
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    mimics = {m.name: m for m in robot.mimic_joints}
    names = list(model.names)
    joints: list[ViewJoint] = []
    sliders: list[Slider] = []
    held: list[str] = []
    slider_of: dict[str, int] = {}
    for i in range(1, model.njoints):
        joint, name = model.joints[i], names[i]
        placement = model.jointPlacements[i].homogeneous
        parent = int(model.parents[i]) - 1
        if name in mimics:
            element = _urdf_joint(robot, name)
            prismatic = element is not None and element.get("type") == "prismatic"
            kind = "prismatic" if prismatic else "revolute"
            m = mimics[name]
            joints.append(ViewJoint(name, parent, placement, kind, _urdf_axis(robot, name),
                                    mimic=(slider_of[m.master], m.multiplier, m.offset)))
            continue
        if joint.nv != 1:
            held.append(f"{name} ({joint.shortname()})")
            joints.append(ViewJoint(name, parent, placement, "fixed", np.array([1.0, 0, 0])))
            continue
        motion = np.asarray(data.joints[i].S, float).ravel()
        angular = np.linalg.norm(motion[3:]) > 0.5
        kind = "revolute" if angular else "prismatic"
        axis = motion[3:] if angular else motion[:3]
        lower, upper = _limits(model, joint, kind)
        slider_of[name] = len(sliders)
        sliders.append(Slider(name, lower, upper, float(min(max(0.0, lower), upper)),
                              "rad" if angular else "m"))
        joints.append(ViewJoint(name, parent, placement, kind, axis / np.linalg.norm(axis),
                                slider=slider_of[name]))
    return joints, sliders, held


def principal_frame(inertia) -> tuple[np.ndarray, np.ndarray]:
    """Principal moments and axes of a symmetric 3×3 inertia.

    Returns (moments ascending (3,), a proper rotation (3, 3) whose columns are the axes).
    """
    moments, axes = np.linalg.eigh(np.asarray(inertia, float))
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1
    return moments, axes


def view_model(robot, node_paths, node_geometry, *, links=(),
               frames: bool = False) -> ViewModel:
    """The :class:`ViewModel` of ``robot`` (its joints at the sliders' start values).

    Args:
        robot: a :class:`urdfdyn.Robot` with its visual geometry.
        node_paths: meshcat path of each visual geometry node (as in
            :class:`~urdfdyn.viz.frames.Frames`).
        node_geometry: index into ``robot.visual_model.geometryObjects`` of each node.
        links: link table rows (``name``, ``mass`` [kg], ``com`` [m], ``inertia`` [kg·m²] in
            link axes, from :class:`~urdfdyn.lint.findings.InspectReport`) whose centre of mass
            and inertia box to place (``/urdfdyn/view/com/<link>``,
            ``/urdfdyn/view/inertia/<link>``, the box in the principal axes).
        frames: also place a triad and an axis per joint (``/urdfdyn/view/joint_frames/<j>``,
            ``/urdfdyn/view/joint_axes/<j>``).
    """
    import pinocchio as pin

    joints, sliders, held = _joints(robot)
    objects = robot.visual_model.geometryObjects
    nodes = [ViewNode(path, int(objects[int(g)].parentJoint) - 1,
                      objects[int(g)].placement.homogeneous)
             for path, g in zip(node_paths, node_geometry, strict=True)]
    model = robot.model
    used: set[str] = set()
    for row in links:
        if not row.get("has_inertial", True) or not row["mass"] > 0 or \
                not model.existFrame(row["name"], pin.BODY):
            continue
        frame = model.frames[model.getFrameId(row["name"], pin.BODY)]
        at = frame.placement.homogeneous.copy()
        com = at @ np.r_[np.asarray(row["com"], float), 1.0]
        place = np.eye(4)
        place[:3, 3] = com[:3]
        name = _node_name(row["name"])
        while name in used:   # two names that sanitise alike stay two nodes
            name += "_"
        used.add(name)
        nodes.append(ViewNode(f"/urdfdyn/view/com/{name}", int(frame.parentJoint) - 1,
                              place.copy(), "com", row["name"]))
        place[:3, :3] = at[:3, :3] @ principal_frame(row["inertia"])[1]
        nodes.append(ViewNode(f"/urdfdyn/view/inertia/{name}", int(frame.parentJoint) - 1,
                              place, "inertia", row["name"]))
    if frames:
        used = set()   # joints have folders of their own
        for index, joint in enumerate(joints):
            if joint.kind == "fixed":
                continue
            name = _node_name(joint.name)
            while name in used:
                name += "_"
            used.add(name)
            for folder in ("joint_frames", "joint_axes"):
                nodes.append(ViewNode(f"/urdfdyn/view/{folder}/{name}",
                                      index, np.eye(4), folder, joint.name))
    return ViewModel(joints, sliders, nodes, held)
