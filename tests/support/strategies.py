"""Hypothesis strategies over random planar arms, and the Pinocchio reference for an arm."""

from __future__ import annotations

from hypothesis import strategies as st

import urdfdyn as ud
from urdfdyn.model.robot import from_text

__all__ = ["arms", "reference_for"]


@st.composite
def arms(draw, min_dof: int = 1, max_dof: int = 8):
    """Random planar arms: n = 1..8, masses 0.1–5 kg, lengths 0.1–2 m, inertias
    (0.02–0.5)·m·L² (thin rod is 1/12 ≈ 0.083), com ratios in [0, 1]."""
    n = draw(st.integers(min_dof, max_dof))
    unit = st.floats(0.0, 1.0, allow_nan=False)
    links = []
    for _ in range(n):
        m = 0.1 + 4.9 * draw(unit)
        L = 0.1 + 1.9 * draw(unit)
        links.append(ud.Link(mass=m, length=L, inertia=(0.02 + 0.48 * draw(unit)) * m * L * L,
                             com_ratio=draw(unit)))
    return ud.PlanarArm("random_arm", links, gravity=draw(st.sampled_from([9.81, 3.71, 0.0])))


def reference_for(arm) -> "ud.PinocchioDynamics":
    """Pinocchio built from the arm's emitted URDF (gravity passed: URDF does not carry it)."""
    return ud.PinocchioDynamics(from_text(arm.to_urdf()), gravity=arm.gravity)
