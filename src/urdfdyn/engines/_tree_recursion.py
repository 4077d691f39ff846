"""The tree engine's recursions: joint transforms, RNEA, CRBA, body poses and velocities.

Featherstone's spatial algebra (see :mod:`urdfdyn.engines.tree`), batched over states: ``Q`` is
joint angles (B, bodies), ``V`` and ``A`` velocities and accelerations (B, nv) whose first six
columns are a floating base's (:mod:`urdfdyn.engines._tree_floating`).
"""

from __future__ import annotations

from typing import TypeAlias

import numpy as np

from ._spatial import (
    cross_force,
    cross_motion,
    force_bar_matrix,
    motion_cross_matrix,
    motion_transform,
    rotation,
)
from ._tree_build import TreeBuilder
from ._tree_floating import FEATHERSTONE, root_motion
from .base import FloatArray

__all__ = ["Base", "TreeRecursions"]

Base: TypeAlias = "tuple[FloatArray, FloatArray] | None"
"""A floating base's pose per state (rotation (B, 3, 3), position (B, 3) [m]), or ``None``."""


class TreeRecursions(TreeBuilder):
    """The recursions of :class:`~urdfdyn.engines.tree.TreeDynamics`, on flat (B, ...) arrays.

    Reads ``bodies``, ``base``, ``gravity``, ``floating_base`` and ``_offset`` (the velocities
    before the first body's: 6 for a floating base, else 0).
    """

    gravity: float
    floating_base: bool

    def _joint_frames(self, Q: FloatArray) -> list[tuple[FloatArray, FloatArray]]:
        """(R, r) of every body in its parent's frame: rotation (B, 3, 3), origin (B, 3) [m]."""
        out = []
        B = len(Q)
        for i, b in enumerate(self.bodies):
            if b.kind == "prismatic":
                R = np.broadcast_to(b.rotation, (B, 3, 3))
                r = b.translation + (Q[:, i, None] * (b.rotation @ b.axis))
            else:
                R = b.rotation @ rotation(b.axis, Q[:, i])
                r = np.broadcast_to(b.translation, (B, 3))
            out.append((R, r))
        return out

    def _transforms(self, Q: FloatArray) -> list[FloatArray]:
        """X_i (B, 6, 6) for every body, parent coordinates to body coordinates."""
        return [motion_transform(np.swapaxes(R, -1, -2), r) for R, r in self._joint_frames(Q)]

    def _root(self, V: FloatArray, A: FloatArray, gravity: bool,
              Rb: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        """The base's spatial velocity and acceleration ``[ω; v]`` (B, 6), gravity included."""
        g = self.gravity if gravity else 0.0
        if self.floating_base:
            return root_motion(V, A, Rb, g)
        a0 = np.zeros((len(V), 6))
        a0[:, 5] = g                       # a_0 = −g: the base accelerates upward
        return np.zeros((len(V), 6)), a0

    def _rnea(self, Q: FloatArray, V: FloatArray, A: FloatArray, Rb: FloatArray | None = None,
              gravity: bool = True, X: list[FloatArray] | None = None) -> FloatArray:
        """τ (B, nv) for joint angles Q (B, bodies), V and A (B, nv), base rotations Rb.

        ``gravity=False`` drops gravity.
        """
        B, o = len(Q), self._offset
        X = self._transforms(Q) if X is None else X
        v0, a0 = self._root(V, A, gravity, Rb)
        # filled in body order (parents come first): entry i is body i's
        v: list[FloatArray] = []
        acc: list[FloatArray] = []
        f: list[FloatArray] = []
        for i, b in enumerate(self.bodies):
            vp = v0 if b.parent < 0 else v[b.parent]
            ap = a0 if b.parent < 0 else acc[b.parent]
            Sqd = V[:, o + i, None] * b.S
            vi = np.einsum("bij,bj->bi", X[i], vp) + Sqd
            v.append(vi)
            a = np.einsum("bij,bj->bi", X[i], ap) + A[:, o + i, None] * b.S + cross_motion(vi, Sqd)
            acc.append(a)
            Iv = vi @ b.inertia.T
            f.append(a @ b.inertia.T + cross_force(vi, Iv))
        tau = np.empty((B, self.n_dof))
        I0 = self.base.inertia
        f0 = a0 @ I0.T + cross_force(v0, v0 @ I0.T) if self.floating_base else None
        for i in range(len(self.bodies) - 1, -1, -1):
            b = self.bodies[i]
            tau[:, o + i] = f[i] @ b.S
            if b.parent >= 0:
                f[b.parent] = f[b.parent] + np.einsum("bji,bj->bi", X[i], f[i])
            elif f0 is not None:
                f0 = f0 + np.einsum("bji,bj->bi", X[i], f[i])
        if f0 is not None:
            tau[:, :6] = f0[:, FEATHERSTONE]   # the base's (f, n), linear first
        return tau

    def _crba(self, Q: FloatArray) -> FloatArray:
        """M(q) by the composite-rigid-body algorithm, (B, nv, nv); a base's pose is irrelevant."""
        B, o, n = len(Q), self._offset, self.n_dof
        X = self._transforms(Q)
        Ic = [np.broadcast_to(b.inertia, (B, 6, 6)).copy() for b in self.bodies]
        I0 = np.broadcast_to(self.base.inertia, (B, 6, 6)).copy()
        M = np.zeros((B, n, n))
        for i in range(len(self.bodies) - 1, -1, -1):
            b = self.bodies[i]
            if b.parent >= 0:
                Ic[b.parent] += np.swapaxes(X[i], 1, 2) @ Ic[i] @ X[i]
            elif o:
                I0 += np.swapaxes(X[i], 1, 2) @ Ic[i] @ X[i]
            F = Ic[i] @ b.S                   # (B, 6)
            M[:, o + i, o + i] = F @ b.S
            j = i
            while self.bodies[j].parent >= 0:
                F = np.einsum("bji,bj->bi", X[j], F)
                j = self.bodies[j].parent
                M[:, o + i, o + j] = M[:, o + j, o + i] = F @ self.bodies[j].S
            if o:                             # the free flyer's S is the identity
                F = np.einsum("bji,bj->bi", X[j], F)[:, FEATHERSTONE]
                M[:, o + i, :6] = M[:, :6, o + i] = F
        if o:
            M[:, :6, :6] = I0[:, FEATHERSTONE][:, :, FEATHERSTONE]
        return M

    def _poses(self, Q: FloatArray, base: Base) -> tuple[FloatArray, FloatArray]:
        """World rotation (B, bodies, 3, 3) and origin (B, bodies, 3) [m] of every body."""
        B = len(Q)
        Rw = np.empty((B, len(self.bodies), 3, 3))
        pw = np.empty((B, len(self.bodies), 3))
        for i, (b, (R, t)) in enumerate(zip(self.bodies, self._joint_frames(Q), strict=True)):
            if b.parent >= 0:
                Rp, pp = Rw[:, b.parent], pw[:, b.parent]
            elif base is None:
                Rw[:, i], pw[:, i] = R, t
                continue
            else:
                Rp, pp = base
            Rw[:, i] = Rp @ R
            pw[:, i] = pp + np.einsum("bij,bj->bi", Rp, t)
        return Rw, pw

    def _velocities(self, Q: FloatArray, V: FloatArray, Rb: FloatArray | None
                    ) -> tuple[FloatArray, list[FloatArray]]:
        """The base's and every body's spatial velocity ``[ω; v]`` (B, 6), in its own frame."""
        X = self._transforms(Q)
        v0, _ = self._root(V, V, False, Rb)
        v: list[FloatArray] = []   # body order: parents come first
        for i, b in enumerate(self.bodies):
            vp = v0 if b.parent < 0 else v[b.parent]
            v.append(np.einsum("bij,bj->bi", X[i], vp) + V[:, self._offset + i, None] * b.S)
        return v0, v

    def _coriolis(self, Q: FloatArray, V: FloatArray) -> FloatArray:
        """C (B, nv, nv) from the body Jacobians, with Ṁ − 2C skew-symmetric.

        ``C = Σᵢ Jᵢᵀ (Iᵢ J̇ᵢ + F(Iᵢ vᵢ) Jᵢ)`` over the bodies (a floating base's included), with
        ``vᵢ = Jᵢ dq`` in body coordinates, ``J̇ᵢ = Xᵢ J̇_λ − (Sᵢ q̇ᵢ)× Xᵢ J_λ`` and the skew
        ``F(f) u = u ×* f``: C·dq is RNEA's velocity term and C + Cᵀ = Ṁ, also for a free
        flyer's velocities (which are not the derivative of any coordinates: there the
        symmetric polarization of RNEA is not skew).
        """
        B, n, o = len(Q), self.n_dof, self._offset
        X = self._transforms(Q)
        zero = np.zeros((B, 6, n))
        C = np.zeros((B, n, n))
        J0, v0 = zero, np.zeros((B, 6))
        if self.floating_base:
            J0 = np.zeros((B, 6, n))
            J0[:, np.arange(6), FEATHERSTONE] = 1.0    # v_0 = dq[:6] as [ω; v]
            v0 = V[:, FEATHERSTONE]
            I0 = self.base.inertia
            C += np.swapaxes(J0, 1, 2) @ force_bar_matrix(v0 @ I0.T) @ J0
        J: list[FloatArray] = []
        Jd: list[FloatArray] = []
        v: list[FloatArray] = []
        for i, b in enumerate(self.bodies):
            Jp, Jdp, vp = (J0, zero, v0) if b.parent < 0 else (J[b.parent], Jd[b.parent],
                                                                v[b.parent])
            XJ = X[i] @ Jp
            Sqd = V[:, o + i, None] * b.S
            Ji = XJ.copy()
            Ji[:, :, o + i] += b.S
            Jdi = X[i] @ Jdp - motion_cross_matrix(Sqd) @ XJ
            vi = np.einsum("bij,bj->bi", X[i], vp) + Sqd
            J.append(Ji)
            Jd.append(Jdi)
            v.append(vi)
            C += np.swapaxes(Ji, 1, 2) @ (b.inertia @ Jdi
                                          + force_bar_matrix(vi @ b.inertia.T) @ Ji)
        return C
