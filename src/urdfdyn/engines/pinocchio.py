"""The reference engine: Pinocchio's CRBA, RNEA, ABA, Coriolis matrix and energies.

Pinocchio's own vectors (``q`` of size nq, ``v``, ``a``) stay inside this module; its public
methods take joint angles ``q`` (nv numbers), ``dq``, ``ddq``, ``tau`` like every engine.
Batches go through ``pin.rneaInParallel`` / ``pin.abaInParallel`` where Pinocchio has a batch
function, and through one loop (:func:`~urdfdyn.engines._pinocchio_batch.each_row`) otherwise.
One state given as float64 ndarrays of shape (nv,) is one raw ``pin`` call on a twin model that
takes joint angles (:mod:`urdfdyn.engines._pinocchio_single`), for fixed-base robots whose joints
all have one degree of freedom; batches of joint angles of such robots go to the twin's
``InParallel`` functions as they are (no (cos, sin) conversion).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..model.robot import Robot, load
from ._pinocchio_batch import each_row, in_parallel, mass_rows
from ._single import vector, vectors
from .base import Engine, FloatArray, JointLimits, ModelIdentity, SingleState
from .batching import as_states, restore, thread_count
from .recipes import pinocchio_arguments, pinocchio_digest, rebuilt_from

__all__ = ["PinocchioDynamics"]

_NO_LIMIT = 1e300
"""Limits at or above this [N·m, rad/s] are Pinocchio's "none" (it stores ``DBL_MAX``)."""


class PinocchioDynamics(Engine):
    """Dynamics of a :class:`~urdfdyn.model.robot.Robot` computed by Pinocchio.

    Args:
        robot: a loaded robot (see :func:`urdfdyn.load`).
        gravity: magnitude of gravity along −z [m/s²]; ``None`` keeps Pinocchio's default 9.81.
        threads: threads for the batch functions (``rneaInParallel``, ``abaInParallel``).
    """

    name = "pinocchio"
    accepts_configuration = True

    def __init__(self, robot: Robot, *, gravity: float | None = None, threads: int = 1):
        import pinocchio as pin

        self._pin: Any = pin
        self.robot = robot
        source: Any = robot.model   # a pinocchio.Model (Robot declares it as object)
        self.model: Any = source.copy()  # never change the caller's model (gravity below)
        if gravity is not None:
            self.model.gravity.linear = np.array([0.0, 0.0, -float(gravity)])
        self.data = self.model.createData()
        self.threads = thread_count(threads)
        self._pool: Any = None
        self._twin_pool: Any = None   # ModelPool of the twin model (batches of angles)
        self.n_dof = self.model.nv
        self.joint_names = robot.dof_names  # one per velocity (= joint_names for 1-DOF joints)
        self._mimic: Any = None   # coupled mimic joints: C, ABA, energies on the free model
        if robot.mimic_joints:
            from ._pinocchio_mimic import MimicTwin
            self._mimic = MimicTwin(self.model, robot.urdf.text, robot.floating_base)
        self._one: Any = None   # one float64 state (nv,): raw pin calls on the twin model
        if self._mimic is None:
            from ._pinocchio_single import one_state_for
            self._one = one_state_for(self.model)

    @classmethod
    def from_urdf(cls, path: str | os.PathLike[str], **kwargs: Any) -> PinocchioDynamics:
        """Load ``path`` (see :func:`urdfdyn.load`) and build the engine."""
        return cls(load(path), **kwargs)

    @property
    def gravity(self) -> float:
        """Magnitude of gravity along −z [m/s²]."""
        return float(-self.model.gravity.linear[2])

    @property
    def position_limits(self) -> tuple[FloatArray, FloatArray]:
        """Joint position limits (lower, upper) [rad or m], shape (n,) each; ±inf where none."""
        lower, upper = np.full(self.n_dof, -np.inf), np.full(self.n_dof, np.inf)
        for joint in self.model.joints[1:]:
            if joint.nq == 1 and joint.nv == 1:
                lo = self.model.lowerPositionLimit[joint.idx_q]
                hi = self.model.upperPositionLimit[joint.idx_q]
                if lo < hi:
                    lower[joint.idx_v], upper[joint.idx_v] = lo, hi
        return lower, upper

    def limits(self) -> JointLimits:
        """Joint limits, damping and friction from Pinocchio's model; a URDF 0 or no limit is none.

        Read from ``effortLimit``, ``velocityLimit``, the position limits of 1-DOF joints,
        ``damping`` and ``friction``; a free flyer's limits (Pinocchio stores the largest
        double) are none.
        """
        model = self.model

        def finite_positive(values: ArrayLike) -> FloatArray:
            value = np.array(values, float)
            # Pinocchio gives a free flyer (and "no limit") the largest double: none as well
            return np.where((value > 0) & (value < _NO_LIMIT), value, np.inf)

        lower, upper = self.position_limits
        return JointLimits(lower=lower, upper=upper,
                           velocity=finite_positive(model.velocityLimit),
                           effort=finite_positive(model.effortLimit),
                           damping=np.array(model.damping, float),
                           friction=np.array(model.friction, float))

    @property
    def identity(self) -> ModelIdentity:
        """The loaded robot: name, source and the URDF's SHA-256."""
        robot = self.robot
        return ModelIdentity(name=robot.name, source=str(robot.source), urdf_sha256=robot.sha256,
                             joint_units=tuple(robot.velocity_units))

    def __repr__(self) -> str:
        return f"PinocchioDynamics({self.robot.name!r}, nv={self.n_dof})"

    # ------------------------------------------------------------------ plumbing
    def _states(self, *arrays: ArrayLike, names: Sequence[str] = ("q", "dq", "ddq")
                ) -> tuple[tuple[int, ...], FloatArray, list[FloatArray]]:
        """(batch shape, Pinocchio configurations (B, nq), the other arrays (B, nv) each).

        ``q`` may be joint angles (nv) or Pinocchio's configuration (nq, see
        :mod:`urdfdyn.model.configuration`).
        """
        Q = self.robot.configuration(arrays[0])
        shape, *rest = as_states(self.n_dof, *arrays[1:], names=names[1:])
        batch = Q.shape[:-1]
        if arrays[1:] and shape != batch:
            raise InvalidInput(f"{names[1]} has batch shape {shape} but {names[0]} has {batch}; "
                               "give states with the same leading shape")
        return batch, np.ascontiguousarray(Q.reshape(-1, self.robot.nq)), rest

    def _pool_for(self, twin: bool = False) -> Any:
        """The ``ModelPool`` of the engine's model, or of the twin model (angles as ``q``)."""
        if twin:
            if self._twin_pool is None:
                self._twin_pool = self._pin.ModelPool(self._one.model, self.threads)
            return self._twin_pool
        if self._pool is None:
            self._pool = self._pin.ModelPool(self.model, self.threads)
        return self._pool

    def _twin_states(self, *arrays: ArrayLike, names: Sequence[str]
                     ) -> tuple[tuple[int, ...], list[FloatArray]] | None:
        """(batch shape, the (B, nv) rows) when the twin model serves a batch of joint angles.

        The twin (:mod:`~urdfdyn.engines._pinocchio_twin`) takes the angles as its ``q``, so a
        batch goes to ``rnea/abaInParallel`` with no (cos, sin) conversion and no copy. ``None``
        when there is no twin (floating base, mimic, other joints) or ``q`` is Pinocchio's
        configuration (nq long): the general path serves it.
        """
        if self._one is None or self.robot.nq == self.n_dof:   # nq = nv: nothing to convert
            return None
        if np.shape(arrays[0])[-1:] != (self.n_dof,):
            return None
        shape, *rows = as_states(self.n_dof, *arrays, names=names)
        return shape, [np.ascontiguousarray(x) for x in rows]

    def _rnea(self, Q: FloatArray, V: FloatArray, A: FloatArray, twin: bool = False
              ) -> FloatArray:
        """τ of (B, ·) rows: configurations, or joint angles with ``twin``."""
        if len(Q) == 1:
            if twin:
                return np.array(self._one.rnea(Q[0], V[0], A[0]))[None]
            return self._pin.rnea(self.model, self.data, Q[0], V[0], A[0]).copy()[None]
        return in_parallel(self._pin.rneaInParallel, self.threads, self._pool_for(twin), Q, V, A,
                           self.n_dof)

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q) by CRBA [kg·m²], shape (..., n, n), both triangles filled."""
        if self._one is not None and vector(q):   # one state: one crba on the twin model
            try:
                return self._one.crba(q)
            except ValueError:   # not nv long: the general path says what is wrong
                pass
        shape, Q, _ = self._states(q)
        data = self.data
        if self._mimic is not None:   # CRBA that keeps no state in data (see _pinocchio_mimic)
            return restore(shape, each_row(lambda x: self._mimic.mass(data, x), Q))
        return restore(shape, mass_rows(self._pin, self.model, self.data, Q, self.n_dof))

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq) by ``computeCoriolisMatrix`` [kg·m²/s], shape (..., n, n); Ṁ − 2C is skew."""
        shape, Q, (V,) = self._states(q, dq)
        pin, model, data = self._pin, self.model, self.data
        if self._mimic is not None:   # Pinocchio's C of a mimic model is wrong: Gᵀ C_full G
            return restore(shape, each_row(self._mimic.coriolis, Q, V))
        return restore(shape, each_row(
            lambda x, v: pin.computeCoriolisMatrix(model, data, x, v), Q, V))

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """g(q) = RNEA(q, 0, 0) [N·m], shape (..., n)."""
        if self._one is not None and vector(q):   # one state: one pin call on the twin
            try:
                return self._one.gravity(q)
            except ValueError:   # not nv long: the general path says what is wrong
                pass
        twin = self._twin_states(q, names=("q",))
        if twin is not None:
            shape, (Q,) = twin
            zero = np.zeros_like(Q)
            return restore(shape, self._rnea(Q, zero, zero, twin=True))
        shape, Q, _ = self._states(q)
        zero = np.zeros((len(Q), self.n_dof))
        return restore(shape, self._rnea(Q, zero, zero))

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """τ = RNEA(q, dq, ddq) [N·m], shape (..., n)."""
        if self._one is not None and vectors(q, dq, ddq):   # one state: one rnea on the twin
            try:
                return self._one.rnea(q, dq, ddq)
            except ValueError:   # not nv long: the general path says what is wrong
                pass
        twin = self._twin_states(q, dq, ddq, names=("q", "dq", "ddq"))
        if twin is not None:
            shape, (Q, V, A) = twin
            return restore(shape, self._rnea(Q, V, A, twin=True))
        shape, Q, (V, A) = self._states(q, dq, ddq)
        return restore(shape, self._rnea(Q, V, A))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) = RNEA(q, dq, 0) [N·m], shape (..., n)."""
        twin = self._twin_states(q, dq, names=("q", "dq"))
        if twin is not None:
            shape, (Q, V) = twin
            return restore(shape, self._rnea(Q, V, np.zeros_like(V), twin=True))
        shape, Q, (V,) = self._states(q, dq)
        return restore(shape, self._rnea(Q, V, np.zeros_like(V)))

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Ddq = ABA(q, dq, τ) [rad/s²], shape (..., n).

        With coupled mimic joints, which ABA does not support: a solve of M ddq = τ − h.

        Raises:
            InvalidModel: M(q) is singular (ABA returned non-finite values for finite inputs).
        """
        if self._one is not None and vectors(q, dq, tau):   # one state: one aba on the twin
            try:
                ddq: FloatArray = self._one.aba(q, dq, tau)
            except ValueError:   # not nv long: the general path says what is wrong
                pass
            else:
                if math.isfinite(sum(ddq.tolist())):   # the usual case: no numpy reduction
                    return ddq
                rows = [np.asarray(x)[None] for x in (q, dq, tau)]   # (1, n) each
                return self.check_solution(ddq[None], *rows)[0]
        twin = self._twin_states(q, dq, tau, names=("q", "dq", "tau"))
        if twin is not None:
            shape, (Q, V, T) = twin
            if len(Q) == 1:
                ddq = np.array(self._one.aba(Q[0], V[0], T[0]))[None]
            else:
                ddq = in_parallel(self._pin.abaInParallel, self.threads, self._pool_for(True),
                                  Q, V, T, self.n_dof)
            return restore(shape, self.check_solution(ddq, Q, V, T))
        shape, Q, (V, T) = self._states(q, dq, tau, names=("q", "dq", "tau"))
        if self._mimic is not None:   # no ABA for mimic models: M ddq = τ − h
            M, rhs = self._mimic.mass_and_rhs(Q, V, T)
            self.check_mass(M)
            try:
                return restore(shape, np.linalg.solve(M, rhs[..., None])[..., 0])
            except np.linalg.LinAlgError:
                raise self.singular_error(M) from None
        if len(Q) == 1:
            ddq = self._pin.aba(self.model, self.data, Q[0], V[0], T[0]).copy()[None]
        else:
            ddq = in_parallel(self._pin.abaInParallel, self.threads, self._pool_for(), Q, V, T,
                              self.n_dof)
        return restore(shape, self.check_solution(ddq, Q, V, T))

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """½ dqᵀ M dq [J], shape (...)."""
        shape, Q, (V,) = self._states(q, dq)
        pin, model, data = self._pin, self.model, self.data
        if self._mimic is not None:   # on the full state (no mimic support in Pinocchio)
            return restore(shape, each_row(self._mimic.kinetic, Q, V))
        return restore(shape, each_row(
            lambda x, v: pin.computeKineticEnergy(model, data, x, v), Q, V))

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """Σ mᵢ g zᵢ [J] (zero at z = 0 of the base frame), shape (...)."""
        shape, Q, _ = self._states(q)
        pin, model, data = self._pin, self.model, self.data
        if self._mimic is not None:   # on the full state (no mimic support in Pinocchio)
            return restore(shape, each_row(self._mimic.potential, Q))
        return restore(shape, each_row(lambda x: pin.computePotentialEnergy(model, data, x), Q))

    # ------------------------------------------------------------------ derivatives
    def rnea_derivatives(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike
                         ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(∂τ/∂q, ∂τ/∂dq, M) by ``computeRNEADerivatives``, (..., n, n) each.

        See :mod:`~urdfdyn.engines._pinocchio_derivatives` (tangent convention of a floating
        base).
        """
        from ._pinocchio_derivatives import rnea_derivatives
        return rnea_derivatives(self, q, dq, ddq)

    def aba_derivatives(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike
                        ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(∂ddq/∂q, ∂ddq/∂dq, M⁻¹) by ``computeABADerivatives``, (..., n, n) each."""
        from ._pinocchio_derivatives import aba_derivatives
        return aba_derivatives(self, q, dq, tau)

    # ------------------------------------------------------------------ one state at a time
    def single_state(self) -> SingleState:
        """One ``pin.aba`` / ``crba`` / ``computeCoriolisMatrix`` per call.

        Fixed-base robots whose joints are all 1-DOF: on a twin model
        (:func:`~urdfdyn.engines._pinocchio_twin.twin_model`) that takes joint angles directly
        (continuous joints become revolute), so ``forward_dynamics`` is ``pin.aba`` on the
        caller's arrays (nv angles). Any other robot (a free-flyer base; spherical or planar
        joints): on the engine's own model, with ``q`` Pinocchio's configuration (nq numbers,
        unit quaternions; see :mod:`urdfdyn.model.configuration`), never converted from angles:
        the functions then take configurations only. Coupled mimic joints
        (:meth:`~urdfdyn.engines._pinocchio_mimic.MimicTwin.single_state`): CRBA and a solve,
        ``q`` joint angles or the configuration (nq). Each call of this method builds its own
        ``pin.Data``. ``gravity`` and ``inverse_dynamics`` (``computeGeneralizedGravity``,
        ``rnea``) are given on the twin only (they take joint angles).
        """
        from functools import partial

        from ._pinocchio_twin import twin_model

        if self._mimic is not None:   # coupled mimic joints: CRBA and a solve (no ABA)
            # q as the simulator keeps it: angles, or the configuration of a free-flyer base
            return self._mimic.single_state(self.robot.configuration, self.singular_error)
        twin = twin_model(self.model)
        angles = twin is not None   # the functions take joint angles (nq = nv on the twin)
        if twin is None:   # the configuration is not a vector: work on the real model
            twin = self.model
        pin, data = self._pin, twin.createData()
        aba, crba, coriolis = pin.aba, pin.crba, pin.computeCoriolisMatrix
        gravity = pin.computeGeneralizedGravity
        kinetic, potential = pin.computeKineticEnergy, pin.computePotentialEnergy

        def mass(q: FloatArray) -> FloatArray:
            M = crba(twin, data, q)
            return np.triu(M) + np.triu(M, 1).T

        def momentum_rate(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
            C = coriolis(twin, data, q, dq)
            return tau - gravity(twin, data, q) + C.T @ dq

        def energies(Q: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
            ke = np.array([kinetic(twin, data, q, v) for q, v in zip(Q, V, strict=True)])
            pe = np.array([potential(twin, data, q) for q in Q])
            return ke, pe

        # partials, not Python functions: the hot loops call them once per stage. g and τ for
        # the controllers (of joint angles only): computeGeneralizedGravity and rnea return new
        # arrays, equal bit for bit to gravity_vector's RNEA(q, 0, 0) and inverse_dynamics
        # (tests/test_controller_loop.py)
        gravity_fn = partial(gravity, twin, data) if angles else None
        rnea_fn = partial(pin.rnea, twin, data) if angles else None
        return SingleState(forward_dynamics=partial(aba, twin, data), mass_matrix=mass,
                           momentum_rate=momentum_rate, energies=energies, gravity=gravity_fn,
                           inverse_dynamics=rnea_fn)

    __reduce_ex__ = rebuilt_from(pinocchio_arguments, pinocchio_digest)  # a recipe, not C++
