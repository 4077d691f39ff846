"""One canonical form for a dynamics formula: a sum of coefficient × monomial × trig atom.

Floats become exact rationals (``0.5`` -> 1/2); products and powers of sines and cosines are
turned into sums (product-to-sum, sympy's ``fu.TR8``, repeated to a fixed point) and everything
is expanded, so ``cos(q1)·cos(q2) − sin(q1)·sin(q2)`` becomes the atom ``cos(q1 + q2)``: angle
sums stay atoms, and two formulas are equal exactly when their term tables are. A term's key is the
term without its number (``m2*l1*r2*cos(q2)``); its value is the number (``1``).
"""

from __future__ import annotations

from typing import Any

from .formula_symbols import Names, split_name

__all__ = ["terms", "describe", "split_term", "number_text"]

_MAX_PASSES = 8
"""Product-to-sum passes; each removes one level of trig products (a formula has few)."""

_STEM_ORDER = {"m": 0, "l": 1, "r": 2, "I": 3}


def canonical(expr: Any) -> Any:
    """``expr`` in the canonical form (an expanded sum, trig of angle sums as atoms)."""
    import sympy
    from sympy.simplify.fu import TR8

    expr = sympy.sympify(expr)
    if expr.atoms(sympy.Float):
        expr = sympy.nsimplify(expr, rational=True)
    expr = sympy.expand(expr)
    for _ in range(_MAX_PASSES):
        if not expr.atoms(sympy.sin, sympy.cos):
            break
        new = sympy.expand(TR8(expr))
        if new == expr:
            break
        expr = new
    return expr


def terms(expr: Any) -> dict[Any, Any]:
    """The canonical form of ``expr`` as a table: term without its number -> the number."""
    import sympy

    table: dict[Any, Any] = {}
    for term in sympy.Add.make_args(canonical(expr)):
        if term == 0:
            continue
        number, rest = term.as_coeff_Mul()
        table[rest] = table.get(rest, 0) + number
    return {key: value for key, value in table.items() if value != 0}


def split_term(key: Any) -> tuple[Any, Any]:
    """A term key -> (its non-trig part, its trig part); either may be 1."""
    import sympy

    plain: list[Any] = []
    trig: list[Any] = []
    for factor in sympy.Mul.make_args(key):
        (trig if factor.atoms(sympy.sin, sympy.cos) else plain).append(factor)
    return sympy.Mul(*plain), sympy.Mul(*trig)


def _order(factor: Any) -> tuple[int, int, int, str]:
    base = factor.as_base_exp()[0]
    name = str(base)
    parts = split_name(name)
    if name == "g":
        return (1, 0, 0, name)
    if parts is not None and parts[0] in _STEM_ORDER:
        return (0, _STEM_ORDER[parts[0]], parts[1], name)
    if parts is not None:       # dq before q outside trig
        return (2, parts[1], 0 if parts[0] == "dq" else 1, name)
    return (3, 0, 0, name)


def describe(key: Any, names: Names) -> str:
    r"""A term key in the user's symbols: ``m_2·L_1·l_{c2}·cos(\theta_2)``."""
    import sympy

    if key == 1:
        return "1 (a constant)"
    rename = {s: sympy.Symbol(names.user_name(str(s))) for s in key.free_symbols}
    parts = []
    for factor in sorted(sympy.Mul.make_args(key), key=_order):
        base, exp = factor.as_base_exp()
        text = sympy.sstr(base.xreplace(rename)) if not base.is_Symbol \
            else names.user_name(str(base))
        parts.append(text if exp == 1 else f"{text}^{exp}")
    return "·".join(parts)


def number_text(value: Any) -> str:
    """An exact coefficient as text: ``2``, ``-1/2``, ``0.3333`` for an inexact one."""
    import sympy

    value = sympy.nsimplify(value)
    if value.is_Rational:
        return str(value)
    return f"{float(value):.6g}"
