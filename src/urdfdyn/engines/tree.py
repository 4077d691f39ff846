"""urdfdyn's own rigid-body-tree dynamics: numpy RNEA and CRBA from the URDF as yourdfpy reads it.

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
    v_i = X_i v_{λ(i)} + S_i \\dot q_i,\\quad
    a_i = X_i a_{λ(i)} + S_i \\ddot q_i + v_i \\times S_i \\dot q_i,\\quad
    f_i = I_i a_i + v_i \\times^* I_i v_i,\\quad
    \\tau_i = S_i^T f_i,\\; f_{λ(i)} \\mathrel{+}= X_i^T f_i,

starting from ``a_0 = −g`` (gravity −z, 9.81 m/s² like Pinocchio's default). CRBA accumulates
composite inertias ``I^c_{λ(i)} += X_i^T I^c_i X_i``. Every step works on the whole batch; loops
run over bodies only.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np

from ..errors import InvalidModel, InvalidUrdf, UnsupportedJoint
from ..model.urdf_tree import UrdfTree
from ._spatial import (cross_force, cross_motion, motion_transform, rotation,
                       spatial_inertia)
from .base import Engine, JointLimits, ModelIdentity
from .batching import as_states, restore

__all__ = ["TreeDynamics", "TreeBody"]

_MOVING = ("revolute", "continuous", "prismatic")
_CHUNK = 512  # states per block where (B, bodies, 6, 6) arrays are kept (bounds memory)


class TreeBody:
    """One moving body of the tree (a moving joint and every link fixed to its child link).

    Attributes:
        joint: the moving joint's name.
        kind: ``"revolute"``, ``"continuous"`` or ``"prismatic"``.
        parent: index of the parent body, ``-1`` for the static base.
        rotation, translation: the joint frame in the parent body's frame at q = 0 (3×3, 3) [m].
        axis: unit joint axis in the joint (= body) frame.
        inertia: 6×6 spatial inertia of the merged links about the body origin.
        mass, com: mass [kg] and centre of mass in the body frame [m].
        links: the URDF links merged into this body.
    """

    def __init__(self, joint, kind, parent, rotation, translation, axis):
        self.joint, self.kind, self.parent = joint, kind, parent
        self.rotation, self.translation, self.axis = rotation, translation, axis
        self.inertia = np.zeros((6, 6))
        self.links: list[str] = []
        revolute = kind != "prismatic"
        self.S = np.concatenate([axis, np.zeros(3)] if revolute else [np.zeros(3), axis])

    @property
    def mass(self) -> float:
        return float(self.inertia[5, 5])

    @property
    def com(self) -> np.ndarray:
        m = self.mass
        if m <= 0:
            return np.zeros(3)
        cx = self.inertia[:3, 3:] / m
        return np.array([cx[2, 1], cx[0, 2], cx[1, 0]])


def _urdf_model(source):
    """(yourdfpy URDF, where-string, Robot-or-None) from a Robot, path, name or UrdfText."""
    from ..model.robot import Robot, load
    from ..model.urdf_text import UrdfText

    if isinstance(source, UrdfText):
        return source.to_yourdfpy(), source, None
    robot = source if isinstance(source, Robot) else load(source, geometry=False)
    return robot.urdf.to_yourdfpy(), robot.urdf, robot


def _frame(matrix):
    T = np.eye(4) if matrix is None else np.asarray(matrix, dtype=float)
    return T[:3, :3].copy(), T[:3, 3].copy()


class TreeDynamics(Engine):
    """Dynamics of a fixed-base kinematic tree of revolute, continuous, prismatic and fixed
    joints, computed by urdfdyn (RNEA, CRBA) from the URDF as parsed by yourdfpy.

    Args:
        source: a URDF path, an example-robot-data name, a :class:`~urdfdyn.model.robot.Robot` or a
            :class:`~urdfdyn.model.urdf_text.UrdfText`.
        gravity: magnitude of gravity along −z [m/s²] (9.81, Pinocchio's default).
        mimic: ``"error"`` (default) refuses mimic joints; ``"independent"`` treats them as
            independent joints, as Pinocchio does when built without mimic support.

    Attributes:
        n_dof: number of moving joints (nv); a continuous joint takes one angle.
        joint_names: the moving joints, depth first (children in joint-name order, like urdfdom).
        bodies: the :class:`TreeBody` list, in ``joint_names`` order.

    Raises:
        UnsupportedJoint: a floating base, a floating or planar joint, or a mimic joint (unless
            ``mimic="independent"``).
        InvalidUrdf: no single root link, a loop, a zero joint axis, or non-finite numbers.
    """

    name = "tree"

    def __init__(self, source, *, gravity: float = 9.81, mimic: str = "error"):
        if mimic not in ("error", "independent"):
            raise InvalidUrdf(f"mimic must be 'error' or 'independent', got {mimic!r}")
        urdf, text, robot = _urdf_model(source)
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
            extra = {"joint": exc.joint} if isinstance(exc, UnsupportedJoint) else {}
            raise type(exc)(str(exc), path=where, **extra) from None
        self.n_dof = len(self.bodies)
        self.joint_names = tuple(b.joint for b in self.bodies)
        self._limits = self._read_limits()

    @property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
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

    def _read_limits(self) -> JointLimits:
        n = self.n_dof
        out = JointLimits.unlimited(n).as_dict()
        out = {key: np.array(value) for key, value in out.items()}
        for i, b in enumerate(self.bodies):
            joint = self._joints[b.joint]
            limit, dynamics = joint.limit, joint.dynamics
            if limit is not None:
                low, up = getattr(limit, "lower", None), getattr(limit, "upper", None)
                if (b.kind != "continuous" and low is not None and up is not None
                        and float(low) < float(up)):
                    out["lower"][i], out["upper"][i] = float(low), float(up)
                for key in ("velocity", "effort"):
                    value = getattr(limit, key, None)
                    if value is not None and np.isfinite(float(value)) and float(value) > 0:
                        out[key][i] = float(value)
            if dynamics is not None:
                out["damping"][i] = float(getattr(dynamics, "damping", None) or 0.0)
                out["friction"][i] = float(getattr(dynamics, "friction", None) or 0.0)
        return JointLimits(**out)

    def __repr__(self) -> str:
        return f"TreeDynamics({self.where!r}, n_dof={self.n_dof})"

    # ------------------------------------------------------------------ building
    def _build(self, robot, mimic):
        joints = {j.name: j for j in robot.joints}
        self._joints = joints
        links = {link.name: link for link in robot.links}
        tree = UrdfTree.build(links, ((j.name, j.parent, j.child) for j in robot.joints))
        for edge, first in tree.conflicts[:1]:
            raise InvalidUrdf(f"link {edge.child!r} is the child of two joints "
                              f"({first!r}, {edge.joint!r})")
        if len(tree.roots) != 1:
            raise InvalidUrdf(f"the tree engine needs exactly one root link, found "
                              f"{len(tree.roots)}: {', '.join(tree.roots) or 'none (a loop)'}")
        self.root = tree.roots[0]
        self.bodies: list[TreeBody] = []
        self.base_links: list[str] = []
        # depth first, children in joint-name order; an item is (link, body index, the link
        # frame in that body's frame, or a moving joint still to create in the parent body)
        stack = [(self.root, -1, np.eye(3), np.zeros(3), None)]
        visited = set()
        while stack:
            link_name, body, R, t, joint = stack.pop()
            if joint is not None:
                axis = np.array([1.0, 0.0, 0.0]) if joint.axis is None else np.asarray(
                    joint.axis, float)
                norm = float(np.linalg.norm(axis))
                if not np.isfinite(norm) or norm == 0.0:
                    raise InvalidUrdf(f"joint {joint.name!r} has axis {axis.tolist()}, which "
                                      "has no direction")
                self.bodies.append(TreeBody(joint.name, joint.type, body, R, t, axis / norm))
                body, R, t = len(self.bodies) - 1, np.eye(3), np.zeros(3)
            if link_name in visited:
                raise InvalidUrdf(f"link {link_name!r} is reached twice (a loop)")
            visited.add(link_name)
            link = links.get(link_name)
            if link is None:
                raise InvalidUrdf(f"a joint refers to link {link_name!r}, which is not defined")
            if body < 0:
                self.base_links.append(link_name)
            else:
                self._add_inertia(self.bodies[body], link, R, t)
            pending = []
            for j in (robot.joints[e.index] for e in tree.children(link_name)):
                Rj, tj = _frame(j.origin)
                if not (np.all(np.isfinite(Rj)) and np.all(np.isfinite(tj))):
                    raise InvalidUrdf(f"joint {j.name!r} has a non-finite origin")
                Rc, tc = R @ Rj, R @ tj + t
                if j.type == "fixed":
                    pending.append((j.child, body, Rc, tc, None))
                    continue
                if j.type not in _MOVING:
                    raise UnsupportedJoint(f"joint {j.name!r} is of type {j.type!r}; the tree "
                                           f"engine handles {', '.join(_MOVING)} and fixed joints",
                                           joint=j.name)
                if j.mimic is not None and mimic == "error":
                    raise UnsupportedJoint(f"joint {j.name!r} mimics {j.mimic.joint!r}; the tree "
                                           "engine does not model mimic constraints (pass "
                                           "mimic='independent' to treat it as a free joint, as "
                                           "Pinocchio does by default)", joint=j.name)
                pending.append((j.child, body, Rc, tc, j))
            stack.extend(reversed(pending))
        # depth-first order with children by joint name (as urdfdom/Pinocchio); parents come first
        for b in self.bodies:
            b.inertia = 0.5 * (b.inertia + b.inertia.T)

    @staticmethod
    def _add_inertia(body, link, R, t):
        """Add ``link``'s inertia (its frame at (R, t) in the body frame) to ``body``."""
        body.links.append(link.name)
        inertial = link.inertial
        if inertial is None:
            return
        mass = 0.0 if inertial.mass is None else float(inertial.mass)
        Ic = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, float)
        Ri, ti = _frame(inertial.origin)
        if not all(np.all(np.isfinite(x)) for x in (mass, Ic, Ri, ti)):
            raise InvalidUrdf(f"link {link.name!r} has a non-finite number (NaN or inf) in its "
                              "<inertial>")
        Rb = R @ Ri                       # inertia axes in the body frame
        com = R @ ti + t                  # COM in the body frame
        body.inertia = body.inertia + spatial_inertia(mass, com, Rb @ Ic @ Rb.T)

    # ------------------------------------------------------------------ kinematics
    def _transforms(self, Q):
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

    def _rnea(self, Q, V, A, gravity: bool = True, X=None):
        """τ for (B, n) arrays; ``gravity=False`` drops the base acceleration."""
        B, n = Q.shape
        X = self._transforms(Q) if X is None else X
        a0 = np.zeros((B, 6))
        if gravity:
            a0[:, 5] = self.gravity           # a_0 = −g: the base accelerates upward
        v, acc, f = [None] * n, [None] * n, [None] * n
        for i, b in enumerate(self.bodies):
            vp = np.zeros((B, 6)) if b.parent < 0 else v[b.parent]
            ap = a0 if b.parent < 0 else acc[b.parent]
            Sqd = V[:, i, None] * b.S
            v[i] = np.einsum("bij,bj->bi", X[i], vp) + Sqd
            a = np.einsum("bij,bj->bi", X[i], ap) + A[:, i, None] * b.S + cross_motion(v[i], Sqd)
            acc[i] = a
            Iv = v[i] @ b.inertia.T
            f[i] = a @ b.inertia.T + cross_force(v[i], Iv)
        tau = np.empty((B, n))
        for i in range(n - 1, -1, -1):
            b = self.bodies[i]
            tau[:, i] = f[i] @ b.S
            if b.parent >= 0:
                f[b.parent] = f[b.parent] + np.einsum("bji,bj->bi", X[i], f[i])
        return tau

    def _crba(self, Q):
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

    def _chunks(self, fn, *arrays):
        B = len(arrays[0])
        if B <= _CHUNK:
            return fn(*arrays)
        return np.concatenate([fn(*(a[s:s + _CHUNK] for a in arrays))
                               for s in range(0, B, _CHUNK)])

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q):
        """M(q) by CRBA [kg·m², kg·m, kg], shape (..., n, n)."""
        shape, Q = as_states(self.n_dof, q)
        return restore(shape, self._chunks(self._crba, Q))

    def inverse_dynamics(self, q, dq, ddq):
        """τ = RNEA(q, dq, ddq) [N·m or N], shape (..., n)."""
        shape, Q, V, A = as_states(self.n_dof, q, dq, ddq)
        return restore(shape, self._chunks(self._rnea, Q, V, A))

    def gravity_vector(self, q):
        """g(q) = RNEA(q, 0, 0), shape (..., n)."""
        shape, Q = as_states(self.n_dof, q)
        zero = np.zeros_like(Q)
        return restore(shape, self._chunks(self._rnea, Q, zero, zero))

    def bias_forces(self, q, dq):
        """C(q, dq)·dq + g(q) = RNEA(q, dq, 0), shape (..., n)."""
        shape, Q, V = as_states(self.n_dof, q, dq)
        return restore(shape, self._chunks(self._rnea, Q, V, np.zeros_like(V)))

    def coriolis_matrix(self, q, dq):
        """The Christoffel C(q, dq) by polarization of RNEA, shape (..., n, n).

        ``h(u) = RNEA(q, u, 0)`` without gravity is the quadratic form ``Γ(u, u)``, Γ symmetric
        in its velocity slots, so column k of C is ``½[h(e_k + dq) − h(e_k) − h(dq)]``: exact,
        n + 2 recursions per state, the body transforms computed once.
        """
        shape, Q, V = as_states(self.n_dof, q, dq)

        def block(Qb, Vb):
            B, n = Qb.shape
            X = self._transforms(Qb)
            zero = np.zeros((B, n))
            eye = np.eye(n)

            def h(vel):
                return self._rnea(Qb, vel, zero, gravity=False, X=X)

            hv = h(Vb)
            cols = [0.5 * (h(Vb + eye[k]) - h(np.broadcast_to(eye[k], (B, n))) - hv)
                    for k in range(n)]
            return np.stack(cols, axis=-1)

        return restore(shape, self._chunks(block, Q, V))

    def forward_dynamics(self, q, dq, tau):
        """ddq = M⁻¹ (τ − RNEA(q, dq, 0)) by a linear solve, shape (..., n)."""
        shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))

        def block(Qb, Vb, Tb):
            rhs = Tb - self._rnea(Qb, Vb, np.zeros_like(Vb))
            try:
                return np.linalg.solve(self._crba(Qb), rhs[..., None])[..., 0]
            except np.linalg.LinAlgError:
                raise InvalidModel("M(q) is singular: a moving joint carries no mass or inertia "
                                   "about its axis (see `urdfdyn inspect`: no-inertial, "
                                   "massless-subtree)") from None

        return restore(shape, self._chunks(block, Q, V, T))

    def kinetic_energy(self, q, dq):
        """Σ ½ vᵢᵀ Iᵢ vᵢ over the moving bodies [J], shape (...)."""
        shape, Q, V = as_states(self.n_dof, q, dq)

        def block(Qb, Vb):
            X = self._transforms(Qb)
            v = [None] * self.n_dof
            energy = np.zeros(len(Qb))
            for i, b in enumerate(self.bodies):
                vp = np.zeros((len(Qb), 6)) if b.parent < 0 else v[b.parent]
                v[i] = np.einsum("bij,bj->bi", X[i], vp) + Vb[:, i, None] * b.S
                energy += 0.5 * np.einsum("bi,ij,bj->b", v[i], b.inertia, v[i])
            return energy

        return restore(shape, self._chunks(block, Q, V))

    def body_poses(self, q):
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

    def potential_energy(self, q):
        """Σ mᵢ g zᵢ over the moving bodies [J] (the static base is left out, like Pinocchio),
        shape (...)."""
        shape, Q = as_states(self.n_dof, q)
        Rw, pw = self.body_poses(Q)
        masses = np.array([b.mass for b in self.bodies])
        coms = np.array([b.com for b in self.bodies])
        z = pw[..., 2] + np.einsum("bnj,nj->bn", Rw[..., 2, :], coms)
        return restore(shape, self.gravity * (z @ masses))
