"""Exact conversion between urdfdyn/Pinocchio's coordinates and a Drake plant's (pure numpy).

Drake's free body (a quaternion floating joint) has ``q = (qw, qx, qy, qz, x, y, z)`` and
``v = (ω_WB, v_WBo)``, both expressed in the WORLD frame, angular first. Pinocchio's free flyer has
``q = (x, y, z, qx, qy, qz, qw)`` and ``v = (v, ω)`` expressed in the ROOT frame, linear first.
With ``R`` the root's orientation, Drake's velocities are a linear map of urdfdyn's,
``v_drake = J v_urdfdyn`` (``J`` holds ``R`` in the base block, ones for joints mapped by name and
the multipliers of mimic joints Drake keeps as separate joints), so generalized forces map by
``Jᵀ`` and the inertia by ``Jᵀ M J``. Accelerations pick up a velocity-product term: Pinocchio's
base acceleration is the derivative of the ROOT-frame velocity, so
``dv_drake/dt = J a + c`` with ``c = (0, R (ω × v))`` in Drake's base rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["rotation_from_quaternion", "CoordinateMap"]


def rotation_from_quaternion(x: float, y: float, z: float, w: float) -> np.ndarray:
    """The rotation matrix of a unit quaternion (Hamilton convention), shape (3, 3)."""
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


@dataclass(frozen=True)
class CoordinateMap:
    """Where urdfdyn's coordinates sit in a Drake plant's.

    Attributes:
        nq, nv: Drake's configuration and velocity sizes.
        joints: per urdfdyn 1-DOF joint (in urdfdyn order), ``(Drake position index, Drake velocity
            index)``.
        followers: mimic joints Drake keeps free: ``(Drake q index, Drake v index, urdfdyn joint
            index of the master, multiplier, offset)``.
        base: Drake's ``(q start, v start)`` of the free root body, or ``None`` (root welded).
        urdfdyn_floating: whether urdfdyn's model has a free-flyer root (6 leading velocities).
    """

    nq: int
    nv: int
    joints: tuple[tuple[int, int], ...]
    followers: tuple[tuple[int, int, int, float, float], ...] = ()
    base: tuple[int, int] | None = None
    urdfdyn_floating: bool = False

    @property
    def n_urdfdyn(self) -> int:
        """The urdfdyn model's nv."""
        return len(self.joints) + (6 if self.urdfdyn_floating else 0)

    def _split(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.urdfdyn_floating:
            return q[:7], q[7:]
        return np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]), q

    def rotation(self, q: np.ndarray) -> np.ndarray:
        """The root's orientation ``R`` (identity for a fixed urdfdyn base), shape (3, 3)."""
        pose, _ = self._split(np.asarray(q, float))
        return rotation_from_quaternion(*pose[3:7])

    def positions(self, q: np.ndarray) -> np.ndarray:
        """Drake's configuration for urdfdyn's ``q`` (nq of urdfdyn), shape (nq,).

        A free Drake root of a fixed urdfdyn base is put at the world origin, unrotated.
        """
        pose, angles = self._split(np.asarray(q, float))
        out = np.zeros(self.nq)
        for (iq, _), angle in zip(self.joints, angles, strict=True):
            out[iq] = angle
        for iq, _, master, multiplier, offset in self.followers:
            out[iq] = multiplier * angles[master] + offset
        if self.base is not None:
            x, y, z, qx, qy, qz, qw = pose
            out[self.base[0]:self.base[0] + 7] = (qw, qx, qy, qz, x, y, z)
        return out

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """``J`` with ``v_drake = J v_urdfdyn``, shape (Drake nv, urdfdyn nv)."""
        k = 6 if self.urdfdyn_floating else 0
        J = np.zeros((self.nv, self.n_urdfdyn))
        for col, (_, iv) in enumerate(self.joints):
            J[iv, k + col] = 1.0
        for _, iv, master, multiplier, _ in self.followers:
            J[iv, k + master] = multiplier
        if self.base is not None and self.urdfdyn_floating:
            R = self.rotation(q)
            s = self.base[1]
            J[s:s + 3, 3:6] = R          # ω_W = R ω_root
            J[s + 3:s + 6, 0:3] = R      # v_W = R v_root
        return J

    def bias(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``c`` with ``dv_drake/dt = J a + c`` [m/s², rad/s²], shape (Drake nv,)."""
        c = np.zeros(self.nv)
        if self.base is not None and self.urdfdyn_floating:
            dq = np.asarray(dq, float)
            s = self.base[1]
            c[s + 3:s + 6] = self.rotation(q) @ np.cross(dq[3:6], dq[0:3])
        return c

    @property
    def square(self) -> bool:
        """Whether ``J`` is an orthogonal square map (no mimic followers, base matched)."""
        return (not self.followers and self.n_urdfdyn == self.nv
                and (self.base is None) == (not self.urdfdyn_floating))

    @property
    def orthonormal_columns(self) -> bool:
        """Whether ``Jᵀ J = I`` (no mimic followers): forces map back by ``J``."""
        return not self.followers
