r"""The engine contract: :class:`Engine`, the abstract base every urdfdyn engine inherits.

An engine computes the rigid-body dynamics

.. math::
    M(q)\,\ddot q + C(q, \dot q)\,\dot q + g(q) = \tau

of one model. Every method takes array-likes and returns float arrays: a single state has shape
``(n,)``, a batch ``(..., n)``, and results keep the leading axes (``mass_matrix`` returns
``(..., n, n)``, the energies ``(...)``). ``n`` is the number of joint velocities (nv); joint
angles are given as nv numbers even for continuous joints.

What every engine also provides, so that consumers never probe for attributes:

* ``n_dof`` and ``joint_names`` (one name per velocity, the URDF's joint names);
* :meth:`Engine.limits`, one :class:`JointLimits` (position, velocity, effort, damping, friction);
* :attr:`Engine.identity`, a :class:`ModelIdentity` (name, source, URDF sha256) for metadata;
* one policy for a singular mass matrix: :func:`singular_mass_error` builds the
  :class:`~urdfdyn.errors.InvalidModel` naming the joints that move no mass; no engine returns NaN
  or raises numpy's ``LinAlgError`` instead.

``bias_forces`` (C·dq + g) and ``inverse_dynamics`` (M·ddq + C·dq + g) have defaults derived from
the other methods; engines override them with faster recursions.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidModel

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["Engine", "Dynamics", "JointLimits", "ModelIdentity", "PROTOCOL_METHODS",
           "singular_mass_error", "massless_joints", "SingleState"]

FloatArray = NDArray[np.float64]

PROTOCOL_METHODS = ("mass_matrix", "coriolis_matrix", "gravity_vector", "inverse_dynamics",
                    "forward_dynamics", "kinetic_energy", "potential_energy")
"""The protocol's method names, in report order."""


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Limits and passive parameters of a model's joints, one entry per velocity, each (n,).

    Attributes:
        lower, upper: position limits [rad or m]; ``∓inf`` where there is none (continuous
            joints, or a URDF with no or an empty ``<limit>`` range).
        velocity: velocity limits [rad/s or m/s]; ``inf`` where none (a URDF 0 means none).
        effort: torque or force limits [N·m or N]; ``inf`` where none (a URDF 0 means none).
        damping: viscous damping of ``<dynamics>`` [N·m·s/rad or N·s/m]; 0 where none.
        friction: Coulomb friction of ``<dynamics>`` [N·m or N]; 0 where none.
    """

    lower: FloatArray
    upper: FloatArray
    velocity: FloatArray
    effort: FloatArray
    damping: FloatArray
    friction: FloatArray

    def __post_init__(self) -> None:
        n = len(self.lower)
        for name in ("lower", "upper", "velocity", "effort", "damping", "friction"):
            value = np.array(getattr(self, name), dtype=float).reshape(-1)
            if value.shape != (n,):
                raise ValueError(f"JointLimits.{name} has shape {value.shape}, expected ({n},)")
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @classmethod
    def unlimited(cls, n: int) -> JointLimits:
        """No limits, no damping and no friction for ``n`` velocities."""
        inf = np.full(n, np.inf)
        return cls(lower=-inf, upper=inf, velocity=inf, effort=inf, damping=np.zeros(n),
                   friction=np.zeros(n))

    @property
    def n(self) -> int:
        """Number of velocities."""
        return len(self.lower)

    @property
    def position(self) -> tuple[FloatArray, FloatArray]:
        """``(lower, upper)`` [rad or m], shape (n,) each."""
        return self.lower, self.upper

    def as_dict(self) -> dict[str, FloatArray]:
        """The six arrays by name.

        The keys are ``lower``, ``upper``, ``velocity``, ``effort``, ``damping`` and ``friction``.
        """
        return {name: getattr(self, name) for name in
                ("lower", "upper", "velocity", "effort", "damping", "friction")}


@dataclass(frozen=True)
class ModelIdentity:
    """What an engine's model is, for trajectory metadata and for matching runs to URDFs.

    Attributes:
        name: the robot or arm name.
        source: the path or example-robot-data name it was loaded from (``None`` when built in
            Python).
        urdf_sha256: SHA-256 of the URDF text the model was built from (of the emitted URDF for
            a planar arm); ``None`` when the engine has no URDF.
        joint_units: per velocity, ``"rad"`` or ``"m"`` (prismatic axes).
    """

    name: str
    source: str | None = None
    urdf_sha256: str | None = None
    joint_units: tuple[str, ...] = field(default=())


def massless_joints(mass_matrix: FloatArray, joint_names: Sequence[str]) -> list[str]:
    """The joints whose diagonal entry of M is (numerically) zero in any state of the batch.

    Args:
        mass_matrix: M, shape (..., n, n).
        joint_names: n names.

    Returns:
        The names, in joint order (empty when no diagonal entry vanishes).
    """
    M = np.asarray(mass_matrix, dtype=float)
    diag = np.abs(np.diagonal(M, axis1=-2, axis2=-1)).reshape(-1, M.shape[-1])
    return [joint_names[int(j)] for j in np.flatnonzero(_massless(diag).any(axis=0))]


MASSLESS_RATIO = 1e-12
"""A joint moves no mass when its diagonal entry of M is at most this fraction of the largest
diagonal entry (over the batch): M is then singular to working precision (κ(M) >= 1e12)."""


def _massless(diag: FloatArray) -> NDArray[np.bool_]:
    """Per entry of ``|diag M|`` (B, n): numerically zero.

    Non-finite entries (from a non-finite q) say nothing about mass and are not flagged.
    """
    finite = np.isfinite(diag)
    scale = float(np.max(diag, where=finite, initial=0.0))
    return finite & (diag <= MASSLESS_RATIO * scale)


def singular_mass_error(joint_names: Sequence[str], mass_matrix: FloatArray | None = None,
                        *, where: str | None = None) -> InvalidModel:
    """The one error every engine raises when M(q) is singular.

    Args:
        joint_names: the engine's joint names.
        mass_matrix: M at the offending state(s), shape (..., n, n), to name the joints whose
            diagonal vanishes; ``None`` when it is not at hand.
        where: the model's name or file, for the message.

    Returns:
        An :class:`~urdfdyn.errors.InvalidModel` with ``joint`` set to the first such joint.
    """
    names = massless_joints(mass_matrix, joint_names) if mass_matrix is not None else []
    subject = f"{where}: " if where else ""
    if names:
        which = ", ".join(names)
        message = (f"{subject}M(q) is singular: joint(s) {which} move no mass (their diagonal "
                   f"of M is at most {MASSLESS_RATIO:g} of the largest: their subtree has no, or "
                   "a negligible, mass or inertia about the joint axis); give the links an "
                   "<inertial> or fix the joint (see `urdfdyn inspect`)")
    else:
        together = _null_joints(mass_matrix, joint_names) if mass_matrix is not None else []
        which = (f": moving {', '.join(together)} together in one combination moves no mass"
                 if together else ": the joints move no mass in some combination")
        message = (f"{subject}M(q) is singular{which} (e.g. a massless floating base with one "
                   "joint below it); check the links' <inertial> (see `urdfdyn inspect`)")
        names = together[:1]
    return InvalidModel(message, joint=names[0] if names else None)


def _null_joints(mass_matrix: FloatArray, joint_names: Sequence[str]) -> list[str]:
    """The joints of the direction M moves least, at the state of the batch nearest singular.

    The eigenvector of M's smallest eigenvalue; its entries at least 0.1 of its largest (a
    combination of those velocities moves (numerically) no mass). Empty for non-finite M.
    """
    M = np.asarray(mass_matrix, dtype=float)
    n = M.shape[-1]
    M = M.reshape(-1, n, n)
    M = M[np.isfinite(M).all(axis=(1, 2))]
    if not len(M) or not n:
        return []
    w, v = np.linalg.eigh(0.5 * (M + np.swapaxes(M, 1, 2)))
    ratio = w[:, 0] / np.maximum(np.abs(w[:, -1]), np.finfo(float).tiny)
    k = int(np.argmin(ratio))
    direction = np.abs(v[k, :, 0])
    return [joint_names[int(i)] for i in np.flatnonzero(direction >= 0.1 * direction.max())]


class Engine(abc.ABC):
    """Abstract base of every urdfdyn engine (see the module docstring for the contract).

    Subclasses set ``name`` (class attribute, the registry name), ``n_dof`` and ``joint_names``
    in ``__init__`` and implement the abstract methods; shapes and units are those of the
    docstrings below.
    """

    name: ClassVar[str] = "engine"
    accepts_configuration: ClassVar[bool] = False
    """Whether ``q`` may also be Pinocchio's configuration (nq numbers: a free flyer's position
    and unit quaternion, continuous joints as (cos, sin); see :mod:`urdfdyn.model.configuration`)
    besides joint angles (nv). Simulations of floating-base robots keep that configuration as
    their state and hand it to such engines directly; other engines get joint angles."""
    n_dof: int
    joint_names: tuple[str, ...]

    # ------------------------------------------------------------------ the protocol
    @abc.abstractmethod
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """Joint-space inertia M(q) [kg·m²], shape (..., n, n), symmetric positive definite."""

    @abc.abstractmethod
    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Coriolis/centrifugal matrix C(q, dq) [kg·m²/s], shape (..., n, n).

        Only C·dq is unique.
        """

    @abc.abstractmethod
    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """Generalized gravity g(q) = ∂V/∂q [N·m], shape (..., n)."""

    @abc.abstractmethod
    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Joint accelerations ddq = M⁻¹(τ − C dq − g) [rad/s²], shape (..., n).

        Raises:
            InvalidModel: M(q) is singular (see :func:`singular_mass_error`).
        """

    @abc.abstractmethod
    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Kinetic energy ½ dqᵀ M dq [J], shape (...)."""

    @abc.abstractmethod
    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """Gravitational potential energy [J], shape (...); zero when all masses are at z = 0."""

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """Joint torques τ = M ddq + C dq + g [N·m], shape (..., n).

        The default evaluates M and :meth:`bias_forces`; engines override it with a recursion.
        """
        M = self.mass_matrix(q)
        return np.einsum("...ij,...j->...i", M, np.asarray(ddq, dtype=float)) + \
            self.bias_forces(q, dq)

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) [N·m], shape (..., n) (the default from the two methods)."""
        dq = np.asarray(dq, dtype=float)
        return np.einsum("...ij,...j->...i", self.coriolis_matrix(q, dq), dq) + \
            self.gravity_vector(q)

    # ------------------------------------------------------------------ the model
    def limits(self) -> JointLimits:
        """The model's joint limits, damping and friction (default: none)."""
        return JointLimits.unlimited(self.n_dof)

    @property
    def identity(self) -> ModelIdentity:
        """Name, source and URDF hash of the model (default: the class name only)."""
        return ModelIdentity(name=type(self).__name__)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.identity.name!r}, n_dof={self.n_dof})"

    # ------------------------------------------------------------------ one state at a time
    def single_state(self) -> SingleState:
        """Plain callables for one state at a time (what a simulator calls at every stage).

        The default wraps the protocol methods; an engine with a cheaper single-state path (for
        example one library call on preallocated arrays) overrides this. The callables must give
        the protocol methods' values for one state (shape (n,)).
        """
        def forward(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
            return np.asarray(self.forward_dynamics(q, dq, tau), dtype=float)

        def mass(q: FloatArray) -> FloatArray:
            return np.asarray(self.mass_matrix(q), dtype=float)

        def momentum_rate(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
            C = np.asarray(self.coriolis_matrix(q, dq), dtype=float)
            return tau - np.asarray(self.gravity_vector(q), dtype=float) + C.T @ dq

        def energies(Q: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
            return (np.asarray(self.kinetic_energy(Q, V), dtype=float),
                    np.asarray(self.potential_energy(Q), dtype=float))

        return SingleState(forward_dynamics=forward, mass_matrix=mass,
                           momentum_rate=momentum_rate, energies=energies)

    # ------------------------------------------------------------------ the singular-M policy
    def singular_error(self, mass_matrix: FloatArray | None = None) -> InvalidModel:
        """:func:`singular_mass_error` for this engine's joints and model name."""
        return singular_mass_error(self.joint_names, mass_matrix, where=self.identity.name)

    def check_mass(self, mass_matrix: FloatArray) -> None:
        """Raise :meth:`singular_error` when a joint of ``mass_matrix`` (B, n, n) moves no mass.

        O(B·n): engines call it on the M they solve with.
        """
        M = np.asarray(mass_matrix)
        if not M.size:
            return
        diag = np.diagonal(M, axis1=-2, axis2=-1)
        if diag.size <= 64:   # one state or a few: Python's min/max beat numpy's call overhead
            d = diag.ravel().tolist()
            if min(d) > MASSLESS_RATIO * max(d):
                return
        elif diag.min() > MASSLESS_RATIO * diag.max():   # the usual case: two reductions
            return
        if _massless(np.abs(diag)).any():
            raise self.singular_error(M)

    def check_solution(self, ddq: FloatArray, q: FloatArray, *inputs: FloatArray) -> FloatArray:
        """Return ``ddq`` (B, n), or raise when it is non-finite where M is singular.

        Raises for states with finite inputs whose ``ddq`` is non-finite and whose M is singular
        (for engines that do not form M, e.g. Pinocchio's ABA).

        A finite ``ddq`` costs one ``np.isfinite`` pass; M is computed only for bad states.
        Non-finite inputs (a diverging simulation) pass through unchanged.
        """
        if math.isfinite(np.add.reduce(ddq, axis=None)):   # one reduction: all finite
            return ddq
        rows = ~np.isfinite(ddq).all(axis=-1) & np.isfinite(q).all(axis=-1)
        for x in inputs:
            rows &= np.isfinite(x).all(axis=-1)
        if rows.any():
            M = self.mass_matrix(q[rows])
            self.check_mass(M)
            if not np.all(np.linalg.eigvalsh(M)[..., 0] > 0):
                raise self.singular_error(M)
        return ddq


@runtime_checkable
class Dynamics(Protocol):
    """The duck-typed protocol a user's engine may follow instead of inheriting :class:`Engine`.

    Any subset of the protocol methods is accepted by :func:`urdfdyn.crosscheck`; a user's
    object is wrapped once into an :class:`Engine` at the boundary
    (:func:`urdfdyn.engines.user.wrap_engine`).
    """

    def mass_matrix(self, q: ArrayLike) -> ArrayLike:
        """M(q), shape (..., n, n)."""

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> ArrayLike:
        """ddq, shape (..., n)."""


@dataclass(frozen=True)
class SingleState:
    """An engine's single-state functions (see :meth:`Engine.single_state`); ``n`` = nv.

    ``q`` is what the engine's simulations keep as state: joint angles (n,) for a fixed-base
    robot; for a robot whose configuration is not a vector (a free-flyer base) and an engine with
    ``accepts_configuration``, Pinocchio's configuration (nq,) (position, unit quaternion x y z w,
    continuous joints as (cos, sin)); ``dq``, ``tau`` and the outputs keep n = nv entries. An
    engine without ``accepts_configuration`` always gets joint angles (the simulator converts).

    Attributes:
        forward_dynamics: ``(q, dq, tau) -> ddq`` [rad/s²], shape (n,), for q [rad] (n,) or
            (nq,) (see above), dq [rad/s], tau [N·m] of shape (n,).
        mass_matrix: ``q -> M(q)`` [kg·m²], shape (n, n), both triangles filled.
        momentum_rate: ``(q, dq, tau) -> dp/dt = tau − g(q) + C(q, dq)ᵀ dq`` [N·m], shape (n,):
            the rate of the canonical momentum p = M(q) dq (Hamilton's equations).
        energies: ``(Q, V) -> (kinetic, potential)`` [J], shape (B,) each, for a batch of
            states Q (B, n) or (B, nq), V (B, n).
        gravity: ``q -> g(q)`` [N·m], a new (n,) array per call, for float64 joint angles q
            [rad] (n,): ``gravity_vector``'s value. ``None`` where the engine has no cheaper path
            or its single-state q is a configuration (nq ≠ nv): callers use the protocol then.
        inverse_dynamics: ``(q, dq, ddq) -> tau`` [N·m], (n,), for float64 (n,) angles, dq
            [rad/s], ddq [rad/s²]: ``inverse_dynamics``'s value; ``None`` like ``gravity``.
    """

    forward_dynamics: Callable[[FloatArray, FloatArray, FloatArray], FloatArray]
    mass_matrix: Callable[[FloatArray], FloatArray]
    momentum_rate: Callable[[FloatArray, FloatArray, FloatArray], FloatArray]
    energies: Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]
    gravity: Callable[[FloatArray], FloatArray] | None = None
    inverse_dynamics: Callable[[FloatArray, FloatArray, FloatArray], FloatArray] | None = None
