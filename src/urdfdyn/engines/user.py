"""A user's duck-typed engine, wrapped once at the boundary into the :class:`Engine` contract.

:func:`wrap_engine` turns any object with some of the protocol methods (``mass_matrix``, ...,
the article's ``compute_torques`` for ``inverse_dynamics``), or plain functions, into a
:class:`UserEngine`:

* each method is called batched or one state at a time, decided once per method (a batched call
  that raises, gives the wrong shape or differs from per-state calls means one state at a time);
  arguments become float arrays and the output shape is checked at every call;
* the user's joint order is mapped to the model's by name when the user gives names;
* ``n_dof`` and ``joint_names`` come from the model description when the object lacks them;
* :attr:`UserEngine.provided` lists the methods the user wrote; the others are derived where
  possible (``inverse_dynamics`` = M ddq + C dq + g, ``forward_dynamics`` by a solve with M,
  ``kinetic_energy`` = ½ dqᵀ M dq, ``potential_energy`` as the line integral of g) and raise an
  :class:`~urdfdyn.errors.EngineError` naming the missing methods otherwise.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import EngineError, InvalidInput, InvalidModel
from ..model.arm import PlanarArm
from ..model.robot import Robot
from ._planar import planar_identity, planar_joint_names, planar_limits
from ._user_calls import ALIASES, UserMethod, user_functions
from .base import PROTOCOL_METHODS, Engine, FloatArray, JointLimits, ModelIdentity, massless_joints
from .base_conventions import configuration_states
from .batching import as_states, restore, solve_spd
from .description import RobotDescription, describe_robot
from .pinocchio import PinocchioDynamics

__all__ = ["UserEngine", "wrap_engine", "RobotDescription", "describe_robot", "ALIASES"]
# RobotDescription and describe_robot live in .description; imported here for existing callers

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_MAX_SEGMENTS = 256  # bounds the cost for far-wound states (|q|₁ > 128 rad loses accuracy)


@dataclass(frozen=True)
class _ModelFacts:
    n_dof: int
    joint_names: tuple[str, ...]
    limits: JointLimits
    identity: ModelIdentity
    robot: Robot | None = None


def _facts(description: object, obj: object) -> _ModelFacts:
    """Size, joint names, limits and identity of the model a description stands for.

    A description of ``None`` means the object's own ``n_dof`` and ``joint_names``, no limits.
    """
    if description is None:
        n, names = getattr(obj, "n_dof", None), getattr(obj, "joint_names", None)
        if n is None or names is None or len(tuple(names)) != int(n):
            raise InvalidInput(f"{_name_of(obj)} has no n_dof and joint_names of its own: give "
                               "the model it is for (a Robot, PlanarArm or reference engine)")
        return _ModelFacts(int(n), tuple(str(x) for x in names), JointLimits.unlimited(int(n)),
                           ModelIdentity(name=_name_of(obj)))
    if isinstance(description, RobotDescription):
        description = description.robot
    if isinstance(description, Robot):
        description = PinocchioDynamics(description)
    if isinstance(description, PlanarArm):
        return _ModelFacts(description.n_dof, planar_joint_names(description),
                           planar_limits(description), planar_identity(description))
    if isinstance(description, Engine):
        robot = getattr(description, "robot", None)
        return _ModelFacts(int(description.n_dof), tuple(description.joint_names),
                           description.limits(), description.identity,
                           robot if isinstance(robot, Robot) else None)
    raise InvalidInput(f"a user engine is described by a Robot, a RobotDescription, a PlanarArm "
                       f"or a reference Engine, got {type(description).__name__}")


def _permutation(user_names: Iterable[object], model_names: tuple[str, ...],
                 explicit: bool) -> NDArray[np.intp] | None:
    """Indices into the model's order of the user's joints, or ``None`` for the same order."""
    n = len(model_names)
    names = tuple(str(x) for x in user_names)
    if len(names) != n:
        raise InvalidInput(f"the engine names {len(names)} joints but the model has {n}: "
                           f"{', '.join(model_names)}")
    missing = [x for x in names if x not in model_names]
    if missing:
        if not explicit:   # the engine's own labels do not match: compare by position
            return None
        raise InvalidInput(f"joint names {', '.join(missing)} are not in the model; valid "
                           f"names: {', '.join(model_names)}")
    perm = np.array([model_names.index(x) for x in names])
    return None if np.array_equal(perm, np.arange(n)) else perm


class UserEngine(Engine):
    """A user's engine under the :class:`Engine` contract (build it with :func:`wrap_engine`).

    Attributes:
        wrapped: the user's object (``None`` for plain functions).
        functions: the user's callables by protocol method name.
        provided: the protocol methods the user wrote (``compute_torques`` counts as
            ``inverse_dynamics``); the others are derived or raise :class:`EngineError`.
        user_joint_names: the user's joint order when it differs from ``joint_names``.
        accepts_configuration: the user's engine takes Pinocchio configurations (its
            ``accepts_configuration``, for a robot whose nq differs from nv): every method then
            takes ``q`` as nv angles or nq configuration and hands the user the configuration.
    """

    def __init__(self, wrapped: object, methods: Mapping[str, Callable[..., Any]],
                 facts: _ModelFacts, perm: NDArray[np.intp] | None, name: str,
                 configuration: bool = False):
        self.wrapped = wrapped
        # the user's methods take Pinocchio configurations (nq): q is converted before each call
        self._robot = facts.robot if configuration and facts.robot is not None else None
        self.accepts_configuration = self._robot is not None  # type: ignore[misc]
        # an Engine takes angles by contract: they pass as they are, configurations too
        self._angles_too = isinstance(wrapped, Engine)
        self.name = name  # type: ignore[misc]  # per instance: the user's engine name
        self.n_dof = n = facts.n_dof
        self.joint_names = facts.joint_names
        self._facts = facts
        self._perm = perm
        self._inv = None if perm is None else np.argsort(perm)
        self.user_joint_names = None if perm is None else tuple(
            facts.joint_names[i] for i in perm)
        self.functions = dict(methods)
        self._methods = {m: UserMethod(fn, m, _tail(m, n)) for m, fn in methods.items()}
        self.provided = frozenset(self._methods)

    def provides(self, *methods: str) -> bool:
        """Whether the user wrote every one of ``methods``."""
        return all(m in self.provided for m in methods)

    def limits(self) -> JointLimits:
        """The limits of the model the engine was wrapped for."""
        return self._facts.limits

    @property
    def identity(self) -> ModelIdentity:
        """The identity of the model the engine was wrapped for."""
        return self._facts.identity

    def __repr__(self) -> str:
        return (f"UserEngine({self.name!r}, n_dof={self.n_dof}, "
                f"provided={sorted(self.provided)})")

    # ------------------------------------------------------------------ plumbing
    def _call(self, method: str, *arrays: ArrayLike) -> FloatArray:
        """The user's ``method`` on states in the model's order; result in the model's order."""
        names = ("q", "dq", "tau" if method == "forward_dynamics" else "ddq")
        robot = self._configuration(arrays[0])
        if robot is not None:   # the user takes Pinocchio's configuration
            shape, *flat = configuration_states(robot, *arrays, names=names)
        else:
            shape, *flat = as_states(self.n_dof, *arrays, names=names)
        if self._perm is not None:
            flat = [a[:, self._perm] for a in flat]
        out = self._methods[method](*flat)
        if self._inv is not None and out.ndim >= 2:
            out = out[:, self._inv]
            if out.ndim == 3:
                out = out[:, :, self._inv]
        return restore(shape, out)

    def _configuration(self, q: ArrayLike) -> Robot | None:
        """The robot when ``q`` goes to the user as Pinocchio's configuration, else ``None``."""
        if self._robot is None or (self._angles_too and np.shape(q)[-1:] == (self.n_dof,)):
            return None
        return self._robot

    def _missing(self, method: str, *alternatives: tuple[str, ...]) -> EngineError:
        ways = " or ".join(", ".join(a) for a in alternatives)
        have = ", ".join(sorted(self.provided)) or "nothing"
        return EngineError(f"{self.name} has no {method}, and it cannot be derived without "
                           f"{ways}; the engine provides {have}")

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """The user's M(q) [kg·m²], shape (..., n, n)."""
        if not self.provides("mass_matrix"):
            raise self._missing("mass_matrix", ("mass_matrix",))
        return self._call("mass_matrix", q)

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """The user's C(q, dq) [kg·m²/s], shape (..., n, n)."""
        if not self.provides("coriolis_matrix"):
            raise self._missing("coriolis_matrix", ("coriolis_matrix",))
        return self._call("coriolis_matrix", q, dq)

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """The user's g(q) [N·m], shape (..., n); else inverse_dynamics(q, 0, 0)."""
        if self.provides("gravity_vector"):
            return self._call("gravity_vector", q)
        if self.provides("inverse_dynamics"):
            zero = np.zeros(np.shape(q)[:-1] + (self.n_dof,))
            return self._call("inverse_dynamics", q, zero, zero)
        raise self._missing("gravity_vector", ("gravity_vector",), ("inverse_dynamics",))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) [N·m], shape (..., n): inverse_dynamics(q, dq, 0) or C·dq + g."""
        if self.provides("inverse_dynamics"):
            return self._call("inverse_dynamics", q, dq, np.zeros(np.shape(dq)))
        if self.provides("coriolis_matrix"):
            return super().bias_forces(q, dq)
        raise self._missing("bias_forces", ("inverse_dynamics",),
                            ("coriolis_matrix", "gravity_vector"))

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """The user's τ [N·m], shape (..., n); else M ddq + C dq + g."""
        if self.provides("inverse_dynamics"):
            return self._call("inverse_dynamics", q, dq, ddq)
        if self.provides("mass_matrix", "coriolis_matrix"):
            return super().inverse_dynamics(q, dq, ddq)
        raise self._missing("inverse_dynamics", ("inverse_dynamics",),
                            ("mass_matrix", "coriolis_matrix", "gravity_vector"))

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """The user's ddq [rad/s²], shape (..., n); else M⁻¹(τ − C dq − g) by a solve.

        Raises:
            EngineError: neither forward_dynamics nor M with the bias forces is provided.
            InvalidModel: the user's M is singular (see :func:`singular_mass_error`).
        """
        if self.provides("forward_dynamics"):
            return self._call("forward_dynamics", q, dq, tau)
        if not (self.provides("mass_matrix") and (self.provides("inverse_dynamics")
                                                  or self.provides("coriolis_matrix"))):
            raise self._missing("forward_dynamics", ("forward_dynamics",),
                                ("mass_matrix", "inverse_dynamics"),
                                ("mass_matrix", "coriolis_matrix", "gravity_vector"))
        robot = self._configuration(q)
        if robot is not None:
            shape, Q, V, T = configuration_states(robot, q, dq, tau,
                                                  names=("q", "dq", "tau"))
        else:
            shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))
        M = self.mass_matrix(Q)
        self.check_mass(M)
        try:
            ddq = solve_spd(M, T - self.bias_forces(Q, V))
        except np.linalg.LinAlgError:
            raise self.singular_error(M) from None
        return restore(shape, ddq)

    def singular_error(self, mass_matrix: FloatArray | None = None) -> InvalidModel:
        """The singular-M error, worded for the user's M (the URDF may well be fine)."""
        names = massless_joints(mass_matrix, self.joint_names) if mass_matrix is not None else []
        which = f" (zero diagonal at {', '.join(names)})" if names else ""
        return InvalidModel(f"{self.name}: the M(q) of your engine is singular{which}; check "
                            "your mass_matrix against the reference with `urdfdyn check`",
                            joint=names[0] if names else None)

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """The user's kinetic energy [J], shape (...); else ½ dqᵀ M dq."""
        if self.provides("kinetic_energy"):
            return self._call("kinetic_energy", q, dq)
        if self.provides("mass_matrix"):
            dq = np.asarray(dq, dtype=float)
            return 0.5 * np.einsum("...i,...ij,...j->...", dq, self.mass_matrix(q), dq)
        raise self._missing("kinetic_energy", ("kinetic_energy",), ("mass_matrix",))

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """The user's potential energy [J], shape (...); else ``V(q) = ∫₀¹ g(s q)·q ds``.

        The derived V is zero at q = 0 (energy audits use differences of V only); the integral
        is Gauss–Legendre with 8 nodes on segments of at most 0.5 rad (or m) of ``|q|₁`` (at
        most 256 segments), exact to rounding for the trigonometric polynomials of a chain's
        gravity. Non-finite states give NaN.
        """
        if self.provides("potential_energy"):
            return self._call("potential_energy", q)
        if not (self.provides("gravity_vector") or self.provides("inverse_dynamics")):
            raise self._missing("potential_energy", ("potential_energy",), ("gravity_vector",),
                                ("inverse_dynamics",))
        if self._robot is not None:   # the line integral runs in urdfdyn's angles
            q = self._robot.angles_from_q(self._robot.configuration(q))
        shape, Q = as_states(self.n_dof, q)
        span = np.abs(Q).sum(axis=1)
        span = float(np.max(span, where=np.isfinite(span), initial=0.0))
        segments = int(min(_MAX_SEGMENTS, max(1, np.ceil(span / 0.5))))
        edges = np.linspace(0.0, 1.0, segments + 1)
        half = 0.5 * np.diff(edges)
        s = (edges[:-1, None] + half[:, None] * (_GL_NODES + 1.0)).ravel()       # (S,)
        w = (half[:, None] * _GL_WEIGHTS).ravel()
        points = s[:, None, None] * Q[None]                                        # (S, B, n)
        g = self.gravity_vector(points.reshape(-1, self.n_dof)).reshape(points.shape)
        return restore(shape, np.einsum("s,sbi,bi->b", w, g, Q))


def _tail(method: str, n: int) -> tuple[int, ...]:
    if method in ("mass_matrix", "coriolis_matrix"):
        return (n, n)
    return () if method.endswith("energy") else (n,)


def _name_of(obj: object) -> str:
    if obj is None:
        return "functions"
    name = getattr(obj, "name", None)
    return name if isinstance(name, str) and name else type(obj).__name__


def wrap_engine(obj: object, description: object, *, joint_names: Sequence[str] | None = None,
                functions: Mapping[str, Callable[..., Any]] | None = None) -> UserEngine:
    """Wrap a user's engine into the :class:`Engine` contract, once.

    Args:
        obj: any object with some protocol methods (single-state or batched), an
            :class:`Engine`, or ``None`` when only ``functions`` are given.
        description: the model the engine is for: a :class:`~urdfdyn.model.robot.Robot`, a
            :class:`RobotDescription`, a :class:`~urdfdyn.model.arm.PlanarArm` or a reference
            :class:`Engine`; it gives ``n_dof``, ``joint_names``, limits and identity. ``None``
            takes ``n_dof`` and ``joint_names`` from the object (no limits).
        joint_names: the user's joint order by name when it differs from the model's (default:
            the object's own ``joint_names``, used only when they match the model's names).
        functions: protocol methods as plain functions (``compute_torques`` allowed), overriding
            the object's.

    Returns:
        A :class:`UserEngine`.

    Raises:
        InvalidInput: the object's ``n_dof`` differs from the model's, unknown joint names, or
            an unknown function name.
        EngineError: the object provides none of the protocol methods.
    """
    facts = _facts(description, obj)
    name = _name_of(obj)
    if isinstance(obj, UserEngine):   # wrapped before: wrap the user's own methods again
        functions = {**obj.functions, **(functions or {})}
        joint_names = joint_names if joint_names is not None else obj.user_joint_names
        name, obj = obj.name, obj.wrapped
        if obj is None or isinstance(obj, Engine):
            obj = None
    methods = user_functions(obj, functions or {})
    if not methods:
        raise EngineError(f"{_name_of(obj)} has none of the protocol methods "
                          f"({', '.join(PROTOCOL_METHODS)}, or compute_torques)")
    own_n = obj.n_dof if isinstance(obj, Engine) else getattr(obj, "n_dof", None)
    if own_n is not None and int(own_n) != facts.n_dof:
        raise InvalidInput(f"the engine has {own_n} DOF but the reference has {facts.n_dof}")
    names = joint_names
    if names is None and obj is not None:
        names = obj.joint_names if isinstance(obj, Engine) else getattr(obj, "joint_names", None)
    perm = None
    if names is not None and facts.joint_names:
        perm = _permutation(names, facts.joint_names, explicit=joint_names is not None)
    configuration = bool(getattr(obj, "accepts_configuration", False)) and \
        facts.robot is not None and facts.robot.nq != facts.n_dof
    if configuration and perm is not None:
        raise InvalidInput(f"{name} takes Pinocchio configurations (accepts_configuration), "
                           "whose order is the model's: give its arrays in the model's joint "
                           f"order ({', '.join(facts.joint_names[:8])}, ...), not joint_names")
    engine = UserEngine(obj, methods, facts, perm, name, configuration)
    if isinstance(obj, Engine):   # the contract: every method takes batches
        for method in engine._methods.values():
            method.batched = True
    return engine
