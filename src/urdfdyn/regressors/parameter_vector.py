"""The inertial parameter vector π of a robot and its names, in Pinocchio's regressor layout.

Each moving body (one per Pinocchio joint: the joint's child link, with the links fixed to it
merged in, as Pinocchio merges them) has ten parameters, in Pinocchio's order
(``pinocchio.Inertia.toDynamicParameters``)::

    m, m·c_x, m·c_y, m·c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz

* ``m`` is the body's mass [kg]; ``c`` its centre of mass in the joint's frame [m];
* the ``I`` entries are the entries of the 3×3 inertia tensor about the joint frame's origin
  (not about the centre of mass: ``I_O = I_C + m (‖c‖² 1 − c cᵀ)``) in the joint's frame
  [kg·m²]; ``I_xy`` is the tensor's entry (1, 2), as in the URDF's ``ixy``, not its negative.

Names (:attr:`ParameterVector.names`), the vocabulary of a user's ``parameter_names``:
``m_<link>``, ``mcx_<link>``, ``mcy_<link>``, ``mcz_<link>``, ``Ixx_<link>``, ``Ixy_<link>``,
``Iyy_<link>``, ``Ixz_<link>``, ``Iyz_<link>``, ``Izz_<link>``, where ``<link>`` is the link the
joint moves (for UR5's ``elbow_joint``: ``forearm_link``). Labels (:attr:`ParameterVector.labels`)
are the same in textbook form, numbered by joint: ``m3``, ``m3·c3x``, ..., ``I3xx``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..errors import UnsupportedJoint

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["KINDS", "ParameterVector", "parameters", "body_links", "label"]

KINDS = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
"""The ten parameter kinds of one body, in Pinocchio's order."""

_LABELS = {"m": "m{i}", "mcx": "m{i}·c{i}x", "mcy": "m{i}·c{i}y", "mcz": "m{i}·c{i}z",
           "Ixx": "I{i}xx", "Ixy": "I{i}xy", "Iyy": "I{i}yy", "Ixz": "I{i}xz", "Iyz": "I{i}yz",
           "Izz": "I{i}zz"}


def label(kind: str, index: int) -> str:
    """The textbook label of parameter ``kind`` of body ``index`` (1-based): ``m2·c2x``."""
    return _LABELS[kind].format(i=index)


@dataclass(frozen=True)
class ParameterVector:
    """A robot's inertial parameters in the regressor's column order.

    Attributes:
        values: π, shape (10·nb,) [kg, kg·m, kg·m²], nb = number of moving bodies.
        names: ``m_<link>``, ``mcx_<link>``, ... (10·nb,).
        labels: ``m1``, ``m1·c1x``, ... (10·nb,).
        links: the moving bodies' link names (nb,).
        joints: the joints that move them (nb,).
    """

    values: NDArray[np.float64]
    names: tuple[str, ...]
    labels: tuple[str, ...]
    links: tuple[str, ...]
    joints: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """The column of parameter ``name``: a name, or a label (``m2·c2x``, or ``m2*c2x``).

        Raises:
            ValueError: neither.
        """
        if name in self.names:
            return self.names.index(name)
        return self.labels.index(name.replace("*", "·"))

    def as_dict(self) -> dict[str, float]:
        """``{name: value}`` in column order."""
        return {n: float(v) for n, v in zip(self.names, self.values, strict=True)}


def body_links(model: object) -> list[tuple[str, str]]:
    """``(joint, link)`` per Pinocchio joint after the universe: the link each joint moves.

    Raises:
        UnsupportedJoint: a coupled mimic joint (Pinocchio's regressor has no columns for it).
    """
    out: list[tuple[str, str]] = []
    names = list(model.names)  # type: ignore[attr-defined]
    frames = list(model.frames)  # type: ignore[attr-defined]
    import pinocchio as pin
    for j in range(1, len(names)):
        joint = model.joints[j]  # type: ignore[attr-defined]
        if "Mimic" in joint.shortname():
            raise UnsupportedJoint(f"joint {names[j]!r} is a coupled mimic joint; the regressor "
                                   "needs independent joints (load with mimic='independent'; "
                                   "the CLI's --mimic independent)",
                                   joint=names[j])
        link = next((f.name for f in frames
                     if f.parentJoint == j and f.type == pin.FrameType.BODY), names[j])
        out.append((names[j], link))
    return out


def parameters(robot: Robot) -> ParameterVector:
    """The robot's inertial parameter vector π, as its URDF gives it (see the module docstring).

    Args:
        robot: a loaded :class:`~urdfdyn.model.robot.Robot`.

    Returns:
        The :class:`ParameterVector`; ``Y(q, dq, ddq) @ p.values`` is the inverse dynamics τ.
    """
    model = robot.model
    bodies = body_links(model)
    values = np.concatenate([np.asarray(model.inertias[j].toDynamicParameters(), dtype=float)
                             for j in range(1, len(bodies) + 1)]) if bodies else np.zeros(0)
    names = tuple(f"{kind}_{link}" for _, link in bodies for kind in KINDS)
    labels = tuple(label(kind, i) for i in range(1, len(bodies) + 1) for kind in KINDS)
    return ParameterVector(values=values, names=names, labels=labels,
                           links=tuple(link for _, link in bodies),
                           joints=tuple(joint for joint, _ in bodies))
