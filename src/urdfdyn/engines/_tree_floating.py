r"""The tree engine's free-flyer root: Pinocchio's configuration and base velocity, read.

Pinocchio's convention (and so urdfdyn's, see :mod:`urdfdyn.model.configuration`): a floating
base's six velocities ``dq[:6] = (vx, vy, vz, wx, wy, wz)`` are the spatial velocity of the root
link's frame in that frame, linear part first; its configuration is the position and the unit
quaternion ``(x, y, z, qx, qy, qz, qw)`` of that frame in the world. The free-flyer joint's motion
subspace is the identity in the root link's frame, so the base body's spatial velocity and
acceleration are ``dq[:6]`` and ``ddq[:6]`` themselves (plus gravity), reordered to Featherstone's
``[ω; v]`` by :data:`FEATHERSTONE`; the force the base needs is ``τ[:6] = (f, n)``, linear first.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidUrdf
from .base import FloatArray

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["FEATHERSTONE", "FreeFlyer", "quaternion_matrix", "root_motion"]

FEATHERSTONE = np.array([3, 4, 5, 0, 1, 2])
"""Index map between Pinocchio's ``(v, ω)`` (linear first) and Featherstone's ``[ω; v]``, both
ways (it is its own inverse): ``featherstone = pinocchio[..., FEATHERSTONE]``."""


def quaternion_matrix(quat: FloatArray) -> FloatArray:
    """Rotation matrices (B, 3, 3) of quaternions (B, 4) in Pinocchio's order (x, y, z, w).

    Eigen's formula (``Quaternion::toRotationMatrix``), which assumes a unit quaternion and does
    not normalise: the same matrix Pinocchio builds from the same numbers.
    """
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    R = np.empty((len(quat), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = 1.0 - (tyy + tzz), txy - twz, txz + twy
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = txy + twz, 1.0 - (txx + tzz), tyz - twx
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = txz - twy, tyz + twx, 1.0 - (txx + tyy)
    return R


class FreeFlyer:
    """Where the tree's joints sit in a floating-base robot's Pinocchio configuration.

    Args:
        robot: the loaded robot (its ``model`` has the free flyer ``root_joint`` first).
        joints: the tree engine's moving joints, in its body order.
        joint_names: the engine's names per velocity (the base's six, then ``joints``).

    Raises:
        InvalidUrdf: the model's velocity order is not the engine's (it would compare the wrong
            joints with each other), or its first joint is not the free flyer.
    """

    def __init__(self, robot: Robot, joints: Sequence[str], joint_names: Sequence[str]):
        model: Any = robot.model
        first = model.joints[1].shortname() if model.njoints > 1 else "no joint"
        if first != "JointModelFreeFlyer":
            raise InvalidUrdf(f"{robot.name}: a floating base needs the free flyer as the model's "
                              f"first joint, found {first}", path=robot.urdf.path)
        if tuple(joint_names) != tuple(robot.dof_names):
            diff = next(i for i, (a, b) in enumerate(zip(joint_names, robot.dof_names, strict=True))
                        if a != b) if len(joint_names) == len(robot.dof_names) else 0
            raise InvalidUrdf(f"{robot.name}: the tree engine's velocity order differs from "
                              f"Pinocchio's at entry {diff} ({tuple(joint_names)[diff:diff + 1]} "
                              f"vs {robot.dof_names[diff:diff + 1]})", path=robot.urdf.path)
        self.robot = robot
        self.nq = int(model.nq)
        index, circle = [], []
        for name in joints:
            joint = model.joints[model.getJointId(name)]
            index.append(joint.idx_q)
            circle.append(joint.nq == 2)   # a continuous joint: (cos θ, sin θ)
        self._index = np.array(index, int)
        self._circle = np.array(circle, bool)

    def split(self, config: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Base rotation (B, 3, 3), base position (B, 3) [m] and joint angles (B, n) [rad or m].

        Args:
            config: Pinocchio configurations, shape (B, nq), already checked (unit quaternions
                and (cos, sin) pairs, see :func:`urdfdyn.model.configuration.as_configuration`).
        """
        R = quaternion_matrix(config[:, 3:7])
        p = config[:, :3]
        angles = config[:, self._index]
        cs = self._index[self._circle]
        angles[:, self._circle] = np.arctan2(config[:, cs + 1], config[:, cs])
        return R, p, angles


def root_motion(V: FloatArray, A: FloatArray, R: FloatArray | None,
                gravity: float) -> tuple[FloatArray, FloatArray]:
    """The base body's spatial velocity and acceleration ``[ω; v]`` (B, 6) each, in its frame.

    Args:
        V: the velocities (B, nv), the base's six first (linear first).
        A: the accelerations (B, nv), alike.
        R: the base rotations (B, 3, 3), needed when ``gravity`` is not 0.
        gravity: the magnitude along −z [m/s²], 0 for none: the base then accelerates
            ``g e_z`` more (the recursion's ``a_0 = −g``), ``Rᵀ g e_z`` in the base frame.
    """
    v0 = V[:, FEATHERSTONE]
    a0 = A[:, FEATHERSTONE]
    if gravity and R is not None:
        a0[:, 3:] += gravity * R[:, 2, :]   # row 2 of R is Rᵀ e_z
    return v0, a0
