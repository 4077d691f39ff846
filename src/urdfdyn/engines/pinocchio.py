"""The reference engine: Pinocchio's CRBA, RNEA, ABA, Coriolis matrix and energies.

Pinocchio's own vectors (``q`` of size nq, ``v``, ``a``) stay inside this module; its public
methods take joint angles ``q`` (nv numbers), ``dq``, ``ddq``, ``tau`` like every engine.
Batches go through ``pin.rneaInParallel`` / ``pin.abaInParallel`` where Pinocchio has a batch
function, and through one loop (:meth:`PinocchioDynamics._each`) otherwise.
One state given as float64 ndarrays of shape (nv,) is one raw ``pin`` call on a twin model that
takes joint angles (:mod:`urdfdyn.engines._pinocchio_single`), for fixed-base robots whose joints
all have one degree of freedom.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..model.robot import Robot, load
from ._single import vector, vectors
from .base import Engine, FloatArray, JointLimits, ModelIdentity, SingleState
from .batching import as_states, restore
from .recipes import pinocchio_arguments, pinocchio_digest, rebuilt_from

__all__ = ["PinocchioDynamics"]

_PARALLEL_BLOCK = 8192
"""States per call of ``rnea/abaInParallel`` (their (nq, B) inputs are copied to Fortran order)."""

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
        self.threads = int(threads)
        self._pool: Any = None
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

    def _each(self, fn: Callable[..., Any], *arrays: FloatArray) -> FloatArray:
        """Apply ``fn(*row)`` to every row of the ``(B, k)`` arrays, into one preallocated array.

        Each result is copied straight into its row of the output (no list of B results, no
        second stack of them): peak memory is the output plus one result.
        """
        B = len(arrays[0])
        if not B:
            return np.array([])
        rows = zip(*arrays, strict=True)
        first = np.asarray(fn(*next(rows)), dtype=float)
        out = np.empty((B, *first.shape))
        out[0] = first
        for i, row in enumerate(rows, start=1):
            out[i] = fn(*row)
        return out

    def _mass_batch(self, Q: FloatArray) -> FloatArray:
        """M of (B, nq) configurations, (B, n, n): ``pin.crba`` straight into the output.

        One call per state, written into the preallocated output (no (B, n, n) temporary).
        Pinocchio ≥ 3 returns both triangles from Python; an older one fills the upper triangle
        only: when the first or last state's M is not exactly symmetric, the upper triangle is
        mirrored in place, a few states at a time.
        """
        pin, model, data = self._pin, self.model, self.data
        B, n = len(Q), self.n_dof
        out = np.empty((B, n, n))
        crba = pin.crba
        for i, x in enumerate(Q):
            out[i] = crba(model, data, x)
        if B and not (np.array_equal(out[0], out[0].T) and np.array_equal(out[-1], out[-1].T)):
            lower = np.tril_indices(n, -1)
            for start in range(0, B, 64):
                block = out[start:start + 64]
                block[:, lower[0], lower[1]] = block[:, lower[1], lower[0]]
        return out

    def _pool_for(self) -> Any:
        if self._pool is None:
            self._pool = self._pin.ModelPool(self.model, max(self.threads, 1))
        return self._pool

    def _rnea(self, Q: FloatArray, V: FloatArray, A: FloatArray) -> FloatArray:
        if len(Q) == 1:
            return self._pin.rnea(self.model, self.data, Q[0], V[0], A[0]).copy()[None]
        return self._in_parallel(self._pin.rneaInParallel, Q, V, A)

    def _in_parallel(self, fn: Callable[..., Any], Q: FloatArray, V: FloatArray,
                     X: FloatArray) -> FloatArray:
        """``rneaInParallel`` / ``abaInParallel`` on (B, ·) rows, (B, nv) out.

        In blocks of :data:`_PARALLEL_BLOCK` states, so the (·, B) Fortran copies Pinocchio
        takes stay a few MiB whatever the batch.
        """
        B, n = len(Q), self.n_dof
        pool = self._pool_for()
        if B <= _PARALLEL_BLOCK:
            out = np.empty((n, B), order="F")
            fn(self.threads, pool, np.asfortranarray(Q.T), np.asfortranarray(V.T),
               np.asfortranarray(X.T), out)
            return cast(FloatArray, out.T)
        result = np.empty((B, n))
        for s in range(0, B, _PARALLEL_BLOCK):
            e = min(s + _PARALLEL_BLOCK, B)
            out = np.empty((n, e - s), order="F")
            fn(self.threads, pool, np.asfortranarray(Q[s:e].T), np.asfortranarray(V[s:e].T),
               np.asfortranarray(X[s:e].T), out)
            result[s:e] = out.T
        return result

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
            return restore(shape, self._each(lambda x: self._mimic.mass(data, x), Q))
        return restore(shape, self._mass_batch(Q))

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq) by ``computeCoriolisMatrix`` [kg·m²/s], shape (..., n, n); Ṁ − 2C is skew."""
        shape, Q, (V,) = self._states(q, dq)
        pin, model, data = self._pin, self.model, self.data
        if self._mimic is not None:   # Pinocchio's C of a mimic model is wrong: Gᵀ C_full G
            return restore(shape, self._each(self._mimic.coriolis, Q, V))
        return restore(shape, self._each(
            lambda x, v: pin.computeCoriolisMatrix(model, data, x, v), Q, V))

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """g(q) = RNEA(q, 0, 0) [N·m], shape (..., n)."""
        if self._one is not None and vector(q):   # one state: one pin call on the twin
            try:
                return self._one.gravity(q)
            except ValueError:   # not nv long: the general path says what is wrong
                pass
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
        shape, Q, (V, A) = self._states(q, dq, ddq)
        return restore(shape, self._rnea(Q, V, A))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) = RNEA(q, dq, 0) [N·m], shape (..., n)."""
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
            ddq = self._in_parallel(self._pin.abaInParallel, Q, V, T)
        return restore(shape, self.check_solution(ddq, Q, V, T))

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """½ dqᵀ M dq [J], shape (...)."""
        shape, Q, (V,) = self._states(q, dq)
        pin, model, data = self._pin, self.model, self.data
        if self._mimic is not None:   # on the full state (no mimic support in Pinocchio)
            return restore(shape, self._each(self._mimic.kinetic, Q, V))
        return restore(shape, self._each(
            lambda x, v: pin.computeKineticEnergy(model, data, x, v), Q, V))

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """Σ mᵢ g zᵢ [J] (zero at z = 0 of the base frame), shape (...)."""
        shape, Q, _ = self._states(q)
        pin, model, data = self._pin, self.model, self.data
        if self._mimic is not None:   # on the full state (no mimic support in Pinocchio)
            return restore(shape, self._each(self._mimic.potential, Q))
        return restore(shape, self._each(lambda x: pin.computePotentialEnergy(model, data, x), Q))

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
