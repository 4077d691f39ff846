r"""urdfdyn's own rigid-body-tree dynamics: numpy RNEA and CRBA from the URDF as yourdfpy reads it.

A second parser (yourdfpy, not urdfdom) and a second implementation (this module, not
Pinocchio), so that a disagreement with :class:`~urdfdyn.PinocchioDynamics` points at a URDF
interpretation problem: inertia frame rotations, joint origins, axes, fixed-joint merging.

Model: every revolute, continuous or prismatic joint moves one body; links attached by fixed
joints are merged into the body of their nearest moving ancestor (their inertia moved into its
frame); links fixed to the root are the static base. Body frames are the URDF child-link frames.
Axes are normalised (as urdfdom does); a zero axis is refused.

Spatial algebra (Featherstone's notation, motion ``[ω; v]``, force ``[n; f]``, both in body
coordinates): with ``X_i`` the transform from the parent body to body i and ``S_i`` the joint's
motion subspace (``[a; 0]`` revolute, ``[0; a]`` prismatic),

.. math::
    v_i = X_i v_{λ(i)} + S_i \dot q_i,\quad
    a_i = X_i a_{λ(i)} + S_i \ddot q_i + v_i \times S_i \dot q_i,\quad
    f_i = I_i a_i + v_i \times^* I_i v_i,\quad
    \tau_i = S_i^T f_i,\; f_{λ(i)} \mathrel{+}= X_i^T f_i,

starting from ``a_0 = −g`` (gravity −z, 9.81 m/s² like Pinocchio's default). CRBA accumulates
composite inertias ``I^c_{λ(i)} += X_i^T I^c_i X_i``. Every step works on the whole batch; loops
run over bodies only.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, cast

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidUrdf, UnsupportedJoint
from ._spatial import cross_force, cross_motion, motion_transform, rotation
from ._tree_build import TreeBody, TreeBuilder, urdf_model
from .base import Engine, FloatArray, JointLimits, ModelIdentity
from .batching import as_states, restore

if TYPE_CHECKING:
    from ..model.robot import Robot
    from ..model.urdf_text import UrdfText

__all__ = ["TreeDynamics", "TreeBody"]

_CHUNK = 512  # states per block where (B, bodies, 6, 6) arrays are kept (bounds memory)


class TreeDynamics(TreeBuilder, Engine):
    """Dynamics of a fixed-base kinematic tree, computed by urdfdyn (RNEA, CRBA).

    The tree's joints are revolute, continuous, prismatic and fixed; the URDF is parsed by
    yourdfpy.

    Args:
        source: a URDF path, an example-robot-data name, a :class:`~urdfdyn.model.robot.Robot` or a
            :class:`~urdfdyn.model.urdf_text.UrdfText`.
        gravity: magnitude of gravity along −z [m/s²] (9.81, Pinocchio's default).
        mimic: ``"error"`` (default) refuses mimic joints; ``"independent"`` treats them as
            independent joints, as Pinocchio does when built without mimic support. Coupled
            mimic joints: :func:`urdfdyn.engines._mimic.tree_engine` (the ``tree`` engine of
            :func:`urdfdyn.build_engine` follows the robot's ``mimic``).

    Attributes:
        robot: the loaded :class:`~urdfdyn.model.robot.Robot`, or ``None`` when built from
            :class:`~urdfdyn.model.urdf_text.UrdfText`.
        n_dof: number of moving joints (nv); a continuous joint takes one angle.
        joint_names: the moving joints, depth first (children in joint-name order, like urdfdom).
        bodies: the :class:`TreeBody` list, in ``joint_names`` order.

    Raises:
        UnsupportedJoint: a floating base, a floating or planar joint, or a mimic joint (unless
            ``mimic="independent"``).
        InvalidUrdf: no single root link, a loop, a zero joint axis, or non-finite numbers.
    """

    name = "tree"

    def __init__(self, source: str | os.PathLike[str] | Robot | UrdfText, *,
                 gravity: float = 9.81, mimic: str = "error"):
        if mimic not in ("error", "independent"):   # coupled: engines/_mimic.py (tree_engine)
            raise InvalidUrdf(f"mimic must be 'error' or 'independent', got {mimic!r} (coupled "
                              "mimic joints: urdfdyn.build_engine('tree', robot))")
        urdf, text, robot = urdf_model(source)
        self.robot = robot
        self.where = where = text.where
        self._identity = ModelIdentity(
            name=str(urdf.robot.name), source=None if robot is None else str(robot.source),
            urdf_sha256=hashlib.sha256(text.text.encode("utf-8")).hexdigest())
        if robot is not None and robot.floating_base:
            raise UnsupportedJoint(f"{robot.name} has a floating base (free-flyer root joint); "
                                   "the tree engine handles fixed-base robots only (use "
                                   "PinocchioDynamics for its dynamics)", joint="root_joint",
                                   path=robot.urdf.path)
        self.gravity = float(gravity)
        try:
            self._build(urdf.robot, mimic)
        except InvalidUrdf as exc:  # name the file in every message
            if exc.path is not None or where == "<string>":
                raise
            # an InvalidUrdf's link is a name (the base class also allows a link index)
            raise type(exc)(str(exc), path=where, line=exc.line,
                            link=cast("str | None", exc.link), joint=exc.joint) from None
        self.n_dof = len(self.bodies)
        self.joint_names = tuple(b.joint for b in self.bodies)
        self._limits = self._read_limits()

    @property
    def position_limits(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) joint limits [rad or m], ±inf for continuous joints or none given."""
        return self._limits.position

    def limits(self) -> JointLimits:
        """The URDF's ``<limit>`` and ``<dynamics>`` of the moving joints (0 or missing: none)."""
        return self._limits

    @property
    def identity(self) -> ModelIdentity:
        """The URDF's robot name, source and SHA-256."""
        units = tuple("m" if b.kind == "prismatic" else "rad" for b in self.bodies)
        return replace(self._identity, joint_units=units)

    def __repr__(self) -> str:
        return f"TreeDynamics({self.where!r}, n_dof={self.n_dof})"

    # ------------------------------------------------------------------ kinematics
    def _transforms(self, Q: FloatArray) -> list[FloatArray]:
        """X_i (B, 6, 6) for every body, parent coordinates to body coordinates."""
        out = []
        B = len(Q)
        for i, b in enumerate(self.bodies):
            if b.kind == "prismatic":
                R = np.broadcast_to(b.rotation, (B, 3, 3))
                r = b.translation + (Q[:, i, None] * (b.rotation @ b.axis))
            else:
                R = b.rotation @ rotation(b.axis, Q[:, i])
                r = np.broadcast_to(b.translation, (B, 3))
            out.append(motion_transform(np.swapaxes(R, -1, -2), r))
        return out

    def _rnea(self, Q: FloatArray, V: FloatArray, A: FloatArray, gravity: bool = True,
              X: list[FloatArray] | None = None) -> FloatArray:
        """τ for (B, n) arrays; ``gravity=False`` drops the base acceleration."""
        B, n = Q.shape
        X = self._transforms(Q) if X is None else X
        a0 = np.zeros((B, 6))
        if gravity:
            a0[:, 5] = self.gravity           # a_0 = −g: the base accelerates upward
        # filled in body order (parents come first): entry i is body i's
        v: list[FloatArray] = []
        acc: list[FloatArray] = []
        f: list[FloatArray] = []
        for i, b in enumerate(self.bodies):
            vp = np.zeros((B, 6)) if b.parent < 0 else v[b.parent]
            ap = a0 if b.parent < 0 else acc[b.parent]
            Sqd = V[:, i, None] * b.S
            vi = np.einsum("bij,bj->bi", X[i], vp) + Sqd
            v.append(vi)
            a = np.einsum("bij,bj->bi", X[i], ap) + A[:, i, None] * b.S + cross_motion(vi, Sqd)
            acc.append(a)
            Iv = vi @ b.inertia.T
            f.append(a @ b.inertia.T + cross_force(vi, Iv))
        tau = np.empty((B, n))
        for i in range(n - 1, -1, -1):
            b = self.bodies[i]
            tau[:, i] = f[i] @ b.S
            if b.parent >= 0:
                f[b.parent] = f[b.parent] + np.einsum("bji,bj->bi", X[i], f[i])
        return tau

    def _crba(self, Q: FloatArray) -> FloatArray:
        """M(q) by the composite-rigid-body algorithm, (B, n, n)."""
        B, n = Q.shape
        X = self._transforms(Q)
        Ic = [np.broadcast_to(b.inertia, (B, 6, 6)).copy() for b in self.bodies]
        M = np.zeros((B, n, n))
        for i in range(n - 1, -1, -1):
            b = self.bodies[i]
            if b.parent >= 0:
                Ic[b.parent] += np.swapaxes(X[i], 1, 2) @ Ic[i] @ X[i]
            F = Ic[i] @ b.S                   # (B, 6)
            M[:, i, i] = F @ b.S
            j = i
            while self.bodies[j].parent >= 0:
                F = np.einsum("bji,bj->bi", X[j], F)
                j = self.bodies[j].parent
                M[:, i, j] = M[:, j, i] = F @ self.bodies[j].S
        return M

    def _chunks(self, fn: Callable[..., FloatArray], *arrays: FloatArray) -> FloatArray:
        B = len(arrays[0])
        if B <= _CHUNK:
            return fn(*arrays)
        return np.concatenate([fn(*(a[s:s + _CHUNK] for a in arrays))
                               for s in range(0, B, _CHUNK)])

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q) by CRBA [kg·m², kg·m, kg], shape (..., n, n)."""
        shape, Q = as_states(self.n_dof, q)
        return restore(shape, self._chunks(self._crba, Q))

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """τ = RNEA(q, dq, ddq) [N·m or N], shape (..., n)."""
        shape, Q, V, A = as_states(self.n_dof, q, dq, ddq)
        return restore(shape, self._chunks(self._rnea, Q, V, A))

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """g(q) = RNEA(q, 0, 0), shape (..., n)."""
        shape, Q = as_states(self.n_dof, q)
        zero = np.zeros_like(Q)
        return restore(shape, self._chunks(self._rnea, Q, zero, zero))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C(q, dq)·dq + g(q) = RNEA(q, dq, 0), shape (..., n)."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        return restore(shape, self._chunks(self._rnea, Q, V, np.zeros_like(V)))

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """The Christoffel C(q, dq) by polarization of RNEA, shape (..., n, n).

        ``h(u) = RNEA(q, u, 0)`` without gravity is the quadratic form ``Γ(u, u)``, Γ symmetric
        in its velocity slots, so column k of C is ``½[h(e_k + dq) − h(e_k) − h(dq)]``: exact,
        n + 2 recursions per state, the body transforms computed once.
        """
        shape, Q, V = as_states(self.n_dof, q, dq)

        def block(Qb: FloatArray, Vb: FloatArray) -> FloatArray:
            B, n = Qb.shape
            X = self._transforms(Qb)
            zero = np.zeros((B, n))
            eye = np.eye(n)

            def h(vel: FloatArray) -> FloatArray:
                return self._rnea(Qb, vel, zero, gravity=False, X=X)

            hv = h(Vb)
            cols = [0.5 * (h(Vb + eye[k]) - h(np.broadcast_to(eye[k], (B, n))) - hv)
                    for k in range(n)]
            return np.stack(cols, axis=-1)

        return restore(shape, self._chunks(block, Q, V))

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Ddq = M⁻¹ (τ − RNEA(q, dq, 0)) by a linear solve, shape (..., n).

        Raises:
            InvalidModel: a joint moves no mass (see :meth:`Engine.singular_error`).
        """
        shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))

        def block(Qb: FloatArray, Vb: FloatArray, Tb: FloatArray) -> FloatArray:
            rhs = Tb - self._rnea(Qb, Vb, np.zeros_like(Vb))
            M = self._crba(Qb)
            self.check_mass(M)
            try:
                return cast(FloatArray, np.linalg.solve(M, rhs[..., None])[..., 0])
            except np.linalg.LinAlgError:
                raise self.singular_error(M) from None

        return restore(shape, self._chunks(block, Q, V, T))

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Σ ½ vᵢᵀ Iᵢ vᵢ over the moving bodies [J], shape (...)."""
        shape, Q, V = as_states(self.n_dof, q, dq)

        def block(Qb: FloatArray, Vb: FloatArray) -> FloatArray:
            X = self._transforms(Qb)
            v: list[FloatArray] = []   # body order: parents come first
            energy = np.zeros(len(Qb))
            for i, b in enumerate(self.bodies):
                vp = np.zeros((len(Qb), 6)) if b.parent < 0 else v[b.parent]
                vi = np.einsum("bij,bj->bi", X[i], vp) + Vb[:, i, None] * b.S
                v.append(vi)
                energy += 0.5 * np.einsum("bi,ij,bj->b", vi, b.inertia, vi)
            return energy

        return restore(shape, self._chunks(block, Q, V))

    def body_poses(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """World rotation (..., n, 3, 3) and origin (..., n, 3) [m] of every body frame."""
        shape, Q = as_states(self.n_dof, q)
        B = len(Q)
        Rw = np.empty((B, self.n_dof, 3, 3))
        pw = np.empty((B, self.n_dof, 3))
        for i, b in enumerate(self.bodies):
            if b.kind == "prismatic":
                R = np.broadcast_to(b.rotation, (B, 3, 3))
                t = b.translation + Q[:, i, None] * (b.rotation @ b.axis)
            else:
                R = b.rotation @ rotation(b.axis, Q[:, i])
                t = np.broadcast_to(b.translation, (B, 3))
            if b.parent < 0:
                Rw[:, i], pw[:, i] = R, t
            else:
                Rp, pp = Rw[:, b.parent], pw[:, b.parent]
                Rw[:, i] = Rp @ R
                pw[:, i] = pp + np.einsum("bij,bj->bi", Rp, t)
        return restore(shape, Rw), restore(shape, pw)

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """Σ mᵢ g zᵢ over the moving bodies [J], shape (...).

        The static base is left out, like Pinocchio.
        """
        shape, Q = as_states(self.n_dof, q)
        Rw, pw = self.body_poses(Q)
        masses = np.array([b.mass for b in self.bodies])
        coms = np.array([b.com for b in self.bodies])
        z = pw[..., 2] + np.einsum("bnj,nj->bn", Rw[..., 2, :], coms)
        return restore(shape, self.gravity * (z @ masses))
