r"""urdfdyn's own rigid-body-tree dynamics: numpy RNEA and CRBA from the URDF as yourdfpy reads it.

A second parser (yourdfpy, not urdfdom) and a second implementation (this module, not
Pinocchio), so that a disagreement with :class:`~urdfdyn.PinocchioDynamics` points at a URDF
interpretation problem: inertia frame rotations, joint origins, axes, fixed-joint merging.

Model: every revolute, continuous or prismatic joint moves one body; links attached by fixed
joints are merged into the body of their nearest moving ancestor (their inertia moved into its
frame); links fixed to the root are the static base, or, for a floating base
(``robot.floating_base``), the base body moved by a free-flyer joint in Pinocchio's convention
(:mod:`urdfdyn.engines._tree_floating`: the base's six velocities come first, linear first, in the
root link's frame). Body frames are the URDF child-link frames. Axes are normalised (as urdfdom
does); a zero axis is refused.

Spatial algebra (Featherstone's notation, motion ``[ω; v]``, force ``[n; f]``, both in body
coordinates): with ``X_i`` the transform from the parent body to body i and ``S_i`` the joint's
motion subspace (``[a; 0]`` revolute, ``[0; a]`` prismatic),

.. math::
    v_i = X_i v_{λ(i)} + S_i \dot q_i,\quad
    a_i = X_i a_{λ(i)} + S_i \ddot q_i + v_i \times S_i \dot q_i,\quad
    f_i = I_i a_i + v_i \times^* I_i v_i,\quad
    \tau_i = S_i^T f_i,\; f_{λ(i)} \mathrel{+}= X_i^T f_i,

starting from ``v_0 = 0``, ``a_0 = −g`` (gravity −z, 9.81 m/s² like Pinocchio's default) for a
fixed base; a floating base is body 0 with ``v_0 = \dot q_{0:6}``, ``a_0 = \ddot q_{0:6} − R^T g``
(reordered to ``[ω; v]``) and ``τ_{0:6} = f_0``. CRBA accumulates composite inertias
``I^c_{λ(i)} += X_i^T I^c_i X_i``. Every step works on the whole batch; loops run over bodies only.

``q`` is joint angles (nv numbers) or, for a robot whose configuration is not a vector (a floating
base, continuous joints), Pinocchio's configuration (nq numbers, see
:mod:`urdfdyn.model.configuration`); a floating base's pose is read from the configuration (angles
go through :meth:`Robot.configuration <urdfdyn.model.robot.Robot.configuration>`, i.e.
``pinocchio.integrate`` from the neutral pose), everything else is this module's numpy.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput, InvalidUrdf
from ._tree_build import TreeBody, urdf_model
from ._tree_floating import FreeFlyer
from ._tree_recursion import Base, TreeRecursions
from .base import Engine, FloatArray, JointLimits, ModelIdentity
from .batching import as_states, in_blocks, restore
from .recipes import rebuilt_from, tree_arguments

if TYPE_CHECKING:
    from ..model.robot import Robot
    from ..model.urdf_text import UrdfText

__all__ = ["TreeDynamics", "TreeBody"]

_CHUNK = 512  # states per block where (B, bodies, 6, 6) arrays are kept (bounds memory)


class TreeDynamics(TreeRecursions, Engine):
    """Dynamics of a kinematic tree, fixed or floating base, computed by urdfdyn (RNEA, CRBA).

    The tree's joints are revolute, continuous, prismatic and fixed, its root fixed or (for a
    :class:`~urdfdyn.model.robot.Robot` with ``floating_base``) a free flyer; the URDF is parsed
    by yourdfpy. ``q`` may be joint angles (nv) or Pinocchio's configuration (nq).

    Args:
        source: a URDF path, an example-robot-data name, a :class:`~urdfdyn.model.robot.Robot` or a
            :class:`~urdfdyn.model.urdf_text.UrdfText`.
        gravity: magnitude of gravity along −z [m/s²] (9.81, Pinocchio's default).
        mimic: how to read mimic joints. ``None`` (default): as the robot was loaded
            (``robot.mimic``; a path or name is loaded with :func:`urdfdyn.load`'s default,
            ``"coupled"``, and so is a :class:`~urdfdyn.model.urdf_text.UrdfText`).
            ``"coupled"``: each mimic joint follows its master; ``TreeDynamics(...)`` then
            returns a :class:`~urdfdyn.engines._mimic.CoupledTreeDynamics` (this class's
            ``__new__`` builds it: the same engine protocol, reduced coordinates, not a
            ``TreeDynamics`` instance) when the URDF has mimic joints. ``"independent"``: every
            mimic joint is a free joint, as Pinocchio builds without mimic support.
            ``"error"``: mimic joints are refused. ``build_engine("tree", robot)`` is the same
            as ``TreeDynamics(robot)``.

    Attributes:
        robot: the loaded :class:`~urdfdyn.model.robot.Robot`, or ``None`` when built from
            :class:`~urdfdyn.model.urdf_text.UrdfText`.
        n_dof: number of velocities (nv): one per moving joint (a continuous joint takes one
            angle), plus six for a floating base.
        joint_names: one name per velocity: for a floating base ``root_joint.vx`` ... ``wz``
            (as :attr:`Robot.dof_names <urdfdyn.model.robot.Robot.dof_names>`), then the moving
            joints, depth first (children in joint-name order, like urdfdom).
        bodies: the :class:`TreeBody` of every moving joint, in ``joint_names`` order.
        base: the base :class:`TreeBody`: the links fixed to the root (their inertia read for a
            floating base, which moves; a static base's does not enter the dynamics).
        floating_base: whether the root is a free flyer.

    Raises:
        UnsupportedJoint: a floating or planar joint, or a mimic joint with ``mimic="error"``.
        InvalidInput: ``mimic`` is none of the above, or ``"coupled"`` for a robot loaded with
            ``mimic="independent"`` (its Pinocchio model has the mimic joints free).
        InvalidUrdf: no single root link, a loop, a zero joint axis, non-finite numbers, or (a
            floating base) Pinocchio's velocity order differs from the tree's.
    """

    name = "tree"
    accepts_configuration = True

    def __new__(cls, source: str | os.PathLike[str] | Robot | UrdfText | None = None, *,
                gravity: float = 9.81, mimic: str | None = None) -> Any:
        """A TreeDynamics, or a CoupledTreeDynamics for coupled mimic joints (see ``mimic``)."""
        from ..model.robot import Robot, load
        from ..model.urdf_text import UrdfText

        if cls is not TreeDynamics or source is None:   # a subclass, or copy/pickle: as is
            return super().__new__(cls)
        if not isinstance(source, (Robot, UrdfText)):   # a path or name: loaded once, here
            return TreeDynamics(load(source, geometry=False), gravity=gravity, mimic=mimic)
        if _mimic_choice(source, mimic) == "coupled":
            return _coupled(source, gravity)
        return super().__new__(cls)

    def __init__(self, source: str | os.PathLike[str] | Robot | UrdfText, *,
                 gravity: float = 9.81, mimic: str | None = None):
        if self.__dict__.get("_built"):   # built by __new__ (a path, or coupled mimic joints)
            return
        mimic = _mimic_choice(source, mimic)
        if mimic == "coupled":   # only here when there is nothing to couple (see __new__)
            mimic = "independent"
        urdf, text, robot = urdf_model(source)
        self.robot = robot
        self.where = where = text.where
        self._identity = ModelIdentity(
            name=str(urdf.robot.name), source=None if robot is None else str(robot.source),
            urdf_sha256=hashlib.sha256(text.text.encode("utf-8")).hexdigest())
        self.floating_base = floating = robot is not None and robot.floating_base
        self._offset = 6 if floating else 0
        self.gravity = float(gravity)
        try:
            self._build(urdf.robot, mimic, floating)
        except InvalidUrdf as exc:  # name the file in every message
            if exc.path is not None or where == "<string>":
                raise
            # an InvalidUrdf's link is a name (the base class also allows a link index)
            raise type(exc)(str(exc), path=where, line=exc.line,
                            link=cast("str | None", exc.link), joint=exc.joint) from None
        self.n_dof = self._offset + len(self.bodies)
        joints = tuple(b.joint for b in self.bodies)
        self._free: FreeFlyer | None = None
        if robot is not None and floating:
            self.joint_names = tuple(robot.dof_names[:6]) + joints
            self._free = FreeFlyer(robot, joints, self.joint_names)
        else:
            self.joint_names = joints
        self._limits = self._read_limits()
        self._built = True

    @property
    def position_limits(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) joint limits [rad or m], ±inf for continuous joints or none given."""
        return self._limits.position

    def limits(self) -> JointLimits:
        """The URDF's ``<limit>`` and ``<dynamics>`` of the moving joints (0 or missing: none).

        A floating base's six velocities have none.
        """
        return self._limits

    @property
    def identity(self) -> ModelIdentity:
        """The URDF's robot name, source and SHA-256."""
        base = ("m",) * 3 + ("rad",) * 3 if self.floating_base else ()
        units = base + tuple("m" if b.kind == "prismatic" else "rad" for b in self.bodies)
        return replace(self._identity, joint_units=units)

    def __repr__(self) -> str:
        return f"TreeDynamics({self.where!r}, n_dof={self.n_dof})"

    # ------------------------------------------------------------------ states
    def _states(self, q: ArrayLike, *others: ArrayLike, names: Sequence[str] = ("q", "dq", "ddq")
                ) -> tuple[tuple[int, ...], FloatArray, Base, list[FloatArray]]:
        """(batch shape, joint angles (B, bodies), base pose or ``None``, the others (B, nv)).

        ``q`` is joint angles (nv) or Pinocchio's configuration (nq, when nq ≠ nv); a floating
        base's pose is (rotation (B, 3, 3), position (B, 3) [m]) of the root link in the world.
        """
        robot = self.robot
        if self._free is None:
            if robot is not None and robot.nq != self.n_dof and _last_dim(q) == robot.nq:
                q = robot.angles_from_q(robot.configuration(q))   # (cos, sin) -> angles
            shape, Q, *rest = as_states(self.n_dof, q, *others, names=names)
            return shape, Q, None, rest
        config = self._free.robot.configuration(q)   # checks the quaternion, never normalises
        batch = config.shape[:-1]
        flat: list[FloatArray] = []
        if others:
            shape, *flat = as_states(self.n_dof, *others, names=names[1:])
            if shape != batch:
                raise InvalidInput(f"{names[1]} has batch shape {shape} but {names[0]} has "
                                   f"{batch}; give states with the same leading shape")
        R, p, Q = self._free.split(config.reshape(-1, self._free.nq))
        return batch, Q, (R, p), flat

    def _chunks(self, fn: Callable[..., FloatArray], *arrays: FloatArray | None,
                size: int = _CHUNK, square: bool = False) -> FloatArray:
        """:func:`in_blocks` of ``size`` states; ``square``: (B, n, n) results, ≤ 2²⁰/n² states."""
        size = min(size, max(1, 2**20 // max(1, self.n_dof) ** 2)) if square else size
        return in_blocks(fn, *arrays, size=size)

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q) by CRBA [kg·m², kg·m, kg], shape (..., n, n)."""
        shape, Q, _, _ = self._states(q)
        return restore(shape, self._chunks(self._crba, Q, square=True))

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """τ = RNEA(q, dq, ddq) [N·m or N], shape (..., n)."""
        shape, Q, base, (V, A) = self._states(q, dq, ddq)
        return restore(shape, self._chunks(self._rnea, Q, V, A, _rotation(base)))

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """g(q) = RNEA(q, 0, 0), shape (..., n)."""
        shape, Q, base, _ = self._states(q)
        zero = np.zeros((len(Q), self.n_dof))
        return restore(shape, self._chunks(self._rnea, Q, zero, zero, _rotation(base)))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) = RNEA(q, dq, 0), shape (..., n)."""
        shape, Q, base, (V,) = self._states(q, dq)
        return restore(shape, self._chunks(self._rnea, Q, V, np.zeros_like(V), _rotation(base)))

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq) with Ṁ − 2C skew-symmetric, shape (..., n, n).

        Fixed base: the Christoffel C by polarization of RNEA: ``h(u) = RNEA(q, u, 0)`` without
        gravity is the quadratic form ``Γ(u, u)``, Γ symmetric in its velocity slots, so column k
        of C is ``½[h(e_k + dq) − h(e_k) − h(dq)]``: exact, n + 2 recursions per state, the body
        transforms computed once. Floating base: from the body Jacobians
        (:meth:`~urdfdyn.engines._tree_recursion.TreeRecursions._coriolis`), as the base's
        velocities are not the derivative of coordinates.
        """
        shape, Q, _, (V,) = self._states(q, dq)
        if self.floating_base:   # (B, bodies, 6, nv) Jacobians: blocks of at most ~32 MB
            per_state = 16 * 6 * self.n_dof * (len(self.bodies) + 1)
            return restore(shape, self._chunks(self._coriolis, Q, V,
                                               size=max(1, min(_CHUNK, 2**25 // per_state))))

        def block(Qb: FloatArray, Vb: FloatArray) -> FloatArray:
            B, n = Vb.shape
            X = self._transforms(Qb)
            zero = np.zeros((B, n))
            eye = np.eye(n)

            def h(vel: FloatArray) -> FloatArray:
                return self._rnea(Qb, vel, zero, gravity=False, X=X)

            hv = h(Vb)
            cols = [0.5 * (h(Vb + eye[k]) - h(np.broadcast_to(eye[k], (B, n))) - hv)
                    for k in range(n)]
            return np.stack(cols, axis=-1)

        return restore(shape, self._chunks(block, Q, V, square=True))

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Ddq = M⁻¹ (τ − RNEA(q, dq, 0)) by a linear solve, shape (..., n).

        Raises:
            InvalidModel: a joint moves no mass (see :meth:`Engine.singular_error`).
        """
        shape, Q, base, (V, T) = self._states(q, dq, tau, names=("q", "dq", "tau"))

        def block(Qb: FloatArray, Vb: FloatArray, Tb: FloatArray,
                  Rb: FloatArray | None) -> FloatArray:
            rhs = Tb - self._rnea(Qb, Vb, np.zeros_like(Vb), Rb)
            M = self._crba(Qb)
            self.check_mass(M)
            try:
                return cast(FloatArray, np.linalg.solve(M, rhs[..., None])[..., 0])
            except np.linalg.LinAlgError:
                raise self.singular_error(M) from None

        return restore(shape, self._chunks(block, Q, V, T, _rotation(base), square=True))

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Σ ½ vᵢᵀ Iᵢ vᵢ over the moving bodies (a floating base's included) [J], shape (...)."""
        shape, Q, _, (V,) = self._states(q, dq)

        def block(Qb: FloatArray, Vb: FloatArray) -> FloatArray:
            v0, v = self._velocities(Qb, Vb, None)
            energy = np.zeros(len(Qb))
            for b, vi in zip(self.bodies, v, strict=True):
                energy += 0.5 * np.einsum("bi,ij,bj->b", vi, b.inertia, vi)
            if self.floating_base:
                energy += 0.5 * np.einsum("bi,ij,bj->b", v0, self.base.inertia, v0)
            return energy

        return restore(shape, self._chunks(block, Q, V))

    def body_velocities(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Every body's spatial velocity ``[ω; v]`` in its own frame [rad/s, m/s], (..., n_b, 6).

        The moving bodies in :attr:`bodies` order (``v`` is the velocity of the body frame's
        origin); for a floating base the base body comes first (``n_b = len(bodies) + 1``).
        """
        shape, Q, _, (V,) = self._states(q, dq)
        v0, v = self._velocities(Q, V, None)
        out = np.stack(([v0] if self.floating_base else []) + v, axis=1) if (
            v or self.floating_base) else np.zeros((len(Q), 0, 6))
        return restore(shape, out)

    def body_poses(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """World rotation (..., n_b, 3, 3) and origin (..., n_b, 3) [m] of every body frame.

        The moving bodies in :attr:`bodies` order; for a floating base the base body (the root
        link's frame) comes first (``n_b = len(bodies) + 1``).
        """
        shape, Q, base, _ = self._states(q)
        Rw, pw = self._poses(Q, base)
        if base is not None:
            Rw = np.concatenate([base[0][:, None], Rw], axis=1)
            pw = np.concatenate([base[1][:, None], pw], axis=1)
        return restore(shape, Rw), restore(shape, pw)

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """Σ mᵢ g zᵢ over the moving bodies [J], shape (...).

        A static base is left out, a floating base's mass counted, like Pinocchio.
        """
        shape, Q, base, _ = self._states(q)
        bodies = self.bodies if base is None else [self.base, *self.bodies]
        masses = np.array([b.mass for b in bodies])
        coms = np.array([b.com for b in bodies]).reshape(len(bodies), 3)

        def block(Qb: FloatArray, Rb: FloatArray | None, pb: FloatArray | None) -> FloatArray:
            Rw, pw = self._poses(Qb, None if Rb is None or pb is None else (Rb, pb))
            if Rb is not None and pb is not None:   # the floating base's own body first
                Rw = np.concatenate([Rb[:, None], Rw], axis=1)
                pw = np.concatenate([pb[:, None], pw], axis=1)
            z = pw[..., 2] + np.einsum("bnj,nj->bn", Rw[..., 2, :], coms)
            return cast(FloatArray, self.gravity * (z @ masses))

        R0, p0 = (None, None) if base is None else base
        return restore(shape, self._chunks(block, Q, R0, p0))

    __reduce_ex__ = rebuilt_from(tree_arguments)  # pickled as a recipe (engines.recipes)


def _coupled(source: Robot | UrdfText, gravity: float) -> Engine:
    """The tree engine of ``source`` with its mimic joints coupled (a TreeDynamics if none)."""
    from ..model.robot import Robot, _build
    from ._mimic import CoupledTreeDynamics

    if isinstance(source, Robot) and source.floating_base and source.mimic_joints:
        # the free flyer's tree reads its poses from a model of the same sizes: the robot with
        # its mimic joints free (the coupled robot stays this engine's robot)
        freed = _build(source.urdf, source.source, source.package_dirs, floating=True,
                       geometry=False, mimic="independent")
        return CoupledTreeDynamics(TreeDynamics(freed, gravity=gravity, mimic="independent"),
                                   robot=source)
    full = TreeDynamics(source, gravity=gravity, mimic="independent")
    return CoupledTreeDynamics(full) if full.mimic_relations() else full


def _mimic_choice(source: object, mimic: str | None) -> str:
    """``mimic`` checked, ``None`` resolved: the robot's own choice (``"coupled"`` for text).

    Raises:
        InvalidInput: not ``None``, ``"coupled"``, ``"independent"`` or ``"error"``, or
            ``"coupled"`` for a robot loaded with its mimic joints free.
    """
    from ..model.robot import Robot

    if mimic is not None and mimic not in ("coupled", "independent", "error"):
        raise InvalidInput(f"mimic must be None (as the robot was loaded), 'coupled', "
                           f"'independent' or 'error', got {mimic!r}")
    robot_choice = source.mimic if isinstance(source, Robot) else "coupled"
    if mimic == "coupled" and robot_choice == "independent":
        raise InvalidInput("mimic='coupled' needs a robot loaded with its mimic joints coupled: "
                           "load(..., mimic='coupled') (the default), not mimic='independent'")
    return robot_choice if mimic is None else mimic


def _rotation(base: Base) -> FloatArray | None:
    return None if base is None else base[0]


def _last_dim(q: ArrayLike) -> int | None:
    """The last dimension of ``q``, or ``None`` (a scalar, or not an array: refused later)."""
    try:
        shape = np.shape(q)
    except (TypeError, ValueError):
        return None
    return int(shape[-1]) if shape else None
