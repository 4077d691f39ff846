"""The plant: what an integrator calls for one run, over one engine's single-state functions.

``plant.tau`` is the torque held over the current step [N·m], shape (n,). Passive torques are
``−damping·dq − friction·tanh(dq / FRICTION_VELOCITY)`` (viscous plus a regularised Coulomb
friction), evaluated at every stage. The functions come from the engine's
:meth:`~urdfdyn.engines.base.Engine.single_state` hook: the engine decides whether it has a fast
single-state path (Pinocchio: one ``pin.aba`` on a twin model); the plant does not know which
engine it runs.

An engine whose class is not urdfdyn's own (a user's :class:`~urdfdyn.engines.base.Engine`
subclass) runs through its own protocol methods with every output checked at every call
(:func:`checked_functions`: shape and real dtype, no broadcasting of a scalar), and what it raises
becomes an :class:`~urdfdyn.errors.EngineError` naming the method and the user's file and line; a
duck-typed user engine is checked by its wrapper (:class:`~urdfdyn.engines.user.UserEngine`).

Configurations: the plant's ``space`` (:mod:`urdfdyn.sim.configuration_space`) says what ``q``
is. Joint angles (a vector space) for fixed-base robots; for a floating base, Pinocchio's
configuration (nq numbers). An engine with ``accepts_configuration`` (Pinocchio, the tree engine)
gets that configuration directly; any other engine (a user's) gets joint angles, converted at
every call by ``robot.angles_from_q`` (the base's six numbers are then the tangent from the
neutral pose, a logarithm: its rounding grows near a base rotation of π, ~1e-10 there, so a
user's engine sees the base orientation a little less precisely than the state holds it).

A plant belongs to one run: ``stats`` is where a step rule keeps statistics of that run (for
example ``implicit_midpoint``'s largest iteration count); the run copies them into the trajectory's
metadata (``integrator_stats``), so nothing carries over to the next run.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..engines._user_calls import call_user, real_output
from ..engines.base import SingleState
from .configuration_space import ConfigurationSpace, VectorSpace

if TYPE_CHECKING:
    from ..engines.base import Engine

__all__ = ["FRICTION_VELOCITY", "Plant", "checked_functions", "passive_torque"]

FloatArray = NDArray[np.float64]

FRICTION_VELOCITY = 1e-3
"""Velocity scale of the regularised Coulomb friction sign, tanh(dq / 1e-3 rad/s)."""


def _is_urdfdyns(engine: Engine) -> bool:
    """Whether ``engine``'s class (and so its single-state path) is urdfdyn's own, tested code."""
    return type(engine).__module__.startswith("urdfdyn.")


def checked_functions(engine: Engine, functions: SingleState) -> SingleState:
    """Single-state functions of a user's Engine subclass with every output checked at every call.

    When the class keeps urdfdyn's ``single_state`` (inherited, which may convert outputs or even
    bypass an overridden method, e.g. Pinocchio's twin-model fast path), the functions call the
    engine's own protocol methods; a ``single_state`` the user wrote is called as it is. Either
    way the returned functions raise :class:`~urdfdyn.errors.EngineError` for an output of another
    shape or not real (complex, object) and for an exception of the engine's code.

    Args:
        engine: the user's engine.
        functions: what its ``single_state()`` returned.
    """
    n, name = int(engine.n_dof), str(getattr(engine, "name", "") or type(engine).__name__)
    vec, mat, one = (n,), (n, n), " for one state"
    fd: Callable[..., Any]
    mm: Callable[..., Any]
    mr: Callable[..., Any]
    en: Callable[..., Any]
    if type(engine).single_state.__module__.startswith("urdfdyn."):
        fd, mm = engine.forward_dynamics, engine.mass_matrix

        def momentum(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
            C = real_output(call_user(engine.coriolis_matrix, f"{name}.coriolis_matrix", q, dq),
                            f"{name}.coriolis_matrix", mat, one)
            g = real_output(call_user(engine.gravity_vector, f"{name}.gravity_vector", q),
                            f"{name}.gravity_vector", vec, one)
            return tau - g + C.T @ dq

        def both(Q: FloatArray, V: FloatArray) -> tuple[Any, Any]:
            return engine.kinetic_energy(Q, V), engine.potential_energy(Q)
        mr, en = momentum, both
    else:
        fd, mm, mr, en = (functions.forward_dynamics, functions.mass_matrix,
                          functions.momentum_rate, functions.energies)

    def forward(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        out = call_user(fd, f"{name}.forward_dynamics", q, dq, tau)
        return real_output(out, f"{name}.forward_dynamics", vec, one)

    def mass(q: FloatArray) -> FloatArray:
        return real_output(call_user(mm, f"{name}.mass_matrix", q), f"{name}.mass_matrix", mat,
                           one)

    def momentum_rate(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        out = call_user(mr, f"{name} momentum rate (tau − g + Cᵀ dq)", q, dq, tau)
        return real_output(out, f"{name} momentum rate (tau − g + Cᵀ dq)", vec, one)

    def energies(Q: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
        ke, pe = call_user(en, f"{name} energies", Q, V)
        shape, where = (len(Q),), f" for {len(Q)} states"
        return (real_output(ke, f"{name}.kinetic_energy", shape, where),
                real_output(pe, f"{name}.potential_energy", shape, where))

    return SingleState(forward_dynamics=forward, mass_matrix=mass,
                       momentum_rate=momentum_rate, energies=energies)


def angle_functions(functions: SingleState, space: ConfigurationSpace) -> SingleState:
    """``functions`` of joint angles called with configurations: ``space.to_angles`` per call."""
    fd, mm, mr, en = (functions.forward_dynamics, functions.mass_matrix,
                      functions.momentum_rate, functions.energies)
    angles = space.to_angles

    def forward(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        return fd(angles(q), dq, tau)

    def mass(q: FloatArray) -> FloatArray:
        return mm(angles(q))

    def momentum_rate(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        return mr(angles(q), dq, tau)

    def energies(Q: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
        return en(angles(Q), V)

    return SingleState(forward_dynamics=forward, mass_matrix=mass,
                       momentum_rate=momentum_rate, energies=energies)


def passive_torque(damping: FloatArray | None, friction: FloatArray | None,
                   dq: FloatArray) -> FloatArray:
    """``−damping·dq − friction·tanh(dq / FRICTION_VELOCITY)`` [N·m], the shape of ``dq``.

    Args:
        damping: viscous coefficients [N·m·s/rad], (n,), or ``None``.
        friction: Coulomb friction [N·m], (n,), or ``None``.
        dq: velocities [rad/s], (n,) for one state or (B, n) for a batch.
    """
    out = np.zeros(dq.shape)
    if damping is not None:
        out -= damping * dq
    if friction is not None:
        out -= friction * np.tanh(dq / FRICTION_VELOCITY)
    return out


class Plant:
    """One engine, a held torque and passive joint torques, for one run (single states, (n,)).

    Args:
        engine: the engine simulated.
        damping: viscous coefficients [N·m·s/rad], shape (n,), or ``None``.
        friction: Coulomb friction [N·m], shape (n,), or ``None``.
        functions: the engine's :meth:`~urdfdyn.engines.base.Engine.single_state` when the
            caller has it already (default: asked here).
        space: where ``q`` lives (default: joint angles, a vector space of n).

    Attributes:
        tau: the torque held over the current step [N·m], shape (n,).
        forward: the engine's single-state forward dynamics ``(q, dq, tau) -> ddq`` (no passive
            torques), for the integrators' fast paths.
        passive_active: whether damping or friction is non-zero.
        stats: per-run statistics a step rule keeps (see the module docstring).
        space: the run's :class:`~urdfdyn.sim.configuration_space.ConfigurationSpace`.
    """

    def __init__(self, engine: Engine, damping: ArrayLike | None = None,
                 friction: ArrayLike | None = None, *,
                 functions: SingleState | None = None,
                 space: ConfigurationSpace | None = None) -> None:
        n = int(engine.n_dof)
        self.n = n
        self.engine = engine
        self.space: ConfigurationSpace = VectorSpace(n) if space is None else space
        if functions is None:
            functions = engine.single_state()
        if not _is_urdfdyns(engine):
            functions = checked_functions(engine, functions)
        if not self.space.is_vector and not engine.accepts_configuration:
            functions = angle_functions(functions, self.space)
        self.forward = functions.forward_dynamics
        self._mass = functions.mass_matrix
        self._momentum_rate = functions.momentum_rate
        self.energies = functions.energies
        self.tau: FloatArray = np.zeros(n)
        self.damping = None if damping is None or not np.any(damping) else np.asarray(damping)
        self.friction = None if friction is None or not np.any(friction) else np.asarray(friction)
        self.passive_active = self.damping is not None or self.friction is not None
        self.stats: dict[str, Any] = {}

    def passive(self, dq: FloatArray) -> FloatArray:
        """Passive joint torques [N·m], shape (n,), at velocities ``dq`` [rad/s]."""
        return passive_torque(self.damping, self.friction, dq)

    def total_tau(self, dq: FloatArray) -> FloatArray:
        """Held plus passive torque [N·m], shape (n,)."""
        return self.tau + self.passive(dq) if self.passive_active else self.tau

    def ddq(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Joint accelerations [rad/s²], shape (n,), under the held and passive torques."""
        return self.forward(q, dq, self.total_tau(dq))

    def mass(self, q: FloatArray) -> FloatArray:
        """M(q) [kg·m²], shape (n, n)."""
        return self._mass(q)

    def momentum_rate(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """dp/dt = τ − g(q) + C(q, dq)ᵀ dq [N·m], shape (n,), τ the held plus passive torque."""
        return self._momentum_rate(q, dq, self.total_tau(dq))
