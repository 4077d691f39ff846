r"""Symbolic equations of motion of a planar n-link chain: :func:`planar`.

The entries are built from the chain's structure rather than simplified afterwards, so they come
out in closed form without ``trigsimp``. With ``φ_a = q1 + … + qa`` the absolute angle of link a
and ``L_ka`` the lever of link a in the COM of link k (``l_a`` for a < k, ``r_k`` for a = k), the
COM velocity of link k is ``Σ_a L_ka φ̇_a e⊥(φ_a)``, so

.. math::

    M_{ij} = \sum_{k \ge \max(i,j)} \Big[ m_k \sum_{a=i}^{k} \sum_{b=j}^{k}
             L_{ka} L_{kb} \cos(φ_a - φ_b) + I_k \Big],

where ``φ_a − φ_b = q_{b+1} + … + q_a`` (a > b): only cosines of sums of relative angles, such as
``cos(q2)`` and ``cos(q2 + q3)``, appear. ``C`` is the Christoffel matrix of ``∂M/∂q``,
``g = ∂V/∂q`` with ``V = Σ_k m_k g z_k``, and ``T = ½ dqᵀ M dq``. Each entry is written as a sum
over its trigonometric factors with the common factors of each coefficient pulled out.
"""

from __future__ import annotations

import sympy

from ..errors import InvalidInput
from .model import SymbolicModel, gravity_symbol, joint_symbols, link_symbols

__all__ = ["planar"]


def planar(n: int) -> SymbolicModel:
    """The symbolic model of a planar n-link chain in the project's planar convention.

    Args:
        n: number of joints, >= 1.

    Returns:
        the :class:`SymbolicModel` (M, Christoffel C, g, T, V with named parameters).

    Raises:
        InvalidInput: ``n`` is not an integer >= 1.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidInput(f"a planar chain needs an integer number of joints >= 1, got {n!r}")
    q, dq, ddq = joint_symbols("q", n), joint_symbols("dq", n), joint_symbols("ddq", n)
    m, l, r, inertia = (link_symbols(kind, n) for kind in ("m", "l", "r", "I"))
    g = gravity_symbol()
    M = _mass_matrix(q, m, l, r, inertia)
    C = _christoffel(M, q, dq)
    V = _potential(q, m, l, r, g)
    gvec = sympy.Matrix([_tidy(sympy.diff(V, qi), q) for qi in q])
    T = _tidy(sympy.expand(sum((M[i, j] * dq[i] * dq[j] for i in range(n) for j in range(n)),
                               sympy.S.Zero) / 2), q)
    return SymbolicModel(n=n, q=q, dq=dq, ddq=ddq, m=m, l=l, r=r, I=inertia, gravity=g,
                         M=M, C=C, g=gvec, T=T, V=V)


def _angle(q: tuple[sympy.Symbol, ...], a: int, b: int) -> sympy.Expr:
    """``φ_a − φ_b = q_{b+1} + … + q_a`` (0-based a > b; 0 when a == b)."""
    return sympy.Add(*q[b + 1:a + 1])


def _absolute(q: tuple[sympy.Symbol, ...], a: int) -> sympy.Expr:
    """The absolute angle ``φ_a = q_1 + … + q_a`` of link a (0-based)."""
    return sympy.Add(*q[:a + 1])


def _lever(l: tuple, r: tuple, k: int, a: int) -> sympy.Symbol:  # noqa: E741
    """``L_ka``: ``l_a`` for a < k, ``r_k`` for a == k (0-based)."""
    return r[k] if a == k else l[a]


def _mass_matrix(q, m, l, r, inertia) -> sympy.Matrix:  # noqa: E741
    n = len(q)
    M = sympy.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            terms = []
            for k in range(j, n):
                terms.append(inertia[k])
                for a in range(i, k + 1):
                    for b in range(j, k + 1):
                        lever = m[k] * _lever(l, r, k, a) * _lever(l, r, k, b)
                        terms.append(lever * sympy.cos(_angle(q, max(a, b), min(a, b))))
            M[i, j] = M[j, i] = _tidy(sympy.Add(*terms), q)
    return M


def _christoffel(M: sympy.Matrix, q, dq) -> sympy.Matrix:
    """``C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) dq_k``."""
    n = len(q)
    dM = [M.diff(qk) for qk in q]
    C = sympy.zeros(n, n)
    for i in range(n):
        for j in range(n):
            total = sympy.Add(*[(dM[k][i, j] + dM[j][i, k] - dM[i][j, k]) * dq[k]
                                for k in range(n)]) / 2
            C[i, j] = _tidy(sympy.expand(total), q)
    return C


def _potential(q, m, l, r, g) -> sympy.Expr:  # noqa: E741
    """``V = Σ_k m_k g z_k`` with ``z_k = Σ_{a<k} l_a sin φ_a + r_k sin φ_k``."""
    terms = []
    for k in range(len(q)):
        for a in range(k + 1):
            terms.append(g * m[k] * _lever(l, r, k, a) * sympy.sin(_absolute(q, a)))
    return _tidy(sympy.Add(*terms), q)


def _tidy(expr: sympy.Expr, q) -> sympy.Expr:
    """``expr`` as a sum over its sin/cos factors of q, each coefficient with common factors out.

    ``expr`` must be expanded (a sum of products). Terms are grouped by their trigonometric
    part (e.g. ``cos(q2)``, ``sin(q2 + q3)``, or none) and each group's coefficient goes through
    ``factor_terms`` (content only: fast and predictable).
    """
    qset = set(q)
    groups: dict[sympy.Expr, list[sympy.Expr]] = {}
    for term in sympy.Add.make_args(sympy.expand(expr)):
        trig, rest = [], []
        for factor in sympy.Mul.make_args(term):
            (trig if factor.free_symbols & qset else rest).append(factor)
        groups.setdefault(sympy.Mul(*trig), []).append(sympy.Mul(*rest))
    return sympy.Add(*[sympy.factor(sympy.Add(*coeffs)) * trig
                       for trig, coeffs in groups.items()])
