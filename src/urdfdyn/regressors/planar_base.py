"""The base parameters of a planar chain: the identifiable combinations, derived exactly.

Of a planar chain's 4n torque-relevant parameters (:mod:`~urdfdyn.regressors.planar_regressor`)
only 3n combinations can be identified from joint torques (with gravity): the columns of the mass
of link i+1 are combinations of link i's columns (its mass sits at the end of link i). The
combinations are computed, not tabulated: the symbolic regressor is evaluated at random rational
states (the cosines and sines are rational points of the unit circle, so the arithmetic stays
exact), the stacked rows are brought to reduced row echelon form over the field of rational
functions of the lengths l_i, and each dependent column is folded into the pivot columns it is a
combination of: with column d = Σ_b R[b, d]·column b, π_b^base = π_b + Σ_d R[b, d]·π_d, so
τ = Y[:, pivots] · π^base. Mass columns are placed last, so the pivots are the I, m·c_x, m·c_z
columns and the masses are what gets folded.

:func:`base_parameters` gives each combination in the regressor's parameters (``I1yy + l1²·(m2 +
m3)``) and in the planar arm's physical ones (m_i, l_i, r_i = com_ratio·l_i, I_i about the centre
of mass: ``I1 + l1²·(m2 + m3) + m1·r1²``), with the column of Pinocchio's regressor it multiplies.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InvalidInput
from .planar_regressor import PLANAR_KINDS, parameter_symbol, planar_regressor

__all__ = ["BaseParameter", "PlanarBaseParameters", "base_parameters", "expression_text"]

_SAMPLES_EXTRA = 3
"""States sampled: n + 3 states give (n + 3)·n >= 4n rows for 4n columns (n >= 1), so the rank
(3n for a chain under gravity) is reached with probability 1 at random rational points; a
deficient draw could only make fewer columns pivots, which the tests would see as
Y_base·π_base ≠ τ."""


def expression_text(expr: Any) -> str:
    """A sympy expression as text with ``·`` and superscript squares: ``I1 + l1²·(m2 + m3)``."""
    import sympy as sp
    text = sp.sstr(expr, order="none")
    for power, sup in (("**2", "²"), ("**3", "³")):
        text = text.replace(power, sup)
    return text.replace("*", "·")


@dataclass(frozen=True)
class BaseParameter:
    """One base parameter.

    Attributes:
        column: the regressor column it multiplies (``Iyy_link1``: a name of
            :func:`~urdfdyn.regressors.parameter_vector.parameters`).
        label: that column's label (``I1yy``).
        expression: sympy expression in the regressor's parameters (``I1yy + l1**2*(m2 + m3)``).
        physical: the same in the planar arm's m_i, l_i, r_i, I_i.
    """

    column: str
    label: str
    expression: Any
    physical: Any

    @property
    def text(self) -> str:
        """``expression`` as text."""
        return expression_text(self.expression)

    @property
    def physical_text(self) -> str:
        """``physical`` as text."""
        return expression_text(self.physical)


@dataclass(frozen=True)
class PlanarBaseParameters:
    """The base parameters of an n-link planar chain (:func:`base_parameters`).

    Attributes:
        n: number of links.
        parameters: the base parameters, in regressor column order.
        folded: the columns folded into others (not identifiable on their own).
        links: the link names the column names use (``link1``, ... unless given).
    """

    n: int
    parameters: tuple[BaseParameter, ...]
    folded: tuple[str, ...]
    links: tuple[str, ...]

    @property
    def expressions(self) -> list[Any]:
        """The base parameters as sympy expressions (regressor parameters)."""
        return [p.expression for p in self.parameters]

    @property
    def columns(self) -> tuple[str, ...]:
        """The regressor columns of the base parameters (Y_base = Y[:, these])."""
        return tuple(p.column for p in self.parameters)

    def values(self, pi: Mapping[str, float], lengths: Sequence[float]) -> np.ndarray:
        """Numeric base parameters from a parameter vector.

        Args:
            pi: regressor parameter values by name (``ParameterVector.as_dict()``).
            lengths: link lengths l_1..l_n [m] (joint i to joint i+1).

        Returns:
            π_base, shape (len(parameters),), so that τ = Y[:, columns] · π_base.
        """
        import sympy as sp
        if len(lengths) != self.n:
            raise InvalidInput(f"{self.n} link lengths needed, got {len(lengths)}")
        subs: dict[Any, float] = {sp.Symbol(f"l{i + 1}", positive=True): float(v)
                                  for i, v in enumerate(lengths)}
        for p in self.parameters:
            for sym in p.expression.free_symbols:
                if sym not in subs:
                    subs[sym] = float(pi[_name_of(sym, self.links)])
        return np.array([float(p.expression.xreplace(subs)) for p in self.parameters])

    def to_text(self) -> str:
        """The base parameters, one a line: column, combination, physical form."""
        lines = [f"Base parameters of the planar {self.n}-link chain ({len(self.parameters)} "
                 f"identifiable combinations; folded: {', '.join(self.folded) or 'none'}):"]
        width = max(len(p.column) for p in self.parameters)
        for p in self.parameters:
            lines.append(f"  {p.column:<{width}}  {p.text}  =  {p.physical_text}")
        return "\n".join(lines)

    def to_json_data(self) -> dict[str, Any]:
        """The base parameters as JSON-ready data."""
        return {"n": self.n, "folded": list(self.folded),
                "parameters": [{"column": p.column, "label": p.label, "expression": p.text,
                                "physical": p.physical_text} for p in self.parameters]}


def _name_of(sym: Any, links: Sequence[str]) -> str:
    """The regressor parameter name of a planar parameter Symbol (``m2·c2x`` -> ``mcx_link2``)."""
    from .parameter_vector import label
    for i, link in enumerate(links, start=1):
        for kind in PLANAR_KINDS:
            if sym.name == label(kind, i):
                return f"{kind}_{link}"
    raise InvalidInput(f"{sym} is not a planar regressor parameter")


def base_parameters(n: int, links: Sequence[str] | None = None, seed: int = 0
                    ) -> PlanarBaseParameters:
    """The base parameters of the n-link planar chain (see the module docstring).

    Args:
        n: number of links, 1..8 (n = 6 takes a few seconds).
        links: the link names for the column names (default ``link1`` .. ``linkn``, the names
            :meth:`PlanarArm.to_urdf <urdfdyn.model.arm.PlanarArm.to_urdf>` writes).
        seed: seed of the random rational sample states (the result does not depend on it).

    Returns:
        The :class:`PlanarBaseParameters`.
    """
    import sympy as sp
    from sympy.polys.matrices import DomainMatrix

    from .parameter_vector import label

    names = tuple(links) if links is not None else tuple(f"link{i}" for i in range(1, n + 1))
    if len(names) != n:
        raise InvalidInput(f"{n} link names needed, got {len(names)}")
    reg = planar_regressor(n)
    order = ([k for k, (kind, _) in enumerate(reg.kinds) if kind != "m"]
             + [k for k, (kind, _) in enumerate(reg.kinds) if kind == "m"])
    rng = np.random.default_rng(seed)

    def rational() -> Any:
        return sp.Rational(int(rng.integers(-9, 10)), int(rng.integers(1, 8)))

    ring_l = sp.polys.rings.ring(list(reg.l), sp.QQ)[0]
    rows = []
    for _ in range(n + _SAMPLES_EXTRA):
        ts = [rational() for _ in range(n)]
        point = ([(1 - t**2) / (1 + t**2) for t in ts] + [2 * t / (1 + t**2) for t in ts]
                 + [rational() for _ in range(2 * n)])
        values = [sp.QQ.convert(v) for v in point]    # c, s, dq, ddq: the ring's first 4n
        gravity = sp.QQ(981, 100)                      # any g ≠ 0 gives the same combinations
        for r in range(n):
            rows.append([_at(reg.polys[k][r], values, gravity, n, ring_l) for k in order])
    matrix = DomainMatrix(rows, (len(rows), len(order)), ring_l.to_domain()).to_field()
    echelon, pivots = matrix.rref()
    E = echelon.to_Matrix()
    params = [reg.params[k] for k in order]
    kinds = [reg.kinds[k] for k in order]
    dependent = [d for d in range(len(order)) if d not in pivots]
    physical = _physical_values(n)
    out = []
    for row, b in enumerate(pivots):
        expr = params[b] + sum((sp.factor(E[row, d]) * params[d] for d in dependent),
                               sp.Integer(0))
        lengths = [sp.Symbol(f"l{i}", positive=True) for i in range(1, n + 1)]
        powers = [x**2 for x in lengths] + lengths
        expr = sp.collect(sp.expand(expr), powers)
        phys = sp.collect(sp.expand(expr.xreplace(physical)), powers)
        kind, i = kinds[b]
        out.append(((i, PLANAR_KINDS.index(kind)),
                    BaseParameter(column=f"{kind}_{names[i - 1]}", label=label(kind, i),
                                  expression=expr, physical=phys)))
    out.sort(key=lambda item: item[0])
    folded = tuple(f"{kinds[d][0]}_{names[kinds[d][1] - 1]}" for d in dependent)
    return PlanarBaseParameters(n=n, parameters=tuple(p for _, p in out), folded=folded,
                                links=names)


def _at(poly: Any, values: list[Any], gravity: Any, n: int, ring_l: Any) -> Any:
    """``poly`` (over c, s, dq, ddq, l, g) at the given c, s, dq, ddq and g: a polynomial in l.

    A loop over the terms (sympy's ``evaluate`` builds a ring per variable: 10× slower here).
    """
    out: dict[tuple[int, ...], Any] = {}
    for monom, coeff in poly.terms():
        value = coeff * gravity ** monom[5 * n]
        for v, e in zip(values, monom[:4 * n], strict=True):
            if e:
                value *= v ** e
        key = monom[4 * n:5 * n]
        out[key] = out.get(key, 0) + value
    return ring_l.from_dict({k: v for k, v in out.items() if v})


def _physical_values(n: int) -> dict[Any, Any]:
    """Regressor parameters in the planar arm's physical ones.

    m·c_x = m r, m·c_z = 0, I_yy (about the joint) = I + m r² (I about the centre of mass,
    parallel-axis theorem).
    """
    import sympy as sp
    out: dict[Any, Any] = {}
    for i in range(1, n + 1):
        m, r, inertia = (sp.Symbol(f"{x}{i}", positive=True) for x in ("m", "r", "I"))
        out[parameter_symbol("mcx", i)] = m * r
        out[parameter_symbol("mcz", i)] = sp.Integer(0)
        out[parameter_symbol("Iyy", i)] = inertia + m * r**2
    return out
