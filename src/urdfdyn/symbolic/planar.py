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
``g = ∂V/∂q`` with ``V = Σ_k m_k g z_k``, and ``T = ½ dqᵀ M dq`` is written per product of
rates, ``T = Σ_i ½ M_ii dq_i² + Σ_{i<j} M_ij dq_i dq_j``. Each entry is written as a sum
over its trigonometric factors, each coefficient factored.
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
    raw = _mass_matrix(q, m, l, r, inertia)   # flat sums of monomials: cheap to differentiate
    M = raw.applyfunc(lambda e: _tidy(e, q))
    C = _christoffel(raw, q, dq)
    potential = _potential(q, m, l, r, g)
    gvec = sympy.Matrix([_tidy(sympy.diff(potential, qi), q) for qi in q])
    V = _tidy(potential, q)
    T = sympy.Add(*[M[i, i] * dq[i] ** 2 / 2 for i in range(n)],
                  *[M[i, j] * dq[i] * dq[j] for i in range(n) for j in range(i + 1, n)])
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
            M[i, j] = M[j, i] = sympy.Add(*terms)
    return M


def _christoffel(M: sympy.Matrix, q, dq) -> sympy.Matrix:
    """``C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) dq_k``.

    ``M`` holds flat sums of monomials, so every derivative is one too and the sum is built
    term by term (``Add`` collects equal terms) without a general ``expand``.
    """
    n = len(q)
    dM = [M.diff(qk) for qk in q]
    half = sympy.Rational(1, 2)
    C = sympy.zeros(n, n)
    for i in range(n):
        for j in range(n):
            terms = []
            for k in range(n):
                for sign, part in ((half, dM[k][i, j]), (half, dM[j][i, k]),
                                   (-half, dM[i][j, k])):
                    terms += [sign * t * dq[k] for t in sympy.Add.make_args(part) if t != 0]
            C[i, j] = _tidy(sympy.Add(*terms), q, expanded=True)
    return C


def _potential(q, m, l, r, g) -> sympy.Expr:  # noqa: E741
    """``V = Σ_k m_k g z_k`` with ``z_k = Σ_{a<k} l_a sin φ_a + r_k sin φ_k``."""
    terms = []
    for k in range(len(q)):
        for a in range(k + 1):
            terms.append(g * m[k] * _lever(l, r, k, a) * sympy.sin(_absolute(q, a)))
    return sympy.Add(*terms)


def _tidy(expr: sympy.Expr, q, *, expanded: bool = False) -> sympy.Expr:
    """``expr`` as a sum over its sin/cos factors of q, each coefficient factored.

    Terms of the expanded ``expr`` are grouped by their trigonometric part (e.g. ``cos(q2)``,
    ``sin(q2 + q3)``, or none); each group's coefficient, a polynomial in the parameters and
    rates, goes through :func:`_factored` (``2*l1*(l2*m3 + m2*r2)``).
    """
    qset = set(q)
    groups: dict[sympy.Expr, list[sympy.Expr]] = {}
    for term in sympy.Add.make_args(expr if expanded else sympy.expand(expr)):
        trig: list[sympy.Expr] = []
        rest: list[sympy.Expr] = []
        for factor in sympy.Mul.make_args(term):
            (trig if factor.free_symbols & qset else rest).append(factor)
        groups.setdefault(sympy.Mul(*trig), []).append(sympy.Mul(*rest))
    return sympy.Add(*[_factored(sympy.Add(*coeffs)) * trig for trig, coeffs in groups.items()])


def _factored(coefficient: sympy.Expr) -> sympy.Expr:
    """The common content out (``factor_terms``); a sum linear in the rates as ``P·(dq1 + dq2)``.

    A Coriolis coefficient ``Σ_k P_k dq_k`` whose ``P_k`` are rational multiples of one ``P``
    becomes ``P·Σ_k c_k dq_k``; otherwise each ``P_k`` is written with its content out. This
    finds the factors a hand derivation shows without a general polynomial ``factor`` (which
    costs most of a 6-link derivation).
    """
    parts: dict[sympy.Expr, list[sympy.Expr]] = {}
    for term in sympy.Add.make_args(coefficient):
        rates = [f for f in sympy.Mul.make_args(term) if f.is_Symbol and f.name.startswith("dq")]
        if len(rates) != 1:
            return sympy.factor_terms(coefficient)
        parts.setdefault(rates[0], []).append(term / rates[0])
    if len(parts) < 2:
        return sympy.factor_terms(coefficient)
    polys = {rate: sympy.Add(*terms) for rate, terms in parts.items()}
    first = next(iter(polys.values())).as_coefficients_dict()
    ratios = {}
    for rate, poly in polys.items():
        coefficients = poly.as_coefficients_dict()
        if coefficients.keys() != first.keys():
            break
        ratio = {coefficients[k] / first[k] for k in first}
        if len(ratio) != 1:
            break
        ratios[rate] = ratio.pop()
    else:
        common = sympy.factor_terms(next(iter(polys.values())))
        return common * sympy.Add(*[c * rate for rate, c in ratios.items()])
    return sympy.Add(*[sympy.factor_terms(poly) * rate for rate, poly in polys.items()])
