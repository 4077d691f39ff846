r"""Pinocchio's analytical derivatives of RNEA and ABA, batched, for :class:`PinocchioDynamics`.

.. math::
    \frac{\partial\tau}{\partial q},\ \frac{\partial\tau}{\partial\dot q},\
    \frac{\partial\tau}{\partial\ddot q} = M \quad(\texttt{computeRNEADerivatives}),\qquad
    \frac{\partial\ddot q}{\partial q},\ \frac{\partial\ddot q}{\partial\dot q},\
    \frac{\partial\ddot q}{\partial\tau} = M^{-1} \quad(\texttt{computeABADerivatives}).

Pinocchio differentiates with respect to its *tangent space*: ``∂f/∂q`` is the derivative along
``q ⊕ δ = pin.integrate(model, q, δ)`` (δ of size nv). For a revolute, prismatic or continuous
joint that is the derivative with respect to the joint angle (a continuous joint's (cos, sin)
pair is moved by its angle), so for a fixed-base robot whose joints all have one degree of
freedom the matrices are the derivatives with respect to urdfdyn's joint angles. The calls run on
the *twin* model (:mod:`~urdfdyn.engines._pinocchio_twin`, continuous joints as revolute), whose
configuration is the joint angles.

For a floating base the derivatives stay in Pinocchio's tangent convention: the six base columns
of ``∂·/∂q`` are along ``integrate`` of the base's local twist (linear first, in the root link's
frame), not along the engine's nv "angles" of the base. Robots with coupled mimic joints are
refused (the engine computes their dynamics on a reduced model Pinocchio's derivatives do not
cover).

Every matrix is a new array with both triangles filled (Pinocchio fills only the upper triangle
of ``M`` and ``M⁻¹``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import UnsupportedJoint
from .base import FloatArray
from .batching import as_states, restore

if TYPE_CHECKING:
    from .pinocchio import PinocchioDynamics

__all__ = ["rnea_derivatives", "aba_derivatives"]

Triple = tuple[FloatArray, FloatArray, FloatArray]


def _symmetric(M: FloatArray) -> FloatArray:
    """Both triangles of a matrix of which Pinocchio filled (at least) the upper one."""
    return np.triu(M) + np.triu(M, 1).T


def _model_and_states(engine: PinocchioDynamics, q: ArrayLike, dq: ArrayLike, x: ArrayLike,
                      third: str) -> tuple[Any, tuple[int, ...], FloatArray, FloatArray,
                                           FloatArray]:
    """(Pinocchio model, batch shape, Q (B, nq), V (B, nv), X (B, nv)) for the derivative calls.

    Joint angles of a robot with a twin go to the twin as they are (its q is the angles); any
    other robot (a floating base) gets Pinocchio's configuration on the engine's own model.

    Raises:
        UnsupportedJoint: the robot has coupled mimic joints.
    """
    if engine._mimic is not None:
        mimic = engine.robot.mimic_joints
        joint = str(getattr(mimic[0], "name", "")) if mimic else None
        raise UnsupportedJoint(
            f"{engine.robot.name}: derivatives of a robot with coupled mimic joints are not "
            "available (Pinocchio's computeRNEADerivatives/computeABADerivatives do not cover "
            "the reduced model); load it with mimic='independent' (`--mimic independent`)",
            joint=joint or None)
    one = engine._one
    if one is not None and np.shape(q)[-1:] == (engine.n_dof,):
        shape, Q, V, X = as_states(engine.n_dof, q, dq, x, names=("q", "dq", third))
        return one.model, shape, Q, V, X
    shape, Q, (V, X) = engine._states(q, dq, x, names=("q", "dq", third))
    return engine.model, shape, Q, V, X


def _each(fn: Any, model: Any, Q: FloatArray, V: FloatArray, X: FloatArray, n: int,
          symmetric_last: bool) -> Triple:
    """``fn(model, data, q, v, x)`` per row into three (B, n, n) outputs (copies of data's)."""
    B = len(Q)
    out = (np.empty((B, n, n)), np.empty((B, n, n)), np.empty((B, n, n)))
    data = model.createData()
    for b in range(B):
        first, second, third = fn(model, data, Q[b], V[b], X[b])
        out[0][b] = first
        out[1][b] = second
        out[2][b] = _symmetric(np.asarray(third)) if symmetric_last else third
    return out


def rnea_derivatives(engine: PinocchioDynamics, q: ArrayLike, dq: ArrayLike,
                     ddq: ArrayLike) -> Triple:
    """``(∂τ/∂q, ∂τ/∂dq, ∂τ/∂ddq = M)`` by ``pin.computeRNEADerivatives``, (..., n, n) each.

    Args:
        engine: the Pinocchio engine.
        q: joint angles [rad or m] (..., n), or Pinocchio's configuration (..., nq).
        dq: joint velocities [rad/s] (..., n).
        ddq: joint accelerations [rad/s²] (..., n).

    Returns:
        ``∂τ/∂q`` [N·m/rad], ``∂τ/∂dq`` [N·m·s/rad], ``M`` [kg·m²]; entry ``[i, j]`` is the
        derivative of τ_i with respect to the j-th coordinate (see the module docstring for a
        floating base's tangent convention).
    """
    pin = engine._pin
    model, shape, Q, V, A = _model_and_states(engine, q, dq, ddq, "ddq")
    out = _each(pin.computeRNEADerivatives, model, Q, V, A, engine.n_dof, True)
    return restore(shape, out[0]), restore(shape, out[1]), restore(shape, out[2])


def aba_derivatives(engine: PinocchioDynamics, q: ArrayLike, dq: ArrayLike,
                    tau: ArrayLike) -> Triple:
    """``(∂ddq/∂q, ∂ddq/∂dq, ∂ddq/∂τ = M⁻¹)`` by ``pin.computeABADerivatives``, (..., n, n) each.

    Args:
        engine: the Pinocchio engine.
        q: joint angles [rad or m] (..., n), or Pinocchio's configuration (..., nq).
        dq: joint velocities [rad/s] (..., n).
        tau: joint torques [N·m] (..., n).

    Returns:
        ``∂ddq/∂q`` [1/s²], ``∂ddq/∂dq`` [1/s], ``M⁻¹`` [1/(kg·m²)], at τ fixed.

    Raises:
        InvalidModel: M(q) is singular at a state (non-finite derivatives for finite inputs).
    """
    pin = engine._pin
    model, shape, Q, V, T = _model_and_states(engine, q, dq, tau, "tau")
    out = _each(pin.computeABADerivatives, model, Q, V, T, engine.n_dof, True)
    finite = np.isfinite(out[2]).all(axis=(1, 2)) if len(Q) else np.ones(0, bool)
    inputs = np.isfinite(Q).all(axis=1) & np.isfinite(V).all(axis=1) & np.isfinite(T).all(axis=1)
    if np.any(~finite & inputs):
        raise engine.singular_error(engine.mass_matrix(q))
    return restore(shape, out[0]), restore(shape, out[1]), restore(shape, out[2])
