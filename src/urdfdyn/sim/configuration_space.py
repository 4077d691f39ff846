r"""Where a simulation's configuration lives: a vector space of joint angles, or a Lie group.

A fixed-base robot's state is ``(q, dq)`` with ``q`` its nv joint angles: integrators do vector
arithmetic on it (``q + h·dq``), and :class:`VectorSpace` says so (the integrators keep their
vector code and fast paths for it, unchanged).

A robot whose configuration is not a vector (a free-flyer base: position and unit quaternion;
in general ``not robot.is_fixed_base``) keeps Pinocchio's configuration as its state: ``q`` has
nq numbers, ``dq`` stays nv numbers (the base's spatial velocity in its own frame, linear first,
then the joint velocities), and the configuration moves on its manifold through
``pinocchio.integrate``, never through the angle logarithm (``pin.log6`` loses ~1e-10 near a
rotation of π). :class:`LieGroupSpace` gives the two operations the integrators need:

.. math:: q' = q \oplus \xi \quad (\texttt{pin.integrate}), \qquad
          \dot\xi = \big(\mathrm{d}\exp_\xi\big)^{-1} \dot q,

the second from ``pin.dIntegrate(model, q, ξ, ARG1)``, the Jacobian of ``q ⊕ ξ`` with respect to
ξ (expressed at ``q ⊕ ξ``): a velocity ``dq`` at ``q ⊕ ξ`` is ``J ξ̇``, so ``ξ̇ = J⁻¹ dq`` exactly.
Runge–Kutta–Munthe-Kaas steps (:mod:`urdfdyn.sim.group_steps`) integrate ξ in the tangent space
at the step's start with it, which keeps the order of the underlying tableau.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInput

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["ConfigurationSpace", "VectorSpace", "LieGroupSpace", "space_for", "non_unit_sample"]

FloatArray = NDArray[np.float64]


class ConfigurationSpace:
    """The configurations of one run: ``nq`` numbers each, moved by tangent vectors of ``nv``.

    Attributes:
        nq: numbers per configuration. nv: numbers per velocity (the engine's ``n_dof``).
        is_vector: ``True`` for a vector space (``q ⊕ ξ = q + ξ``, nq = nv).
        robot: the robot of a Lie-group space (``None`` for a vector space).
        unactuated: velocity indices of a free-flyer base (nothing drives them), shape (k,).
    """

    nq: int
    nv: int
    is_vector: bool = True
    robot: Robot | None = None
    unactuated: NDArray[np.intp] = np.zeros(0, dtype=np.intp)

    def integrate(self, q: FloatArray, xi: FloatArray) -> FloatArray:
        """``q ⊕ ξ``: the configuration reached from ``q`` (nq,) along ``xi`` (nv,) in unit time."""
        return q + xi

    def dexp_inv(self, q: FloatArray, xi: FloatArray, v: FloatArray) -> FloatArray:
        """``ξ̇`` (nv,) such that ``d/dt (q ⊕ ξ) = v`` (nv,) at ``q ⊕ ξ``; identity here."""
        return v

    def difference(self, q0: FloatArray, q1: FloatArray) -> FloatArray:
        """The tangent ξ (nv,) with ``q0 ⊕ ξ = q1``."""
        return q1 - q0

    def to_angles(self, Q: FloatArray) -> FloatArray:
        """Configurations (..., nq) -> urdfdyn's joint angles (..., nv) (see ``Robot``)."""
        return Q

    def angle_indices(self) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """``(iq, iv)``: where the 1-DOF joints' coordinates sit in q and in dq.

        Limits and extremes are tracked on these entries only (never on quaternion entries).
        """
        index = np.arange(self.nv)
        return index, index


class VectorSpace(ConfigurationSpace):
    """Joint angles: ``q ⊕ ξ = q + ξ`` (every fixed-base robot, and engines without a Robot)."""

    def __init__(self, n: int) -> None:
        self.nq = self.nv = int(n)

    def __repr__(self) -> str:
        return f"VectorSpace({self.nv})"


class LieGroupSpace(ConfigurationSpace):
    """Pinocchio configurations of ``robot`` (nq numbers), moved by ``pin.integrate``.

    Args:
        robot: a robot whose configuration is not a vector (``not robot.is_fixed_base``).
    """

    is_vector = False

    def __init__(self, robot: Robot) -> None:
        import pinocchio as pin

        self._pin: Any = pin
        self.robot = robot
        self.model: Any = robot.model
        self.nq, self.nv = int(robot.nq), int(robot.nv)
        self._arg1 = pin.ArgumentPosition.ARG1
        # the velocity entries whose joints are not plain vectors (free flyer, spherical, planar,
        # continuous): dIntegrate is the identity elsewhere, so only this block is solved
        blocks: list[int] = []
        iq: list[int] = []
        iv: list[int] = []
        base: list[int] = []
        for joint in self.model.joints[1:]:
            if joint.shortname() == "JointModelFreeFlyer":
                base.extend(range(joint.idx_v, joint.idx_v + joint.nv))
            if joint.nq == joint.nv == 1:
                iq.append(joint.idx_q)
                iv.append(joint.idx_v)
            elif not (joint.nq == 2 and joint.nv == 1):   # (cos, sin): dIntegrate is 1
                blocks.extend(range(joint.idx_v, joint.idx_v + joint.nv))
        self._block = np.array(blocks, dtype=np.intp)
        self._iq, self._iv = np.array(iq, dtype=np.intp), np.array(iv, dtype=np.intp)
        self.unactuated = np.array(base, dtype=np.intp)

    def integrate(self, q: FloatArray, xi: FloatArray) -> FloatArray:
        """``pin.integrate(model, q, xi)``: unit quaternions stay unit to rounding (~1e-16)."""
        return self._pin.integrate(self.model, q, xi)

    def dexp_inv(self, q: FloatArray, xi: FloatArray, v: FloatArray) -> FloatArray:
        """``J⁻¹ v`` with ``J = pin.dIntegrate(model, q, xi, ARG1)`` (exact, not a series)."""
        b = self._block
        if not b.size:
            return v
        J = self._pin.dIntegrate(self.model, q, xi, self._arg1)
        out = np.array(v, dtype=float)
        out[b] = np.linalg.solve(J[np.ix_(b, b)], out[b])
        return out

    def difference(self, q0: FloatArray, q1: FloatArray) -> FloatArray:
        """``pin.difference(model, q0, q1)``."""
        return self._pin.difference(self.model, q0, q1)

    def to_angles(self, Q: FloatArray) -> FloatArray:
        """``robot.angles_from_q``: the base as the tangent from the neutral pose (a logarithm)."""
        return self.robot.angles_from_q(Q) if self.robot is not None else Q

    def angle_indices(self) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """Entries of the 1-DOF (revolute, prismatic) joints in q and in dq."""
        return self._iq, self._iv

    def __repr__(self) -> str:
        name = self.robot.name if self.robot is not None else "?"
        return f"LieGroupSpace({name!r}, nq={self.nq}, nv={self.nv})"


def space_for(engine: Any, robot: Robot | None = None) -> ConfigurationSpace:
    """The configuration space of a run of ``engine``.

    A Lie group when the run's robot (``robot``, else the engine's ``robot`` attribute) is not
    fixed-base and has the engine's nv; joint angles otherwise.

    Raises:
        InvalidInput: the engine names a free-flyer base (``root_joint.vx`` ...) but no robot is
            known to integrate its configuration (pass ``robot=``).
    """
    n = int(engine.n_dof)
    if robot is None:   # a Robot by what it has (model.robot -> viz -> here stays acyclic)
        found = getattr(engine, "robot", None)
        robot = found if all(hasattr(found, a) for a in ("is_fixed_base", "angles_from_q",
                                                           "model", "nv")) else None
    if robot is not None and not robot.is_fixed_base:
        if int(robot.nv) != n:
            raise InvalidInput(f"the engine has {n} velocities but {robot.name} has "
                               f"{robot.nv}: simulate the robot the engine was built for")
        return LieGroupSpace(robot)
    names = tuple(getattr(engine, "joint_names", ()) or ())
    if robot is None and any(str(x).endswith(".vx") for x in names):
        raise InvalidInput("the engine has a floating base (a free-flyer's velocities "
                           f"{names[0]} ...) but no Robot to integrate its configuration on: "
                           "pass robot= (the loaded robot) to simulate")
    return VectorSpace(n)


def non_unit_sample(model: Any, Q: FloatArray) -> tuple[int, str, str, float] | None:
    """The first sample of configurations ``Q`` (N, nq) whose unit block is not unit.

    Checks every quaternion and (cos, sin) pair of ``model``'s configuration
    (:func:`~urdfdyn.model.configuration.unit_blocks`) against
    :data:`~urdfdyn.model.configuration.UNIT_TOLERANCE`, as the API does for one state.

    Returns:
        ``(sample index, joint name, what, | |u| - 1 |)`` of the first bad sample (NaN counts
        as bad; ``what`` is ``"quaternion (x, y, z, w)"`` or ``"(cos θ, sin θ) pair"``), or
        ``None`` when every block of every sample is unit.
    """
    from ..model.configuration import UNIT_TOLERANCE, unit_blocks

    Q = np.asarray(Q, dtype=float)
    worst: tuple[int, str, str, float] | None = None
    for joint, start, size in unit_blocks(model):
        error = np.abs(np.linalg.norm(Q[:, start:start + size], axis=1) - 1.0)
        bad = np.flatnonzero(~(error <= UNIT_TOLERANCE))
        if bad.size and (worst is None or bad[0] < worst[0]):
            what = "quaternion (x, y, z, w)" if size == 4 else "(cos θ, sin θ) pair"
            worst = (int(bad[0]), str(joint), what, float(error[bad[0]]))
    return worst
