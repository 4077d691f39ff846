"""Spatial-vector algebra for :mod:`urdfdyn.engines.tree`, batched over states.

Featherstone's conventions: motion vectors ``[ω; v]``, force vectors ``[n; f]``, 6×6 transforms
from parent to child coordinates. Every function works on ``(B, ...)`` arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .base import FloatArray

__all__ = ["skew", "spatial_inertia", "motion_transform", "rotation", "cross_motion",
           "cross_force", "motion_cross_matrix", "force_bar_matrix"]


def skew(v: FloatArray) -> FloatArray:
    """``v×`` as a matrix, for v of shape (..., 3)."""
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def spatial_inertia(mass: float, com: ArrayLike, inertia_com: FloatArray) -> FloatArray:
    """6×6 spatial inertia about the frame origin.

    From mass [kg], COM [m] and the 3×3 inertia about the COM [kg·m²], all in the body frame.
    """
    cx = skew(np.asarray(com, float))
    out = np.zeros((6, 6))
    out[:3, :3] = inertia_com + mass * cx @ cx.T
    out[:3, 3:] = mass * cx
    out[3:, :3] = mass * cx.T
    out[3:, 3:] = mass * np.eye(3)
    return out


def motion_transform(E: FloatArray, r: FloatArray) -> FloatArray:
    """Featherstone's motion transform, batched: ``[[E, 0], [−E r×, E]]``.

    For E (B, 3, 3) and r (B, 3): coordinates of the parent (rotation E from parent to child, r
    the child origin in parent coordinates) to the child's.
    """
    X = np.zeros(E.shape[:-2] + (6, 6))
    X[..., :3, :3] = E
    X[..., 3:, 3:] = E
    X[..., 3:, :3] = -E @ skew(r)
    return X


def rotation(axis: FloatArray, angle: FloatArray) -> FloatArray:
    """Rotation matrices about unit ``axis`` by ``angle`` (B,) [rad] (Rodrigues), (B, 3, 3)."""
    K = skew(axis)
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise cross product of (B, 3) arrays (``np.cross`` is slow on small arrays)."""
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=1)


def cross_motion(v: FloatArray, m: FloatArray) -> FloatArray:
    """``v ×ₘ m`` for spatial motion vectors (B, 6)."""
    w, u = v[:, :3], v[:, 3:]
    return np.concatenate([_cross(w, m[:, :3]), _cross(w, m[:, 3:]) + _cross(u, m[:, :3])],
                          axis=1)


def cross_force(v: FloatArray, f: FloatArray) -> FloatArray:
    """``v ×* f`` for a motion vector v and a force vector f (B, 6)."""
    w, u = v[:, :3], v[:, 3:]
    return np.concatenate([_cross(w, f[:, :3]) + _cross(u, f[:, 3:]), _cross(w, f[:, 3:])],
                          axis=1)


def motion_cross_matrix(m: FloatArray) -> FloatArray:
    """``m×`` as a matrix (B, 6, 6) for motion vectors m (B, 6): ``(m×) u = m ×ₘ u``."""
    w, u = skew(m[:, :3]), skew(m[:, 3:])
    out = np.zeros((len(m), 6, 6))
    out[:, :3, :3] = out[:, 3:, 3:] = w
    out[:, 3:, :3] = u
    return out


def force_bar_matrix(f: FloatArray) -> FloatArray:
    """The skew-symmetric (B, 6, 6) ``F`` with ``F u = u ×* f`` for force vectors f (B, 6)."""
    n, lin = skew(f[:, :3]), skew(f[:, 3:])
    out = np.zeros((len(f), 6, 6))
    out[:, :3, :3] = -n
    out[:, :3, 3:] = out[:, 3:, :3] = -lin
    return out
