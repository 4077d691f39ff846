"""Reading a URDF (as yourdfpy parses it) into the tree engine's bodies, inertias and limits.

Every revolute, continuous or prismatic joint moves one :class:`TreeBody`; links attached by fixed
joints are merged into the body of their nearest moving ancestor; links fixed to the root are the
static base, or, for a floating base, the base body (``base``, moved by the free-flyer joint).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidUrdf, UnsupportedJoint
from ..model.urdf_tree import UrdfTree
from ._spatial import spatial_inertia
from .base import FloatArray, JointLimits

if TYPE_CHECKING:
    from ..model.robot import Robot
    from ..model.urdf_text import UrdfText

__all__ = ["TreeBody", "TreeBuilder", "urdf_model", "MOVING"]

MOVING = ("revolute", "continuous", "prismatic")
_MOVING = MOVING


class TreeBody:
    """One moving body of the tree (a moving joint and every link fixed to its child link).

    Attributes:
        joint: the moving joint's name (``"root_joint"`` for a floating base).
        kind: ``"revolute"``, ``"continuous"`` or ``"prismatic"``; the base is ``"free-flyer"``
            (a floating base) or ``"static"`` (a fixed one, whose inertia is not read).
        parent: index of the parent body, ``-1`` for the base.
        rotation, translation: the joint frame in the parent body's frame at q = 0 (3×3, 3) [m].
        axis: unit joint axis in the joint (= body) frame.
        inertia: 6×6 spatial inertia of the merged links about the body origin.
        mass, com: mass [kg] and centre of mass in the body frame [m].
        links: the URDF links merged into this body.
    """

    def __init__(self, joint: str, kind: str, parent: int, rotation: FloatArray,
                 translation: FloatArray, axis: FloatArray):
        self.joint, self.kind, self.parent = joint, kind, parent
        self.rotation, self.translation, self.axis = rotation, translation, axis
        self.inertia = np.zeros((6, 6))
        self.links: list[str] = []
        revolute = kind != "prismatic"
        self.S = np.concatenate([axis, np.zeros(3)] if revolute else [np.zeros(3), axis])

    @property
    def mass(self) -> float:
        return float(self.inertia[5, 5])

    @property
    def com(self) -> FloatArray:
        m = self.mass
        if m <= 0:
            return np.zeros(3)
        cx = self.inertia[:3, 3:] / m
        return np.array([cx[2, 1], cx[0, 2], cx[1, 0]])


def urdf_model(source: Any) -> tuple[Any, UrdfText, Robot | None]:
    """(yourdfpy URDF, where-string, Robot-or-None) from a Robot, path, name or UrdfText."""
    from ..model.robot import Robot, load
    from ..model.urdf_text import UrdfText

    if isinstance(source, UrdfText):
        return source.to_yourdfpy(), source, None
    robot = source if isinstance(source, Robot) else load(source, geometry=False)
    return robot.urdf.to_yourdfpy(), robot.urdf, robot


def _frame(matrix: Any) -> tuple[FloatArray, FloatArray]:
    T = np.eye(4) if matrix is None else np.asarray(matrix, dtype=float)
    return T[:3, :3].copy(), T[:3, 3].copy()


class TreeBuilder:
    """The URDF-reading half of :class:`~urdfdyn.engines.tree.TreeDynamics`.

    Sets ``root``, ``bodies``, ``base`` (the links fixed to the root; their inertia is read for a
    floating base only), ``base_links`` and the joints by name.
    """

    bodies: list[TreeBody]
    n_dof: int
    _offset: int   # velocities before the first body's: 6 for a floating base, else 0

    def _build(self, robot: Any, mimic: str, floating: bool = False) -> None:
        joints = {j.name: j for j in robot.joints}
        self._joints = joints
        links = {link.name: link for link in robot.links}
        tree = UrdfTree.build(links, ((j.name, j.parent, j.child) for j in robot.joints))
        for edge, first in tree.conflicts[:1]:
            raise InvalidUrdf(f"link {edge.child!r} is the child of two joints "
                              f"({first!r}, {edge.joint!r})", link=edge.child, joint=edge.joint)
        if len(tree.roots) != 1:
            raise InvalidUrdf(f"the tree engine needs exactly one root link, found "
                              f"{len(tree.roots)}: {', '.join(tree.roots) or 'none (a loop)'}")
        self.root = tree.roots[0]
        self.bodies: list[TreeBody] = []
        self.base_links: list[str] = []
        self.base = TreeBody("root_joint" if floating else "", "free-flyer" if floating else
                             "static", -1, np.eye(3), np.zeros(3), np.zeros(3))
        # depth first, children in joint-name order; an item is (link, body index, the link
        # frame in that body's frame, or a moving joint still to create in the parent body)
        stack = [(self.root, -1, np.eye(3), np.zeros(3), None)]
        visited = set()
        while stack:
            link_name, body, R, t, joint = stack.pop()
            if joint is not None:
                axis = np.array([1.0, 0.0, 0.0]) if joint.axis is None else np.asarray(
                    joint.axis, float)
                norm = float(np.linalg.norm(axis))
                if not np.isfinite(norm) or norm == 0.0:
                    raise InvalidUrdf(f"joint {joint.name!r} has axis {axis.tolist()}, which "
                                      "has no direction", joint=joint.name)
                self.bodies.append(TreeBody(joint.name, joint.type, body, R, t, axis / norm))
                body, R, t = len(self.bodies) - 1, np.eye(3), np.zeros(3)
            if link_name in visited:
                raise InvalidUrdf(f"link {link_name!r} is reached twice (a loop)",
                                  link=link_name)
            visited.add(link_name)
            link = links.get(link_name)
            if link is None:
                raise InvalidUrdf(f"a joint refers to link {link_name!r}, which is not defined",
                                  link=link_name)
            if body < 0:
                self.base_links.append(link_name)
                if floating:   # a fixed base's inertia moves nowhere: not read (nor checked)
                    self._add_inertia(self.base, link, R, t)
                else:
                    self.base.links.append(link_name)
            else:
                self._add_inertia(self.bodies[body], link, R, t)
            pending = []
            for j in (robot.joints[e.index] for e in tree.children(link_name)):
                Rj, tj = _frame(j.origin)
                if not (np.all(np.isfinite(Rj)) and np.all(np.isfinite(tj))):
                    raise InvalidUrdf(f"joint {j.name!r} has a non-finite origin", joint=j.name)
                Rc, tc = R @ Rj, R @ tj + t
                if j.type == "fixed":
                    pending.append((j.child, body, Rc, tc, None))
                    continue
                if j.type not in _MOVING:
                    raise UnsupportedJoint(f"joint {j.name!r} is of type {j.type!r}; the tree "
                                           f"engine handles {', '.join(_MOVING)} and fixed joints",
                                           joint=j.name)
                if j.mimic is not None and mimic == "error":
                    raise UnsupportedJoint(f"joint {j.name!r} mimics {j.mimic.joint!r}; "
                                           "TreeDynamics(mimic='error') refuses mimic joints "
                                           "(mimic=None, the default, reads them as the "
                                           "robot was loaded; 'coupled' couples them, "
                                           "'independent' frees them)",
                                           joint=j.name)
                pending.append((j.child, body, Rc, tc, j))
            stack.extend(reversed(pending))
        # depth-first order with children by joint name (as urdfdom/Pinocchio); parents come first
        for b in (*self.bodies, self.base):
            b.inertia = 0.5 * (b.inertia + b.inertia.T)

    def mimic_relations(self) -> dict[str, tuple[str, float, float]]:
        """``{mimic joint: (master, multiplier, offset)}`` of the moving joints.

        As yourdfpy reads their ``<mimic>`` (URDF defaults 1 and 0); see
        :mod:`urdfdyn.engines._mimic`.
        """
        out = {}
        for b in self.bodies:
            m = self._joints[b.joint].mimic
            if m is not None:
                out[b.joint] = (str(m.joint), 1.0 if m.multiplier is None else float(m.multiplier),
                                0.0 if m.offset is None else float(m.offset))
        return out

    @staticmethod
    def _add_inertia(body: TreeBody, link: Any, R: FloatArray, t: FloatArray) -> None:
        """Add ``link``'s inertia (its frame at (R, t) in the body frame) to ``body``."""
        body.links.append(link.name)
        inertial = link.inertial
        if inertial is None:
            return
        mass = 0.0 if inertial.mass is None else float(inertial.mass)
        Ic = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, float)
        Ri, ti = _frame(inertial.origin)
        if not all(np.all(np.isfinite(x)) for x in (mass, Ic, Ri, ti)):
            raise InvalidUrdf(f"link {link.name!r} has a non-finite number (NaN or inf) in its "
                              "<inertial>", link=link.name)
        Rb = R @ Ri                       # inertia axes in the body frame
        com = R @ ti + t                  # COM in the body frame
        body.inertia = body.inertia + spatial_inertia(mass, com, Rb @ Ic @ Rb.T)

    def _read_limits(self) -> JointLimits:
        n = self.n_dof
        out = JointLimits.unlimited(n).as_dict()
        out = {key: np.array(value) for key, value in out.items()}
        for i, b in enumerate(self.bodies, start=self._offset):
            joint = self._joints[b.joint]
            limit, dynamics = joint.limit, joint.dynamics
            if limit is not None:
                # the URDF spec's defaults (urdfdom's too): a missing lower or upper is 0
                low = getattr(limit, "lower", None)
                up = getattr(limit, "upper", None)
                low, up = float(low or 0.0), float(up or 0.0)
                if b.kind != "continuous" and low < up:
                    out["lower"][i], out["upper"][i] = low, up
                for key in ("velocity", "effort"):
                    value = getattr(limit, key, None)
                    if value is not None and np.isfinite(float(value)) and float(value) > 0:
                        out[key][i] = float(value)
            if dynamics is not None:
                out["damping"][i] = float(getattr(dynamics, "damping", None) or 0.0)
                out["friction"][i] = float(getattr(dynamics, "friction", None) or 0.0)
        return JointLimits(**out)
