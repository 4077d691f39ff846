"""The reference joint-torque regressor: Y(q, dq, ddq) with τ = Y·π (Pinocchio's, batched).

:func:`regressor` wraps ``pinocchio.computeJointTorqueRegressor`` (which takes one state and
Pinocchio's configuration): it takes joint angles (nv numbers per state; continuous joints are
converted to Pinocchio's (cos, sin) by the robot) or Pinocchio configurations (nq), single states
or batches. Its columns follow :func:`~urdfdyn.regressors.parameter_vector.parameters`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInput
from ..model.configuration import as_configuration
from .parameter_vector import body_links

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["regressor", "reference_model", "ReferenceRegressor"]

FloatArray = NDArray[np.float64]


def reference_model(source: Any) -> tuple[Robot, Any]:
    """``(robot, pinocchio model)`` of a Robot or an engine that has one (``PinocchioDynamics``).

    An engine's own model is used (its ``gravity`` option applies); a Robot's model as loaded.

    Raises:
        InvalidInput: ``source`` is neither.
    """
    from ..model.robot import Robot
    if isinstance(source, Robot):
        return source, source.model
    robot = getattr(source, "robot", None)
    if isinstance(robot, Robot):
        return robot, getattr(source, "model", robot.model)
    raise InvalidInput(f"a regressor needs a Robot or a Pinocchio engine, got "
                       f"{type(source).__name__}")


def regressor(source: Any, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
    """Pinocchio's joint-torque regressor Y, with τ = Y(q, dq, ddq) · π.

    Args:
        source: a :class:`~urdfdyn.model.robot.Robot` or a
            :class:`~urdfdyn.engines.pinocchio.PinocchioDynamics` (whose gravity is used).
        q: joint angles [rad or m], shape (..., nv), or Pinocchio configurations (..., nq).
        dq: joint velocities [rad/s], shape (..., nv).
        ddq: joint accelerations [rad/s²], shape (..., nv).

    Returns:
        Y, shape (..., nv, 10·nb) [columns: m, m·c, I entries per body, see
        :mod:`~urdfdyn.regressors.parameter_vector`].

    Raises:
        InvalidInput: shapes that do not match the robot.
        UnsupportedJoint: coupled mimic joints.
    """
    import pinocchio as pin

    robot, model = reference_model(source)
    nb = len(body_links(model))
    Q = as_configuration(robot, q)
    nv = robot.nv
    arrays = []
    for name, value in (("dq", dq), ("ddq", ddq)):
        arr = np.asarray(value, dtype=float)
        if arr.shape[-1:] != (nv,):
            raise InvalidInput(f"{name} must have shape (..., {nv}) for {robot.name}, got "
                               f"{arr.shape}")
        arrays.append(arr)
    try:
        batch = np.broadcast_shapes(Q.shape[:-1], arrays[0].shape[:-1], arrays[1].shape[:-1])
    except ValueError:
        raise InvalidInput(f"q, dq and ddq have batch shapes {Q.shape[:-1]}, "
                           f"{arrays[0].shape[:-1]} and {arrays[1].shape[:-1]} that do not "
                           "broadcast") from None
    Qb = np.broadcast_to(Q, (*batch, robot.nq)).reshape(-1, robot.nq)
    V = np.broadcast_to(arrays[0], (*batch, nv)).reshape(-1, nv)
    A = np.broadcast_to(arrays[1], (*batch, nv)).reshape(-1, nv)
    data = model.createData()
    out = np.empty((len(Qb), nv, 10 * nb))
    for k in range(len(Qb)):
        out[k] = pin.computeJointTorqueRegressor(model, data, Qb[k], V[k], A[k])
    return out.reshape(*batch, nv, 10 * nb)


class ReferenceRegressor:
    """Pinocchio's regressor under the user protocol (``check --regressor`` without a user's).

    Args:
        robot: the robot.
    """

    def __init__(self, robot: Robot):
        self.robot = robot

    def regressor(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """Y for joint angles, shape (..., nv, 10·nb) (see :func:`regressor`)."""
        return regressor(self.robot, q, dq, ddq)
