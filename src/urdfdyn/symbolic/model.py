"""The symbolic model of a planar chain: :class:`SymbolicModel` and its symbols.

Every symbol is ``sympy.Symbol(name, real=True)`` (parameters also ``positive=True``), so another
module rebuilds the same symbol from its name: joint angles ``q1 … qn``, rates ``dq1 … dqn``,
accelerations ``ddq1 … ddqn``; per link ``m1`` (mass [kg]), ``l1`` (length [m]), ``r1``
(joint-to-COM distance ``com_ratio · length`` [m]), ``I1`` (inertia about the COM about the joint
axis [kg·m²]); ``g`` (gravity along −z [m/s²]).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import sympy

from ..errors import InvalidInput

if TYPE_CHECKING:
    from ..model.arm import PlanarArm

__all__ = ["SymbolicModel", "joint_symbols", "link_symbols", "gravity_symbol"]

PARAMETER_KINDS = ("m", "l", "r", "I")
"""The per-link parameter names, in the order of :meth:`SymbolicModel.parameters`."""


def joint_symbols(prefix: str, n: int) -> tuple[sympy.Symbol, ...]:
    """``prefix1 … prefixn`` as real symbols (``q``, ``dq`` or ``ddq``)."""
    return tuple(sympy.Symbol(f"{prefix}{i}", real=True) for i in range(1, n + 1))


def link_symbols(kind: str, n: int) -> tuple[sympy.Symbol, ...]:
    """``kind1 … kindn`` as positive real symbols (``m``, ``l``, ``r`` or ``I``)."""
    return tuple(sympy.Symbol(f"{kind}{i}", real=True, positive=True) for i in range(1, n + 1))


def gravity_symbol() -> sympy.Symbol:
    """``g``: the magnitude of gravity along −z [m/s²]."""
    return sympy.Symbol("g", real=True, positive=True)


@dataclass(frozen=True, eq=False)
class SymbolicModel:
    """Equations of motion of a planar n-link chain as sympy expressions.

    ``M(q) ddq + C(q, dq) dq + g(q) = tau`` in the project's planar convention (relative angles:
    ``q2`` is link 2 relative to link 1; the absolute angle of link i is ``q1 + … + qi``).

    Attributes:
        n: number of joints.
        q, dq, ddq: joint angles [rad], rates [rad/s], accelerations [rad/s²] (symbols).
        m, l, r, I: per link mass [kg], length [m], joint-to-COM distance [m], COM inertia
            about the joint axis [kg·m²] (symbols).
        gravity: the symbol ``g`` [m/s²].
        M: joint-space inertia matrix [kg·m²], n×n.
        C: Christoffel Coriolis matrix [kg·m²/s], n×n (``C_ij = Σ_k Γ_ijk dq_k``).
        g: generalized gravity ``∂V/∂q`` [N·m], n×1.
        T: kinetic energy ``½ dqᵀ M dq`` [J].
        V: potential energy [J] (0 with the arm horizontal).
    """

    n: int
    q: tuple[sympy.Symbol, ...]
    dq: tuple[sympy.Symbol, ...]
    ddq: tuple[sympy.Symbol, ...]
    m: tuple[sympy.Symbol, ...]
    l: tuple[sympy.Symbol, ...]  # noqa: E741  (the article's name for link lengths)
    r: tuple[sympy.Symbol, ...]
    I: tuple[sympy.Symbol, ...]  # noqa: E741
    gravity: sympy.Symbol
    M: sympy.Matrix
    C: sympy.Matrix
    g: sympy.Matrix
    T: sympy.Expr
    V: sympy.Expr

    def parameters(self) -> tuple[sympy.Symbol, ...]:
        """The parameter symbols in order ``m1, l1, r1, I1, m2, …, In, g``."""
        per_link = (getattr(self, kind) for kind in PARAMETER_KINDS)
        return tuple(s for link in zip(*per_link, strict=True) for s in link) + (self.gravity,)

    def values(self, arm: "PlanarArm") -> dict[sympy.Symbol, float]:
        """The parameter values of ``arm`` (a PlanarArm): ``r = com_ratio · length``.

        Raises:
            InvalidInput: the arm has another number of links than ``n``.
        """
        links = list(getattr(arm, "links", ()))
        if len(links) != self.n:
            raise InvalidInput(f"the arm has {len(links)} links but the symbolic model has "
                               f"{self.n} joints")
        out: dict[sympy.Symbol, float] = {}
        for i, link in enumerate(links):
            out[self.m[i]] = float(link.mass)
            out[self.l[i]] = float(link.length)
            out[self.r[i]] = float(getattr(link, "com_ratio", 0.5)) * float(link.length)
            out[self.I[i]] = float(link.inertia)
        out[self.gravity] = float(getattr(arm, "gravity", 9.81))
        return out

    def tau(self) -> sympy.Matrix:
        """Inverse dynamics ``M ddq + C dq + g`` [N·m], n×1."""
        ddq, dq = sympy.Matrix(self.ddq), sympy.Matrix(self.dq)
        return self.M * ddq + self.C * dq + self.g

    def matrices(self) -> dict[str, Any]:
        """``{"M": M, "C": C, "g": g, "T": T, "V": V}``."""
        return {"M": self.M, "C": self.C, "g": self.g, "T": self.T, "V": self.V}
