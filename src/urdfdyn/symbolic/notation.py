"""The notation of the symbolic forms: one table, as in the README's "Notation and conventions".

:data:`NOTATION` rows are ``(text symbol, LaTeX symbol, meaning, meaning in LaTeX, unit)``;
the LaTeX and text forms print it above the equations, and :func:`entry_name` names every entry.
"""

from __future__ import annotations

__all__ = ["NOTATION", "EQUATION", "UNITS", "entry_name"]

EQUATION = ("M(q) ddq + C(q, dq) dq + g(q) = tau",
            r"M(q)\,\ddot{q} + C(q, \dot{q})\,\dot{q} + g(q) = \tau")
"""The equations of motion, as text and as LaTeX."""

NOTATION: tuple[tuple[str, str, str, str, str], ...] = (
    ("q_i, dq_i, ddq_i", r"q_{i}, \dot{q}_{i}, \ddot{q}_{i}",
     "angle of joint i (link i relative to link i-1), its rate and acceleration",
     r"angle of joint $i$ (link $i$ relative to link $i-1$), its rate and acceleration",
     "rad, rad/s, rad/s²"),
    ("tau", r"\tau", "joint torques", "joint torques", "N·m"),
    ("M(q)", "M(q)", "joint-space inertia matrix, symmetric positive definite",
     "joint-space inertia matrix, symmetric positive definite", "kg·m²"),
    ("C(q, dq)", r"C(q, \dot{q})",
     "Coriolis/centrifugal matrix: only C·dq is unique (this C is the Christoffel one)",
     r"Coriolis/centrifugal matrix: only $C\dot{q}$ is unique (this $C$ is the Christoffel one)",
     "kg·m²/s"),
    ("g(q)", "g(q)", "generalized gravity, ∂V/∂q",
     r"generalized gravity, $\partial V/\partial q$", "N·m"),
    ("T, V", "T, V", "kinetic energy ½ dqᵀ M dq, potential energy (0 with the arm horizontal)",
     r"kinetic energy $\frac{1}{2}\dot{q}^\top M \dot{q}$, potential energy (0 with the arm "
     "horizontal)", "J"),
    ("m_i", "m_{i}", "mass of link i", "mass of link $i$", "kg"),
    ("l_i", "l_{i}", "length of link i (joint i to joint i+1)",
     r"length of link $i$ (joint $i$ to joint $i+1$)", "m"),
    ("r_i", "r_{i}", "joint i to the centre of mass of link i (com_ratio · l_i)",
     r"joint $i$ to the centre of mass of link $i$ (com\_ratio${}\cdot l_{i}$)", "m"),
    ("I_i", "I_{i}", "moment of inertia of link i about its centre of mass, about the joint axis",
     r"moment of inertia of link $i$ about its centre of mass, about the joint axis", "kg·m²"),
    ("g", "g", "gravity along −z", r"gravity along $-z$", "m/s²"),
)
"""``(text symbol, LaTeX symbol, meaning, meaning in LaTeX, unit)`` of every symbol used."""

UNITS = {"m": "kg", "l": "m", "r": "m", "I": "kg·m²", "g": "m/s²"}
"""The unit of each parameter kind (by the first letter of its symbol)."""


def entry_name(matrix: str, index: tuple[int, ...], n: int, *, latex: bool) -> str:
    """``M[1,2]`` (text) or ``M_{12}`` (LaTeX; ``M_{1,12}`` once n > 9), 1-based."""
    numbers = [str(i + 1) for i in index]
    if not numbers:
        return matrix
    if not latex:
        return f"{matrix}[{','.join(numbers)}]"
    return f"{matrix}_{{{(',' if n > 9 else '').join(numbers)}}}"
