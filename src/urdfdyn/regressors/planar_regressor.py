"""The planar chain's joint-torque regressor, derived in sympy from its Lagrangian.

A planar chain in the project's convention (x–z plane, joint axes (0, −1, 0), q = 0 along +x,
gravity −z) moves each body in its own plane, so of Pinocchio's ten parameters per body only four
enter the torques: ``m_i``, ``m_i·c_ix``, ``m_i·c_iz`` (centre of mass in link i's frame: x along
the link, z across it, in the plane) and ``I_iyy`` (inertia about the joint axis through the joint,
not the centre of mass). The other six columns of Pinocchio's regressor are zero.

The derivation uses c_i = cos q_i and s_i = sin q_i as polynomial variables (the absolute
direction of link i is the product of the joint rotations), so every entry of Y is a polynomial
in (c, s, dq, ddq, l, g): exact, and fast to evaluate at rational points
(:mod:`~urdfdyn.regressors.planar_base` relies on this). The symbols: ``m{i}`` (kg),
``m{i}·c{i}x``, ``m{i}·c{i}z`` (kg·m), ``I{i}yy`` (kg·m²), ``l{i}`` (m, joint i to joint i+1),
``g`` (m/s², along −z).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import InvalidInput

__all__ = ["PlanarRegressor", "planar_regressor", "PLANAR_KINDS"]

PLANAR_KINDS = ("Iyy", "mcx", "mcz", "m")
"""The four parameter kinds that enter a planar body's torques (column order per link)."""


@dataclass(frozen=True)
class PlanarRegressor:
    """The symbolic regressor of an n-link planar chain.

    Attributes:
        n: number of links.
        Y: sympy Matrix (n, 4n), τ = Y·π; columns per link in :data:`PLANAR_KINDS` order.
        params: the parameter Symbols of the columns (4n,).
        kinds: ``(kind, link index)`` per column (4n,), link index 1-based.
        c, s: Symbols c1..cn, s1..sn (cos and sin of the joint angles).
        dq, ddq: Symbols dq1.., ddq1..
        l: Symbols l1..ln [m]; gravity: Symbol ``g``.
        polys: the entries as sparse polynomials of sympy's ``ring`` over (c, s, dq, ddq, l, g)
            in that order, ``polys[k][r]`` = Y[r, k] (fast exact evaluation).
    """

    n: int
    Y: Any
    params: tuple[Any, ...]
    kinds: tuple[tuple[str, int], ...]
    c: tuple[Any, ...]
    s: tuple[Any, ...]
    dq: tuple[Any, ...]
    ddq: tuple[Any, ...]
    l: tuple[Any, ...]
    gravity: Any
    polys: tuple[tuple[Any, ...], ...] = ()


def parameter_symbol(kind: str, i: int) -> Any:
    """The sympy Symbol of a planar parameter (``m2``, ``m2·c2x``, ``m2·c2z``, ``I2yy``)."""
    import sympy as sp

    from .parameter_vector import label
    if kind == "m":
        return sp.Symbol(f"m{i}", positive=True)
    return sp.Symbol(label(kind, i), real=True)


def planar_regressor(n: int) -> PlanarRegressor:
    """Derive the regressor of the n-link planar chain (see the module docstring).

    Args:
        n: number of links, 1..8.

    Raises:
        InvalidInput: n out of range.
    """
    import sympy as sp
    from sympy.polys.rings import ring

    if not isinstance(n, int) or not 1 <= n <= 8:
        raise InvalidInput(f"a planar regressor needs 1 <= n <= 8 links, got {n!r}")
    c = sp.symbols(f"c1:{n + 1}", real=True)
    s = sp.symbols(f"s1:{n + 1}", real=True)
    dq = sp.symbols(f"dq1:{n + 1}", real=True)
    ddq = sp.symbols(f"ddq1:{n + 1}", real=True)
    ls = sp.symbols(f"l1:{n + 1}", positive=True)
    g = sp.Symbol("g", positive=True)
    kinds = tuple((kind, i) for i in range(1, n + 1) for kind in PLANAR_KINDS)
    params = tuple(parameter_symbol(kind, i) for kind, i in kinds)
    # sparse polynomials (sympy's rings), one Lagrangian per parameter: L = Σ_p p·L_p
    symbols = list(c + s + dq + ddq + ls) + [g]
    R, *gens = ring(symbols, sp.QQ)
    rc, rs, rdq, rddq, rl = (gens[k * n:(k + 1) * n] for k in range(5))
    rg = gens[5 * n]
    unit = [rc[j] ** 2 + rs[j] ** 2 - 1 for j in range(n)]   # reduced away: c² + s² = 1

    lagrangians = {}
    C, S, w = R.one, R.zero, R.zero                           # absolute direction, link rate
    pz, vx, vz = R.zero, R.zero, R.zero                       # joint i's height and velocity
    for i in range(1, n + 1):
        C, S = C * rc[i - 1] - S * rs[i - 1], S * rc[i - 1] + C * rs[i - 1]
        w = w + rdq[i - 1]
        # link i: along u = (C, S), across nn = (−S, C); a body point a·u + b·nn moves at
        # w·(a·nn − b·u) relative to the joint
        lagrangians[("m", i)] = (vx ** 2 + vz ** 2) / 2 - rg * pz
        lagrangians[("mcx", i)] = w * (-vx * S + vz * C) - rg * S
        lagrangians[("mcz", i)] = -w * (vx * C + vz * S) - rg * C
        lagrangians[("Iyy", i)] = w ** 2 / 2
        li = rl[i - 1]
        pz = pz + li * S
        vx, vz = vx - li * w * S, vz + li * w * C

    def d_q(p, j):   # ∂/∂q_j through c_j, s_j
        return p.diff(rs[j]) * rc[j] - p.diff(rc[j]) * rs[j]

    columns, polys = [], []
    for key in kinds:
        Lp = lagrangians[key].rem(unit)
        column, poly_column = [], []
        for k in range(n):
            p_k = Lp.diff(rdq[k])
            tau = -d_q(Lp, k)
            for j in range(n):
                tau += p_k.diff(rdq[j]) * rddq[j] + d_q(p_k, j) * rdq[j]
            tau = tau.rem(unit)
            poly_column.append(tau)
            column.append(tau.as_expr(*symbols))
        columns.append(column)
        polys.append(tuple(poly_column))
    Y = sp.Matrix(n, len(kinds), lambda r, k: columns[k][r])
    return PlanarRegressor(n=n, Y=Y, params=params, kinds=kinds, c=c, s=s, dq=dq,
                           ddq=ddq, l=ls, gravity=g, polys=tuple(polys))
