"""Link constants and kinematics shared by the hand-written planar engines.

Points of the x–z plane are complex numbers ``x + i z``: a rotation by the absolute link angle
φ is multiplication by ``exp(iφ)``, and the planar cross product ``a × b`` (the component along
the joint axis (0, −1, 0)) is ``Im(conj(a) b)``.
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInput
from ..model.arm import PlanarArm
from .base import Engine, FloatArray, JointLimits, ModelIdentity
from .recipes import planar_arguments, rebuilt_from

__all__ = ["PlanarChain", "PlanarEngine", "planar_limits", "planar_identity",
           "planar_joint_names", "cross", "BLOCK_BYTES", "block_states", "blocks",
           "real_jacobian", "ComplexArray"]

ComplexArray = NDArray[np.complex128]

BLOCK_BYTES = 8 << 20
"""Target size [bytes] of one (B, 2n, n) float64 temporary: batches are processed in blocks of
:func:`block_states` states, which bounds memory at O(block · n²) and keeps blocks in cache."""


def block_states(n: int) -> int:
    """States per block for an n-DOF arm: ``BLOCK_BYTES / (16 n²)``, clamped to [64, 8192]."""
    return int(min(8192, max(64, BLOCK_BYTES // (16 * n * n))))


def blocks(total: int, n: int) -> tuple[slice, ...]:
    """Slices covering ``range(total)`` in blocks of :func:`block_states` ``(n)`` states."""
    size = block_states(n)
    if total <= size:
        return (slice(0, total),)
    return tuple(slice(s, min(s + size, total)) for s in range(0, total, size))


def real_jacobian(c: ComplexArray, p: ComplexArray, weight_mask: FloatArray,
                  out: FloatArray | None = None) -> FloatArray:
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


def cross(a: ComplexArray, b: ComplexArray) -> FloatArray:
    """Planar cross product about the joint axis: ``a_x b_z − a_z b_x`` for complex a, b."""
    return (a.conjugate() * b).imag


def planar_limits(arm: PlanarArm) -> JointLimits:
    """Joint limits, damping and friction of a planar arm's links (``None``/0 means none)."""
    links = arm.links

    def column(values: ArrayLike) -> FloatArray:
        return np.array(values, dtype=float)

    return JointLimits(
        lower=column([-np.inf if link.lower is None else link.lower for link in links]),
        upper=column([np.inf if link.upper is None else link.upper for link in links]),
        velocity=column([link.velocity or np.inf for link in links]),
        effort=column([link.effort or np.inf for link in links]),
        damping=column([link.damping for link in links]),
        friction=column([link.friction for link in links]))


@lru_cache(maxsize=64)
def _emitted(arm: PlanarArm) -> tuple[str, tuple[str, ...]]:
    """The arm's emitted URDF text and the names of its moving joints, in chain order."""
    text = arm.to_urdf()
    root = ET.fromstring(text.encode("utf-8"))
    names = tuple(j.get("name", "") for j in root.iter("joint") if j.get("type") != "fixed")
    return text, names


def planar_joint_names(arm: PlanarArm) -> tuple[str, ...]:
    """The joint names a planar arm's emitted URDF carries (one per link, base outwards)."""
    return _emitted(arm)[1]


def planar_identity(arm: PlanarArm) -> ModelIdentity:
    """A planar arm's identity: its name and the SHA-256 of its emitted URDF."""
    digest = hashlib.sha256(_emitted(arm)[0].encode("utf-8")).hexdigest()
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

    def __init__(self, arm: Any):
        if not isinstance(arm, PlanarArm):
            arm = PlanarArm.from_model(arm)
        self.arm = arm
        self.n = arm.n_dof
        self.m = np.array([link.mass for link in arm.links])
        self.L = np.array([link.length for link in arm.links])
        self.r = np.array([link.com_ratio * link.length for link in arm.links])
        self.I = np.array([link.inertia for link in arm.links])
        self.g = float(arm.gravity)
        # the same constants as (n, 1) columns, for (n, B) link-major arrays
        self.m_col, self.L_col, self.r_col, self.I_col = (x[:, None] for x in (
            self.m, self.L, self.r, self.I))
        self.L_minus_r = self.L - self.r
        self.L_minus_r_col = self.L_minus_r[:, None]

    def positions(self, q: FloatArray) -> tuple[ComplexArray, ComplexArray, ComplexArray]:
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

    def velocities(self, z: ComplexArray,
                   dq: FloatArray) -> tuple[FloatArray, ComplexArray, ComplexArray]:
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


class PlanarEngine(Engine):
    """What the planar engines share: the arm, its joint names, limits and identity.

    Args:
        arm: a :class:`~urdfdyn.model.arm.PlanarArm`, or any object with ``.links`` (mass,
            length, inertia, com_ratio) and ``.gravity``, such as the article's ``RobotModel``.
        joint_names: the joint names of the URDF the arm was read from (default: those of the
            arm's emitted URDF).
        identity: the identity of the URDF the arm was read from (default: the arm's name and
            the SHA-256 of its emitted URDF).

    Attributes:
        arm: the validated PlanarArm.
        chain: its precomputed :class:`PlanarChain`.
    """

    def __init__(self, arm: Any, *, joint_names: Sequence[str] | None = None,
                 identity: ModelIdentity | None = None):
        self.chain = PlanarChain(arm)
        self.arm = self.chain.arm
        self.n_dof = self.chain.n
        self._names = None if joint_names is None else tuple(str(x) for x in joint_names)
        if self._names is not None and len(self._names) != self.n_dof:
            raise InvalidInput(f"{len(self._names)} joint names for a {self.n_dof}-link arm")
        self._identity = identity

    @property
    def joint_names(self) -> tuple[str, ...]:  # type: ignore[override]
        """One name per joint: the URDF's (read from the emitted URDF when built in Python)."""
        return self._names if self._names is not None else planar_joint_names(self.arm)

    def limits(self) -> JointLimits:
        """The arm's joint limits, damping and friction (from its links)."""
        return planar_limits(self.arm)

    @property
    def identity(self) -> ModelIdentity:
        """The URDF's identity, or the arm's name and the SHA-256 of its emitted URDF."""
        return self._identity if self._identity is not None else planar_identity(self.arm)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.arm.name!r}, n_dof={self.n_dof})"

    __reduce_ex__ = rebuilt_from(planar_arguments)  # pickled as a recipe (engines.recipes)
