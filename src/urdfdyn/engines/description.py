"""What a user's engine factory receives for a robot: :class:`RobotDescription`.

``urdfdyn check SOURCE --engine MODULE:ATTR`` calls ``ATTR(description)`` with
:func:`describe_robot`'s result: the :class:`~urdfdyn.model.arm.PlanarArm` of a planar chain, a
:class:`RobotDescription` for any other robot (its docstring spells out the floating-base
convention).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, cast

from ..errors import UrdfDynError
from ..model.arm import PlanarArm
from ..model.robot import Robot

__all__ = ["RobotDescription", "describe_robot"]


@dataclass(eq=False)
class RobotDescription:
    """What a user's engine factory receives for a URDF that is not a urdfdyn planar arm.

    ``urdfdyn check SOURCE --engine MODULE:ATTR`` calls ``ATTR(description)``; a planar-chain URDF
    gives a :class:`~urdfdyn.model.arm.PlanarArm` instead (``links[i].mass``, ``.length``, ...).

    **A floating base** (``floating_base`` True: a free-flyer root joint ``root_joint``, first in
    the model) follows Pinocchio's convention: its six velocities ``dq[:6]`` are ``(vx, vy, vz,
    wx, wy, wz)``, the spatial velocity of the root link's frame expressed in that frame, linear
    part first (accelerations and generalized forces alike: ``tau[:6]`` is the force and torque
    on the root link in its frame). The engine's ``q`` is urdfdyn's nv angles (the base's six are
    the tangent vector ξ with ``q_pin = pinocchio.integrate(model, neutral, ξ)``) unless the
    engine (its class or the object the factory returns) has ``accepts_configuration = True``:
    then every ``q`` it receives is Pinocchio's configuration, nq numbers ``(x, y, z, qx, qy, qz,
    qw, joints...)`` (the root link's origin in the world and its orientation as a unit
    quaternion, x y z w; continuous joints as (cos θ, sin θ)), and
    :func:`~urdfdyn.engines.base_conventions.base_pose` gives the position and rotation matrix.
    An engine derived in another convention (world-frame velocities as in Drake or MuJoCo) is
    wrapped with :func:`urdfdyn.in_base_convention`.

    Attributes:
        robot: the loaded :class:`~urdfdyn.model.robot.Robot` (``robot.model``: Pinocchio's).
        urdf: the URDF as yourdfpy's data model (``urdf.robot.links``, ``urdf.robot.joints``:
            each joint's ``type``, ``parent``, ``child``, ``origin`` (4×4), ``axis``; each link's
            ``inertial.mass``, ``.inertia`` (3×3 about the COM), ``.origin`` (4×4)).
        joint_names: one name per velocity, in the reference's order (the joint names; a free
            flyer's six are ``root_joint.vx`` ... ``root_joint.wz``); the engine's arrays use this
            order, or the engine sets its own ``joint_names``, mapped by name.
        n_dof: number of joint velocities (nv).
        gravity: magnitude of gravity along −z [m/s²].
        floating_base: whether the robot has a free-flyer root joint (its first 6 velocities).
        nq: the size of Pinocchio's configuration (nq = n_dof + 1 with a free flyer).
        source: what was loaded (a path or an example-robot-data name).
    """

    robot: Any
    urdf: Any
    joint_names: tuple[str, ...]
    n_dof: int
    gravity: float = 9.81
    floating_base: bool = False
    source: str = field(default="")
    nq: int = 0

    def __post_init__(self) -> None:
        if not self.nq:
            self.nq = int(getattr(self.robot, "nq", self.n_dof))

    def base_pose(self, q: Any) -> tuple[Any, Any]:
        """The root link's position [m] (..., 3) and rotation matrix (..., 3, 3) for states q.

        ``q`` is what the engine receives: nv angles or (``accepts_configuration``) Pinocchio's
        nq configuration. See :func:`urdfdyn.engines.base_conventions.base_pose`.
        """
        from .base_conventions import base_pose
        return base_pose(self.robot, q)

    def __repr__(self) -> str:
        return (f"RobotDescription({self.robot.name!r}, n_dof={self.n_dof}, "
                f"floating_base={self.floating_base})")


def describe_robot(robot: Robot, gravity: float = 9.81) -> PlanarArm | RobotDescription:
    """The description a factory receives for ``robot``.

    The :class:`~urdfdyn.model.arm.PlanarArm` for a planar chain, else a
    :class:`RobotDescription`.
    """
    if not robot.floating_base:
        try:
            # from_urdf reads a UrdfText too (its annotation names paths only)
            return PlanarArm.from_urdf(cast(Any, robot.urdf), gravity=gravity)
        except UrdfDynError:
            pass
    return RobotDescription(robot=robot, urdf=robot.urdf.to_yourdfpy(),
                            joint_names=tuple(robot.dof_names), n_dof=int(robot.nv),
                            gravity=float(gravity), floating_base=bool(robot.floating_base),
                            source=str(robot.source))
