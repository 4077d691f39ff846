"""Mimic joints: ``q_mimic = multiplier · q_master + offset`` (URDF ``<mimic>``), two readings.

``"coupled"`` (the default of :func:`urdfdyn.load`): Pinocchio's coupled model
(``buildModelFromXML(..., mimic=True)``); a mimic joint is a ``JointModelMimic`` with no
configuration or velocity of its own (nq = nv = 0; its ``idx_q``/``idx_v`` are its master's), so
nv counts the independent joints only and the mimic joint moves with its master in every
algorithm. ``"independent"``: every mimic joint is an ordinary free joint (Pinocchio's default
build), the URDF's coupling ignored.

Pinocchio 4.1 builds a coupled mimic joint only when both joints are revolute or prismatic (one
configuration number each) and the master comes first in its depth-first joint order; lint
(``bad-mimic``) and :func:`urdfdyn.load` refuse the other cases, naming the joint and its line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import InvalidInput

__all__ = ["MIMIC_CHOICES", "MimicJoint", "check_mimic_choice", "mimic_joints",
           "COUPLABLE"]

MIMIC_CHOICES = ("coupled", "independent")
"""The values of ``load(..., mimic=)`` and of the ``--mimic`` option."""

COUPLABLE = ("revolute", "prismatic")
"""URDF joint types Pinocchio couples (mimic joint and master): one configuration number each (a
continuous joint's (cos, sin) pair is refused by Pinocchio 4.1)."""


@dataclass(frozen=True)
class MimicJoint:
    """One coupled mimic joint: ``q[name] = multiplier · q[master] + offset``.

    Attributes:
        name: the mimic joint.
        master: the joint it follows (the ``<mimic joint=...>``).
        multiplier: the factor (URDF default 1) [unitless, or m/rad, rad/m between kinds].
        offset: the offset (URDF default 0) [rad or m, the mimic joint's unit].
    """

    name: str
    master: str
    multiplier: float
    offset: float

    def describe(self) -> str:
        """``q = -1.5·q_finger + 0.01`` style one-liner."""
        sign = "-" if self.offset < 0 else "+"
        offset = f" {sign} {abs(self.offset):g}" if self.offset else ""
        return f"q = {self.multiplier:g}·q[{self.master}]{offset}"


def check_mimic_choice(mimic: Any) -> str:
    """``mimic`` if it is one of :data:`MIMIC_CHOICES`.

    Raises:
        InvalidInput: any other value (the message lists the choices).
    """
    if not isinstance(mimic, str) or mimic not in MIMIC_CHOICES:
        raise InvalidInput(f"mimic must be one of {', '.join(map(repr, MIMIC_CHOICES))}, got "
                           f"{mimic!r}")
    return mimic


def mimic_joints(model: Any) -> tuple[MimicJoint, ...]:
    """The coupled mimic joints of a ``pinocchio.Model`` (empty for a model built without).

    Read from Pinocchio's own tables (``mimicking_joints``, ``mimicked_joints`` and each
    ``JointModelMimic``'s ``scaling`` and ``offset``), in joint order.
    """
    out = []
    for mimicking, mimicked in zip(model.mimicking_joints, model.mimicked_joints, strict=True):
        joint = model.joints[int(mimicking)].extract()
        out.append(MimicJoint(str(model.names[int(mimicking)]), str(model.names[int(mimicked)]),
                              float(joint.scaling), float(joint.offset)))
    return tuple(out)
