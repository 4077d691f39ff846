"""Link constants and kinematics shared by the hand-written planar engines.

Points of the x–z plane are complex numbers ``x + i z``: a rotation by the absolute link angle
φ is multiplication by ``exp(iφ)``, and the planar cross product ``a × b`` (the component along
the joint axis (0, −1, 0)) is ``Im(conj(a) b)``.
"""

from __future__ import annotations

import numpy as np

from ..arm import PlanarArm
from ..errors import InvalidModel

__all__ = ["PlanarChain", "cross"]


def cross(a, b):
    """Planar cross product about the joint axis: ``a_x b_z − a_z b_x`` for complex a, b."""
    return (a.conjugate() * b).imag


class PlanarChain:
    """Precomputed constants of a planar arm (built once per engine, reused by every call).

    Attributes:
        arm: the validated :class:`~urdfdyn.arm.PlanarArm`.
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
