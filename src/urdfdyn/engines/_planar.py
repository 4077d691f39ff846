"""Link constants and kinematics shared by the hand-written planar engines.

Points of the x–z plane are complex numbers ``x + i z``: a rotation by the absolute link angle
φ is multiplication by ``exp(iφ)``, and the planar cross product ``a × b`` (the component along
the joint axis (0, −1, 0)) is ``Im(conj(a) b)``.
"""

from __future__ import annotations

import hashlib

import numpy as np

from ..model.arm import PlanarArm
from ..errors import InvalidModel
from .base import JointLimits, ModelIdentity

__all__ = ["PlanarChain", "planar_limits", "planar_identity", "cross", "BLOCK_BYTES", "block_states", "blocks", "real_jacobian"]

BLOCK_BYTES = 8 << 20
"""Target size [bytes] of one (B, 2n, n) float64 temporary: batches are processed in blocks of
:func:`block_states` states, which bounds memory at O(block · n²) and keeps blocks in cache."""


def block_states(n: int) -> int:
    """States per block for an n-DOF arm: ``BLOCK_BYTES / (16 n²)``, clamped to [64, 8192]."""
    return int(min(8192, max(64, BLOCK_BYTES // (16 * n * n))))


def blocks(total: int, n: int):
    """Slices covering ``range(total)`` in blocks of :func:`block_states` ``(n)`` states."""
    size = block_states(n)
    if total <= size:
        return (slice(0, total),)
    return tuple(slice(s, min(s + size, total)) for s in range(0, total, size))


def real_jacobian(c, p, weight_mask, out=None):
    """Weighted real form of the planar point Jacobians, shape (B, 2n, n).

    With ``J[b, i, j] = i (c_i − p_j)`` for j ≤ i (the velocity of point ``c_i`` per unit rate of
    joint j, as a complex number), returns ``[Re J; Im J]`` stacked along axis 1, i.e.
    ``[−(c_i − p_j)_z; (c_i − p_j)_x]``, each row i scaled by ``weight_mask[i, j]`` (e.g.
    √mᵢ·[j ≤ i]).

    Args:
        c: complex points, shape (B, n) (COM positions, or their velocities for J̇).
        p: complex joint points, shape (B, n) (joint positions, or their velocities).
        weight_mask: real, shape (n, n).
        out: optional real array of shape (B, 2n, n) to fill.
    """
    B, n = c.shape
    if out is None:
        out = np.empty((B, 2 * n, n))
    np.subtract(p.imag[:, None, :], c.imag[:, :, None], out=out[:, :n])
    np.subtract(c.real[:, :, None], p.real[:, None, :], out=out[:, n:])
    out[:, :n] *= weight_mask
    out[:, n:] *= weight_mask
    return out


def cross(a, b):
    """Planar cross product about the joint axis: ``a_x b_z − a_z b_x`` for complex a, b."""
    return (a.conjugate() * b).imag


def planar_limits(arm: PlanarArm) -> JointLimits:
    """Joint limits, damping and friction of a planar arm's links (``None``/0 means none)."""
    links = arm.links
    return JointLimits(
        lower=[-np.inf if link.lower is None else link.lower for link in links],
        upper=[np.inf if link.upper is None else link.upper for link in links],
        velocity=[link.velocity or np.inf for link in links],
        effort=[link.effort or np.inf for link in links],
        damping=[link.damping for link in links],
        friction=[link.friction for link in links])


def planar_identity(arm: PlanarArm) -> ModelIdentity:
    """A planar arm's identity: its name and the SHA-256 of its emitted URDF."""
    digest = hashlib.sha256(arm.to_urdf().encode("utf-8")).hexdigest()
    return ModelIdentity(name=arm.name, urdf_sha256=digest, joint_units=("rad",) * arm.n_dof)


class PlanarChain:
    """Precomputed constants of a planar arm (built once per engine, reused by every call).

    Attributes:
        arm: the validated :class:`~urdfdyn.model.arm.PlanarArm`.
        n: number of links.
        m, L, r, I: masses [kg], lengths [m], joint-to-COM distances [m], COM inertias [kg·m²],
            each of shape (n,).
        g: gravity magnitude along −z [m/s²].
    """

    def __init__(self, arm):
        if not isinstance(arm, PlanarArm):
            try:
                arm = PlanarArm.from_model(arm)
            except InvalidModel:
                raise
        self.arm = arm
        self.n = arm.n_dof
        self.m = np.array([link.mass for link in arm.links])
        self.L = np.array([link.length for link in arm.links])
        self.r = np.array([link.com_ratio * link.length for link in arm.links])
        self.I = np.array([link.inertia for link in arm.links])
        self.g = float(arm.gravity)
        self.joint_names = tuple(f"joint{i + 1}" for i in range(self.n))
        # the same constants as (n, 1) columns, for (n, B) link-major arrays
        self.m_col, self.L_col, self.r_col, self.I_col = (x[:, None] for x in (
            self.m, self.L, self.r, self.I))
        self.L_minus_r = self.L - self.r
        self.L_minus_r_col = self.L_minus_r[:, None]

    def positions(self, q):
        """Kinematics of a batch ``q`` of shape (B, n).

        Returns:
            ``(z, p, c)``: unit link directions exp(iφ), joint positions and COM positions, each
            complex of shape (B, n); ``p[:, i]`` is joint i, ``c[:, i]`` the COM of link i [m].
        """
        z = np.exp(1j * np.cumsum(q, axis=1))
        seg = z * self.L
        p = np.zeros_like(z)
        np.cumsum(seg[:, :-1], axis=1, out=p[:, 1:])
        c = p + z * self.r
        return z, p, c

    def velocities(self, z, dq):
        """Joint and COM velocities [m/s], complex (B, n) each, from ``z`` of :meth:`positions`.

        Returns:
            ``(omega, dp, dc)``: absolute link rates ω [rad/s] (real), joint velocities ṗ and
            COM velocities ċ; ``d/dt exp(iφ_i) = i ω_i exp(iφ_i)``.
        """
        omega = np.cumsum(dq, axis=1)
        dz = 1j * omega * z
        dp = np.zeros_like(z)
        np.cumsum((dz * self.L)[:, :-1], axis=1, out=dp[:, 1:])
        return omega, dp, dp + dz * self.r
