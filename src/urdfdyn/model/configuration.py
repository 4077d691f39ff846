"""States of robots whose joints are not all angles: Pinocchio configurations next to joint angles.

urdfdyn's public API takes joint angles: nv numbers per state (:meth:`Robot.q_from_angles
<urdfdyn.model.robot.Robot.q_from_angles>`; for a free flyer, the six numbers are the tangent
vector that ``pinocchio.integrate`` maps from the neutral pose, linear part first). Where a robot's
configuration is not a vector (a free-flyer base: position and unit quaternion; continuous joints:
(cos θ, sin θ)), its engines also accept Pinocchio's configuration, nq numbers per state: a state
whose last dimension is nq (≠ nv) is a configuration. Simulations of floating-base robots keep
their state this way, so the base's orientation is never passed through a logarithm (whose
precision degrades near a rotation of π).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInput

if TYPE_CHECKING:
    from .robot import Robot

__all__ = ["UNIT_TOLERANCE", "as_configuration", "unit_blocks"]

UNIT_TOLERANCE = 1e-6
"""Largest accepted ``| ‖u‖ − 1 |`` of a configuration's unit blocks (quaternions, (cos, sin)
pairs). Pinocchio's ``integrate`` keeps them unit to ~1e-15; a larger error means the numbers are
not a configuration (for example, a quaternion typed in (w, x, y, z) order is still unit, but
``[0, 0, 0, 0]`` or an unnormalised one is refused, never normalised silently)."""


def unit_blocks(model: object) -> list[tuple[str, int, int]]:
    """The unit-norm blocks of a Pinocchio model's configuration: ``(joint, start, size)``.

    A free flyer's quaternion (4 numbers after its position; Pinocchio's order x, y, z, w), a
    spherical joint's quaternion, a continuous joint's (cos θ, sin θ), a planar joint's
    (cos θ, sin θ).
    """
    out: list[tuple[str, int, int]] = []
    names = model.names  # type: ignore[attr-defined]
    for i, joint in enumerate(model.joints[1:], start=1):  # type: ignore[attr-defined]
        kind = joint.shortname()
        if kind == "JointModelFreeFlyer":
            out.append((names[i], joint.idx_q + 3, 4))
        elif kind == "JointModelSpherical":
            out.append((names[i], joint.idx_q, 4))
        elif kind == "JointModelPlanar":
            out.append((names[i], joint.idx_q + 2, 2))
        elif joint.nq == 2 and joint.nv == 1:
            out.append((names[i], joint.idx_q, 2))
    return out


def as_configuration(robot: Robot, q: ArrayLike, name: str = "q") -> NDArray[np.float64]:
    """Joint angles (..., nv) or a Pinocchio configuration (..., nq) -> configuration (..., nq).

    Args:
        robot: the robot the state belongs to.
        q: joint angles [rad or m], shape (..., nv), or (when nq ≠ nv) Pinocchio's configuration,
            shape (..., nq), whose unit blocks (:func:`unit_blocks`) have norm 1 within
            :data:`UNIT_TOLERANCE`.
        name: the argument's name, for messages.

    Returns:
        Pinocchio's ``q``, shape (..., nq) (a new array; the input is not changed).

    Raises:
        InvalidInput: another last dimension, non-numeric values, or a unit block that is not
            unit (naming the joint).
    """
    try:
        arr = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be numeric, got {type(q).__name__}") from None
    nq, nv = robot.nq, robot.nv
    if arr.ndim and arr.shape[-1] == nv:
        return robot.q_from_angles(arr)
    if not arr.ndim or arr.shape[-1] != nq:
        also = f" or Pinocchio's configuration (..., {nq})" if nq != nv else ""
        raise InvalidInput(f"{name} must be joint angles of shape (..., {nv}){also} for "
                           f"{robot.name}, got {arr.shape}")
    out = np.array(arr)
    model = robot.model
    for joint, start, size in unit_blocks(model):
        norm = np.linalg.norm(out[..., start:start + size], axis=-1)
        bad = ~(np.abs(norm - 1.0) <= UNIT_TOLERANCE) & np.isfinite(norm)
        if bad.any():
            worst = float(np.max(np.abs(norm[bad] - 1.0)))
            what = "quaternion (x, y, z, w)" if size == 4 else "(cos θ, sin θ) pair"
            raise InvalidInput(f"{name}: the {what} of joint {joint!r} (configuration entries "
                               f"{start}..{start + size - 1}) is not unit: | |u| - 1 | = "
                               f"{worst:.3g} > {UNIT_TOLERANCE:g}", joint=joint)
    return out
