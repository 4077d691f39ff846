"""Whether formulas that agree at the URDF's parameter values agree at any values.

The numeric rows compare at one set of parameter values (the URDF's). A slip can hide there: a
forgotten ``m1`` when the URDF has m1 = 1, ``m2`` for ``m3`` on a uniform arm, ``l1/2`` for
``r1`` when com_ratio is 1/2. So when the term-by-term comparison finds a difference, the user's
entries and the symbolic reference are compared again at :data:`DRAWS` random parameter draws
(seeded): equal there too is an identity the term tables do not see; different there is a
coincidence of the URDF's values, named by the fewest relations (``m1 = 1.0``, ``m2 = m3``,
``r1 = 1/2·l1``) that make the difference vanish. Tolerance :data:`~.formula_numeric.REL_TOL` of
the reference's magnitude: an identity agrees to rounding (~1e-15), a slip by a parameter's share.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from .formula_canon import number_text
from .formula_numeric import REL_TOL
from .formula_symbols import Names

__all__ = ["DRAWS", "Generality", "generality"]

DRAWS = 4
"""Random parameter draws (each on :data:`STATES` states): a wrong term shows on any of them."""

STATES = 16
"""Random states per draw."""

_MAX_NAMED = 4
"""Relations named at most; more read "only at this URDF's values"."""


@dataclass
class Generality:
    """What the random-parameter comparison found.

    Attributes:
        kind: ``identity`` (equal at random values too), ``coincidence`` (equal only at the
            URDF's values: a FAIL), or ``arm`` (the formulas write numbers for parameters:
            equal for this arm, checked at its values only).
        text: the sentence the report prints.
        quantities: the quantities concerned (``M``, ``C``, ``Cdq``, ``g``, ``T``, ``V``).
        wrong: quantity -> the 0-based indices that differ at random values (``coincidence``).
        max_abs, max_rel: quantity -> the largest difference there (absolute, relative).
    """

    kind: str
    text: str
    quantities: list[str]
    wrong: dict[str, list[tuple[int, int]]]
    max_abs: dict[str, float]
    max_rel: dict[str, float]

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON."""
        return {"kind": self.kind, "text": self.text, "quantities": list(self.quantities),
                "wrong": {k: [list(ix) for ix in v] for k, v in self.wrong.items()},
                "max_abs": dict(self.max_abs), "max_rel": dict(self.max_rel)}


@dataclass
class _Relation:
    """One coincidence the URDF's values may hold: a fixed value, two equal ones, r = ratio·l."""

    kind: str            # "value", "equal" or "ratio"
    a: Any
    b: Any = None
    ratio: float = 0.0

    def apply(self, values: dict[Any, np.ndarray], urdf: dict[Any, float]) -> None:
        if self.kind == "value":
            values[self.a] = np.full_like(values[self.a], urdf[self.a])
        elif self.kind == "equal":
            values[self.b] = values[self.a]
        else:
            values[self.a] = self.ratio * values[self.b]

    def text(self, names: Names, urdf: dict[Any, float]) -> str:
        a = names.user_name(str(self.a))
        if self.kind == "value":
            return f"{a} = {urdf[self.a]:g}"
        b = names.user_name(str(self.b))
        if self.kind == "equal":
            return f"{a} = {b} = {urdf[self.a]:g}"
        return f"{a} = {number_text(_nice(self.ratio))}·{b}"


def _nice(x: float) -> Any:
    import sympy

    return sympy.nsimplify(x, rational=True, tolerance=1e-12)


def _typed_number(x: Any) -> bool:
    """Whether a number in a formula reads as typed from data (a float, or an odd fraction).

    A fraction counts when its denominator has a prime factor other than 2 and 3 (0.2 = 1/5,
    0.48 = 12/25, 9.81 = 981/100; a derivation's own fractions are ½, ⅓, ¼, 1/12, ...). Input
    readers turn decimals into exact fractions, so the float may already be a Rational here.
    """
    import sympy

    if isinstance(x, sympy.Float):
        return True
    if not isinstance(x, sympy.Rational) or x.q == 1:
        return False
    return any(p not in (2, 3) for p in sympy.primefactors(int(x.q)))


def _relations(params: list[Any], urdf: dict[Any, float], sym: Any) -> list[_Relation]:
    """Every coincidence the URDF's values hold: each value, equal values, r_i = ratio·l_i."""
    found = [_Relation("value", p) for p in params]
    for a, b in itertools.combinations(params, 2):
        if np.isclose(urdf[a], urdf[b], rtol=1e-12, atol=0.0):
            found.append(_Relation("equal", a, b))
    for r, length in zip(sym.r, sym.l, strict=True):
        if r in params and length in params and urdf[length] > 0:
            found.append(_Relation("ratio", r, length, urdf[r] / urdf[length]))
    return found


def _differences(user: dict[str, dict[tuple[int, int], Any]], ref: dict[str, Any], sym: Any,
                 params: list[Any]) -> dict[str, dict[tuple[int, int], tuple[Any, Any]]]:
    """Each entry's lambdified (user − reference, reference), by quantity and index."""
    import sympy

    args = [*sym.q, *sym.dq, *params]
    still = {s: 0 for s in (*sym.q, *sym.dq)}
    out: dict[str, dict[tuple[int, int], tuple[Any, Any]]] = {}
    for name, entries in user.items():
        out[name] = {}
        for index, expr in entries.items():
            mine, theirs = sympy.sympify(expr), ref[name][index]
            if name == "V":      # up to a constant: compare V(q) − V(0)
                mine, theirs = mine - mine.xreplace(still), theirs - theirs.xreplace(still)
            out[name][index] = (sympy.lambdify(args, mine - theirs, modules="numpy"),
                                sympy.lambdify(args, theirs, modules="numpy"))
    return out


def _draws(params: list[Any], urdf: dict[Any, float], held: set[Any], seed: int
           ) -> dict[Any, np.ndarray]:
    """Random parameter values, one per (draw, state): masses 0.5–2 kg, lengths 0.3–1 m."""
    rng = np.random.default_rng(seed + 7)
    size = DRAWS * STATES
    values: dict[Any, np.ndarray] = {}
    ranges = {"m": (0.5, 2.0), "l": (0.3, 1.0), "r": (0.1, 0.6), "I": (0.01, 0.1)}
    for p in params:
        lo, hi = ranges.get(str(p)[0], (5.0, 15.0))
        draw = rng.uniform(lo, hi, DRAWS)
        values[p] = np.full(size, urdf[p]) if p in held else np.repeat(draw, STATES)
    return values


def _compare(functions: dict[str, dict[tuple[int, int], tuple[Any, Any]]], states: list[Any],
             values: dict[Any, np.ndarray], params: list[Any]
             ) -> tuple[dict[str, list[tuple[int, int]]], dict[str, float], dict[str, float]]:
    """Entries that differ, and each quantity's largest difference (absolute, relative)."""
    wrong: dict[str, list[tuple[int, int]]] = {}
    worst_abs: dict[str, float] = {}
    worst_rel: dict[str, float] = {}
    size = DRAWS * STATES
    args = [*states, *(values[p] for p in params)]
    for name, entries in functions.items():
        diffs, scale = {}, 0.0
        for index, (difference, reference) in entries.items():
            d = np.broadcast_to(np.asarray(difference(*args), dtype=float), (size,))
            r = np.broadcast_to(np.asarray(reference(*args), dtype=float), (size,))
            diffs[index] = float(np.max(np.abs(d))) if np.all(np.isfinite(d)) else np.inf
            scale = max(scale, float(np.max(np.abs(r))))
        scale = scale or 1.0
        bad = [ix for ix, e in diffs.items() if not e / scale <= REL_TOL]
        if bad:
            wrong[name] = bad
        worst_abs[name] = max(diffs.values(), default=0.0)
        worst_rel[name] = worst_abs[name] / scale
    return wrong, worst_abs, worst_rel


def generality(user: dict[str, dict[tuple[int, int], Any]], ref: dict[str, Any], sym: Any,
               urdf: dict[Any, float], names: Names, seed: int, has_arm: bool) -> Generality:
    """Compare the user's entries with the reference at random parameter values.

    Args:
        user: quantity (``M``, ``Cdq``, ``g``, ``T``, ``V``; C as Cdq) -> index -> expression
            (urdfdyn's symbols), only the quantities that differ term by term.
        ref: quantity -> the reference Matrix (same substitutions as the comparison).
        sym: the symbolic reference (its q, dq, parameter symbols).
        urdf: the parameter values the numeric rows used (the URDF's).
        names: the user's notation.
        seed: seed of the draws and states.
        has_arm: whether ``urdf`` are an arm's values (else random ones already).
    """
    import sympy

    written = set().union(*(sympy.sympify(e).free_symbols for entries in user.values()
                            for e in entries.values()))
    params = [p for p in sym.parameters() if any(p in ref[k][ix].free_symbols or p in written
                                                 for k in user for ix in user[k])]
    # an entry with typed-in decimals (0.2 for m2·r2 = 0.8·0.25, already multiplied out;
    # see _typed_number): each parameter of the reference's entry it does not write may be
    # among those numbers, so it is held at the URDF's value (the verdict then says "for this
    # arm's numbers, not in general", naming each). Without decimals a parameter never written
    # is drawn: a forgotten m1 with m1 = 1 in the URDF fails.
    held: set[Any] = set()
    for name, entries in user.items():
        for index, e in entries.items():
            expr = sympy.sympify(e)
            if has_arm and any(_typed_number(x) for x in expr.atoms(sympy.Number)):
                held |= ref[name][index].free_symbols - expr.free_symbols
    held &= set(params)
    functions = _differences(user, ref, sym, params)
    rng = np.random.default_rng(seed + 11)
    n = sym.n
    states = [np.tile(rng.uniform(-np.pi, np.pi, STATES), DRAWS) for _ in range(n)] + \
        [np.tile(rng.uniform(-2.0, 2.0, STATES), DRAWS) for _ in range(n)]
    base = _draws(params, urdf, held, seed)
    wrong, worst_abs, worst_rel = _compare(functions, states, base, params)
    quantities = list(user)
    if not wrong:
        if held:
            fixed = ", ".join(f"{names.user_name(str(p))} (the URDF's is {urdf[p]:g})"
                              for p in sorted(held, key=str))
            text = (f"your formulas never write {fixed}: they hold with this arm's numbers "
                    "written in, not in general (the other parameters were drawn at random)")
            return Generality("arm", text, quantities, {}, worst_abs, worst_rel)
        text = ("the term-by-term differences below cancel at random parameter values too: "
                "your formulas are equivalent (an identity the term-by-term comparison does "
                "not see)")
        return Generality("identity", text, quantities, {}, worst_abs, worst_rel)
    where = "this URDF" if has_arm else "the parameter values used"
    cause = _explain(functions, states, params, urdf, held, seed, sym, names)
    because = f"only because {cause} in {where}" if cause else f"only at {where}'s values"
    parts = ", ".join(f"{name if name != 'Cdq' else 'C·dq'} by up to {worst_rel[name]:.2e}"
                      for name in quantities if name in wrong)
    text = (f"your formulas equal the reference {because}: at random parameter values "
            f"({DRAWS} draws, seed {seed}) they differ ({parts} relative), so they are wrong")
    return Generality("coincidence", text, [k for k in quantities if k in wrong], wrong,
                      worst_abs, worst_rel)


def _explain(functions: Any, states: list[Any], params: list[Any], urdf: dict[Any, float],
             held: set[Any], seed: int, sym: Any, names: Names) -> str | None:
    """The fewest relations of the URDF's values that make the difference vanish (greedy).

    All relations together are the URDF's values themselves; each is dropped in turn (fixed
    values first, then r = ratio·l, then equal pairs) when the rest still hide the difference.
    """
    order = {"value": 0, "ratio": 1, "equal": 2}
    relations = sorted(_relations([p for p in params if p not in held], urdf, sym),
                       key=lambda r: order[r.kind])

    def vanishes(group: list[_Relation]) -> bool:
        values = _draws(params, urdf, held, seed)
        for relation in sorted(group, key=lambda r: order[r.kind]):
            relation.apply(values, urdf)
        return not _compare(functions, states, values, params)[0]

    kept = list(relations)
    if not vanishes(kept):
        return None
    for relation in relations:
        trial = [r for r in kept if r is not relation]
        if vanishes(trial):
            kept = trial
    return _named(kept, urdf, names)


def _named(kept: list[_Relation], urdf: dict[Any, float], names: Names) -> str | None:
    """The relations as text, chains of equal values merged: ``m1 = m2 = m3 = 1``."""
    groups: list[list[Any]] = []
    ratios = [r for r in kept if r.kind == "ratio"]
    for relation in (r for r in kept if r.kind != "ratio"):
        members = [relation.a] if relation.b is None else [relation.a, relation.b]
        hit = [group for group in groups if any(m in group for m in members)]
        merged = [m for group in hit for m in group]
        merged += [m for m in members if m not in merged]
        groups = [group for group in groups if group not in hit] + [merged]
    if not (groups or ratios) or len(groups) + len(ratios) > _MAX_NAMED:
        return None
    texts = [" = ".join(names.user_name(str(p)) for p in group) + f" = {urdf[group[0]]:g}"
             for group in groups]
    return " and ".join(texts + [r.text(names, urdf) for r in ratios])
