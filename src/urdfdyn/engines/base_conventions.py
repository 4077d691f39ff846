r"""Floating-base conventions, and :func:`in_base_convention`: a user's engine in Pinocchio's.

urdfdyn (like Pinocchio) describes a free-flyer base, the root joint ``root_joint``, by

* **velocity** ``dq[:6] = (vx, vy, vz, wx, wy, wz)``: the spatial velocity of the root link's
  frame B expressed in B, linear part first (``v_B = Rᵀ ṗ``, ``ω_B``), where ``p`` is the
  position of B's origin in the world and ``R`` its orientation (body to world);
* **configuration** ``q = (x, y, z, qx, qy, qz, qw, joints...)`` (nq numbers: the position, then
  the unit quaternion of R in the order x y z w), or, in urdfdyn's angle API, nv numbers whose
  first six are the tangent vector ξ with ``q = pinocchio.integrate(model, neutral, ξ)``.

Other tools choose differently (:data:`CONVENTIONS`): Drake's quaternion floating joint orders its
velocities ``(ω_WB, v_WB)``, both in the world frame, angular first, and its positions
``(qw, qx, qy, qz, x, y, z)``; MuJoCo's free joint has ``qvel = (ṗ in the world frame, ω in the
body frame)`` and ``qpos = (x, y, z, qw, qx, qy, qz)``. Every one of these base velocities is
``v_user = T(q) v`` for an orthogonal ``T`` built from R (identity on the other joints), so an
engine derived in convention X gives Pinocchio's quantities as

.. math::
    M = T^T M_X T,\quad g = T^T g_X,\quad \tau = T^T \tau_X(q, T v, T a + \dot T v),\quad
    C = T^T (M_X \dot T + C_X T),\quad a = T^T (a_X(q, T v, T\tau) - \dot T v)

(the energies are the same numbers), where Ṫ is T with each R block replaced by
``Ṙ = R [ω_B]×`` and every other block by 0.
:func:`in_base_convention` wraps an engine that way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import EngineError, InvalidInput, UnsupportedJoint
from ._user_calls import UserMethod, user_functions
from .base import Engine
from .batching import as_states, restore

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["BaseConvention", "CONVENTIONS", "CONFIGURATION_LAYOUTS", "in_base_convention",
           "base_pose", "BaseConventionEngine", "configuration_states", "rotation_matrices"]

FloatArray = NDArray[np.float64]

_FRAME = {"local": "body", "world": "world"}

CONFIGURATION_LAYOUTS = {
    "xyzw": "(x, y, z, qx, qy, qz, qw, joints...): Pinocchio's configuration",
    "wxyz": "(x, y, z, qw, qx, qy, qz, joints...): position, then the quaternion w first (MuJoCo)",
    "wxyz-first": "(qw, qx, qy, qz, x, y, z, joints...): the quaternion w first, then the "
                  "position (Drake)",
    "angles": "nv numbers: urdfdyn's angle API (the base's six are the tangent vector ξ)",
}
"""How a base convention's engine takes ``q``; the joints after the base are Pinocchio's
(continuous joints as (cos θ, sin θ)) in every layout but ``angles``."""


@dataclass(frozen=True)
class BaseConvention:
    """A floating base's velocity and configuration convention.

    Attributes:
        name: the convention's name (a key of :data:`CONVENTIONS`, or your own).
        linear: ``"local"`` (the velocity of B's origin in B: ``Rᵀ ṗ``) or ``"world"`` (``ṗ``).
        angular: ``"local"`` (``ω_B``) or ``"world"`` (``ω_W = R ω_B``).
        angular_first: the angular part comes first in ``dq[:6]``.
        configuration: how ``q`` is laid out, a key of :data:`CONFIGURATION_LAYOUTS`.
        description: one line for messages and the README.
    """

    name: str
    linear: str = "local"
    angular: str = "local"
    angular_first: bool = False
    configuration: str = "xyzw"
    description: str = ""

    def __post_init__(self) -> None:
        for field_name in ("linear", "angular"):
            if getattr(self, field_name) not in ("local", "world"):
                raise InvalidInput(f"BaseConvention.{field_name} must be 'local' or 'world', "
                                   f"got {getattr(self, field_name)!r}")
        if self.configuration not in CONFIGURATION_LAYOUTS:
            raise InvalidInput(f"BaseConvention.configuration must be one of "
                               f"{', '.join(CONFIGURATION_LAYOUTS)}, got {self.configuration!r}")

    @property
    def velocity_words(self) -> str:
        """The base velocity in words, e.g. ``"dq[:6] = (ω_W, ṗ): world frame, angular first"``."""
        lin = "v_B" if self.linear == "local" else "ṗ"
        ang = "ω_B" if self.angular == "local" else "ω_W"
        parts = f"({ang}, {lin})" if self.angular_first else f"({lin}, {ang})"
        frames = {("local", "local"): "body frame", ("world", "world"): "world frame"}.get(
            (self.linear, self.angular), f"linear in the {_FRAME[self.linear]} frame, angular "
                                         f"in the {_FRAME[self.angular]} frame")
        order = "angular first" if self.angular_first else "linear first"
        return f"dq[:6] = {parts}: {frames}, {order}"


CONVENTIONS: dict[str, BaseConvention] = {c.name: c for c in (
    BaseConvention("pinocchio", "local", "local", False, "xyzw",
                   "Pinocchio's and urdfdyn's: body-frame velocity, linear first; q = (p, "
                   "qx qy qz qw)"),
    BaseConvention("local-angular-first", "local", "local", True, "xyzw",
                   "Featherstone's spatial-vector order: body-frame velocity, angular first"),
    BaseConvention("world-aligned", "world", "world", False, "xyzw",
                   "Pinocchio's LOCAL_WORLD_ALIGNED: (ṗ, ω_W) in the world frame, linear first"),
    BaseConvention("drake", "world", "world", True, "wxyz-first",
                   "Drake's quaternion floating joint: (ω_WB, v_WB) in the world frame, angular "
                   "first; q = (qw qx qy qz, p)"),
    BaseConvention("mujoco", "world", "local", False, "wxyz",
                   "MuJoCo's free joint: (ṗ in the world frame, ω in the body frame); q = (p, qw "
                   "qx qy qz)"),
)}
"""The named base conventions (see the module docstring)."""


def _convention(convention: str | BaseConvention, configuration: str | None) -> BaseConvention:
    if isinstance(convention, str):
        found = CONVENTIONS.get(convention)
        if found is None:
            raise InvalidInput(f"unknown base convention {convention!r}; valid: "
                               f"{', '.join(CONVENTIONS)} (or a BaseConvention)")
        convention = found
    if not isinstance(convention, BaseConvention):
        raise InvalidInput(f"a base convention is a name ({', '.join(CONVENTIONS)}) or a "
                           f"BaseConvention, got {type(convention).__name__}")
    return convention if configuration is None else replace(convention,
                                                            configuration=configuration)


# ---------------------------------------------------------------------------- rotations
def rotation_matrices(quaternion_xyzw: ArrayLike) -> FloatArray:
    """Rotation matrices (body to world) of unit quaternions (x, y, z, w), shape (..., 3, 3)."""
    x, y, z, w = np.moveaxis(np.asarray(quaternion_xyzw, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def _skew(w: FloatArray) -> FloatArray:
    """[w]×, shape (..., 3, 3), for w of shape (..., 3)."""
    zero = np.zeros(w.shape[:-1])
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    return np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1),
                     np.stack([-y, x, zero], -1)], -2)


def _require_free_flyer(robot: Robot) -> None:
    model: Any = robot.model
    if not robot.floating_base or model.njoints < 2 or \
            model.joints[1].shortname() != "JointModelFreeFlyer":
        raise UnsupportedJoint(f"{robot.name} has no free-flyer root joint: base conventions are "
                               "for floating-base robots (load with floating_base=True, or "
                               "--floating-base)", joint="root_joint")


def base_pose(robot: Robot, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The base's position and orientation for states ``q``.

    Args:
        robot: a floating-base robot (free-flyer root joint).
        q: joint angles (..., nv) or Pinocchio configurations (..., nq).

    Returns:
        ``(p, R)``: the root link's origin in the world [m], shape (..., 3), and its rotation
        matrix (body to world), shape (..., 3, 3).
    """
    _require_free_flyer(robot)
    Q = robot.configuration(q)
    return Q[..., :3].copy(), rotation_matrices(Q[..., 3:7])


def configuration_states(robot: Robot, q: ArrayLike, *arrays: ArrayLike,
                         names: tuple[str, ...] = ("q", "dq", "ddq")
                         ) -> tuple[Any, ...]:
    """``(batch shape, Q (B, nq), the other arrays (B, nv) each)`` for angles or configurations."""
    Q = robot.configuration(q)
    batch = Q.shape[:-1]
    if arrays:
        shape, *rest = as_states(robot.nv, *arrays, names=names[1:1 + len(arrays)])
        if shape != batch:
            raise InvalidInput(f"{names[1]} has batch shape {shape} but {names[0]} has {batch}; "
                               "give states with the same leading shape")
    else:
        rest = []
    return (batch, np.ascontiguousarray(Q.reshape(-1, robot.nq)), *rest)


# ---------------------------------------------------------------------------- the wrapper
def _user_configuration(robot: Robot, layout: str, Q: FloatArray) -> FloatArray:
    """Pinocchio configurations (B, nq) in ``layout`` (see :data:`CONFIGURATION_LAYOUTS`)."""
    if layout == "xyzw":
        return Q
    if layout == "angles":
        return robot.angles_from_q(Q)
    quat_wxyz = Q[:, [6, 3, 4, 5]]
    if layout == "wxyz":
        return np.concatenate([Q[:, :3], quat_wxyz, Q[:, 7:]], axis=1)
    return np.concatenate([quat_wxyz, Q[:, :3], Q[:, 7:]], axis=1)   # wxyz-first


class BaseConventionEngine:
    """A user's engine of convention X seen in Pinocchio's (see :func:`in_base_convention`).

    Its methods take urdfdyn's states (q as nv angles or Pinocchio's nq configuration, dq, ddq,
    tau in Pinocchio's base convention; single or batched) and give Pinocchio-convention
    results; only the methods the wrapped engine provides exist (``coriolis_matrix`` also needs
    its ``mass_matrix`` when T changes with time). ``accepts_configuration`` is True.

    Attributes:
        inner: the wrapped object; convention: its :class:`BaseConvention`; robot: the robot.
    """

    accepts_configuration = True
    # set per instance in __init__, only for the methods the wrapped engine makes possible
    mass_matrix: Callable[[ArrayLike], FloatArray]
    coriolis_matrix: Callable[[ArrayLike, ArrayLike], FloatArray]
    gravity_vector: Callable[[ArrayLike], FloatArray]
    inverse_dynamics: Callable[[ArrayLike, ArrayLike, ArrayLike], FloatArray]
    forward_dynamics: Callable[[ArrayLike, ArrayLike, ArrayLike], FloatArray]
    kinetic_energy: Callable[[ArrayLike, ArrayLike], FloatArray]
    potential_energy: Callable[[ArrayLike], FloatArray]

    def __init__(self, inner: object, convention: BaseConvention, robot: Robot,
                 functions: Mapping[str, Callable[..., Any]] | None = None):
        _require_free_flyer(robot)
        self.inner, self.convention, self.robot = inner, convention, robot
        self.n_dof = n = int(robot.nv)
        self.joint_names = tuple(robot.dof_names)
        own = getattr(inner, "name", None)
        base = own if isinstance(own, str) and own else (
            "functions" if inner is None else type(inner).__name__)
        self.name = f"{base} (in the {convention.name} base convention)"
        found = user_functions(inner, functions or {})
        if not found:
            raise EngineError(f"{base} has none of the protocol methods (mass_matrix, "
                              "gravity_vector, inverse_dynamics, ...) to read in the "
                              f"{convention.name} convention")
        tails = {"mass_matrix": (n, n), "coriolis_matrix": (n, n), "kinetic_energy": (),
                 "potential_energy": ()}
        self._inner = {m: UserMethod(fn, m, tails.get(m, (n,))) for m, fn in found.items()}
        if isinstance(inner, Engine):
            for user_method in self._inner.values():
                user_method.batched = True
        moving = convention.linear == "world" or convention.angular == "world"
        needs = {"mass_matrix": ("mass_matrix",), "gravity_vector": ("gravity_vector",),
                 "inverse_dynamics": ("inverse_dynamics",),
                 "coriolis_matrix": ("coriolis_matrix",) + (("mass_matrix",) if moving else ()),
                 "forward_dynamics": ("forward_dynamics",),
                 "kinetic_energy": ("kinetic_energy",), "potential_energy": ("potential_energy",)}
        for method, required in needs.items():
            if all(r in self._inner for r in required):
                setattr(self, method, getattr(self, f"_{method}"))

    def __repr__(self) -> str:
        return f"BaseConventionEngine({self.name!r}, n_dof={self.n_dof})"

    # ------------------------------------------------------------------ T(q), Ṫ(q, v)
    def _T(self, Q: FloatArray) -> FloatArray:
        """T (B, n, n) at configurations Q (B, nq)."""
        return self._maps(Q, None)[0]

    def _maps(self, Q: FloatArray, V: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        """T (B, n, n) and Ṫ (B, n, n) (zeros when V is None) at Q (B, nq), V (B, n)."""
        c, B, n = self.convention, len(Q), self.n_dof
        R = rotation_matrices(Q[:, 3:7])
        eye = np.broadcast_to(np.eye(3), (B, 3, 3))
        lin = R if c.linear == "world" else eye
        ang = R if c.angular == "world" else eye
        rows = (slice(3, 6), slice(0, 3)) if c.angular_first else (slice(0, 3), slice(3, 6))
        T = np.zeros((B, n, n))
        T[:, 6:, 6:] = np.eye(n - 6)
        T[:, rows[0], 0:3], T[:, rows[1], 3:6] = lin, ang
        Td = np.zeros((B, n, n))
        if V is None:
            return T, Td
        dR = R @ _skew(V[:, 3:6])   # Ṙ = R [ω_B]×
        if c.linear == "world":
            Td[:, rows[0], 0:3] = dR
        if c.angular == "world":
            Td[:, rows[1], 3:6] = dR
        return T, Td

    def _q(self, Q: FloatArray) -> FloatArray:
        return _user_configuration(self.robot, self.convention.configuration, Q)

    @staticmethod
    def _mv(A: FloatArray, x: FloatArray) -> FloatArray:
        return np.einsum("bij,bj->bi", A, x)

    # ------------------------------------------------------------------ the protocol
    def _mass_matrix(self, q: ArrayLike) -> FloatArray:
        shape, Q = configuration_states(self.robot, q)
        T = self._T(Q)
        M = self._inner["mass_matrix"](self._q(Q))
        return restore(shape, np.swapaxes(T, 1, 2) @ M @ T)

    def _gravity_vector(self, q: ArrayLike) -> FloatArray:
        shape, Q = configuration_states(self.robot, q)
        T = self._T(Q)
        return restore(shape, self._mv(np.swapaxes(T, 1, 2), self._inner["gravity_vector"](
            self._q(Q))))

    def _inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        shape, Q, V, A = configuration_states(self.robot, q, dq, ddq)
        T, Td = self._maps(Q, V)
        tau = self._inner["inverse_dynamics"](self._q(Q), self._mv(T, V),
                                              self._mv(T, A) + self._mv(Td, V))
        return restore(shape, self._mv(np.swapaxes(T, 1, 2), tau))

    def _coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        shape, Q, V = configuration_states(self.robot, q, dq, names=("q", "dq"))
        T, Td = self._maps(Q, V)
        Qu = self._q(Q)
        C = self._inner["coriolis_matrix"](Qu, self._mv(T, V)) @ T
        if "mass_matrix" in self._inner and np.any(Td):
            C = C + self._inner["mass_matrix"](Qu) @ Td
        return restore(shape, np.swapaxes(T, 1, 2) @ C)

    def _forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        shape, Q, V, F = configuration_states(self.robot, q, dq, tau, names=("q", "dq", "tau"))
        T, Td = self._maps(Q, V)
        a = self._inner["forward_dynamics"](self._q(Q), self._mv(T, V), self._mv(T, F))
        return restore(shape, self._mv(np.swapaxes(T, 1, 2), a - self._mv(Td, V)))

    def _kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        shape, Q, V = configuration_states(self.robot, q, dq, names=("q", "dq"))
        T = self._T(Q)
        return restore(shape, self._inner["kinetic_energy"](self._q(Q), self._mv(T, V)))

    def _potential_energy(self, q: ArrayLike) -> FloatArray:
        shape, Q = configuration_states(self.robot, q)
        return restore(shape, self._inner["potential_energy"](self._q(Q)))


def in_base_convention(engine: object, convention: str | BaseConvention, robot: object, *,
                       configuration: str | None = None,
                       functions: Mapping[str, Callable[..., Any]] | None = None
                       ) -> BaseConventionEngine:
    """An engine derived in another floating-base convention, seen in Pinocchio's.

    Args:
        engine: the user's engine (any object with some protocol methods, single-state or
            batched), whose base velocities, accelerations and forces follow ``convention`` and
            whose ``q`` follows its configuration layout.
        convention: a name of :data:`CONVENTIONS` (``"world-aligned"``, ``"drake"``,
            ``"mujoco"``, ``"local-angular-first"``, ``"pinocchio"``) or a
            :class:`BaseConvention`.
        robot: the :class:`~urdfdyn.model.robot.Robot` (or the
            :class:`~urdfdyn.engines.user.RobotDescription` a factory receives).
        configuration: overrides the convention's ``q`` layout (a key of
            :data:`CONFIGURATION_LAYOUTS`, e.g. ``"xyzw"`` for a world-aligned engine that takes
            Pinocchio's configuration, ``"angles"`` for one that takes urdfdyn's angles).
        functions: protocol methods as plain functions, overriding the engine's.

    Returns:
        A :class:`BaseConventionEngine` for ``crosscheck``, ``urdfdyn check --engine`` (return
        it from your factory) and ``simulate``.

    Raises:
        InvalidInput: an unknown convention or layout, or no robot.
        UnsupportedJoint: the robot has no free-flyer root joint.
        EngineError: the engine has none of the protocol methods.
    """
    from ..model.robot import Robot
    described = getattr(robot, "robot", robot)
    if not isinstance(described, Robot):
        raise InvalidInput("in_base_convention needs the robot (a Robot or the "
                           f"RobotDescription your factory received), got {type(robot).__name__}")
    return BaseConventionEngine(engine, _convention(convention, configuration), described,
                                functions)
