"""A user's formulas evaluated numerically against a reference on random states.

The reference is Pinocchio on the URDF (CRBA, RNEA, energies) when there is a robot, else the
symbolic reference at the same parameter values. A formula written in another but equivalent
form passes here even where the term tables differ. Tolerance: :data:`REL_TOL` of the quantity's
magnitude over the states: both sides are evaluated in double precision (rounding ~1e-15 of the
magnitude), while a wrong term is at least a parameter's share of the entry (≳ 1e-3).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .formula_set import Quantity, entry_label

__all__ = ["REL_TOL", "NumericRow", "numeric_rows", "random_states", "skew_row"]

FloatArray = NDArray[np.float64]

REL_TOL = 1e-9
"""Relative tolerance of every numeric row (see the module docstring)."""


@dataclass
class NumericRow:
    """One quantity's numeric comparison.

    Attributes:
        quantity: ``M``, ``g``, ``T``, ``V``; ``C·dq`` for C (as a matrix) or C·dq;
            ``Mdot-2C skew`` for the skew property (informational, never fails the check).
        max_abs: largest absolute difference over the states and entries.
        max_rel: ``max_abs`` over the quantity's magnitude.
        passed: ``max_rel <= REL_TOL``.
        wrong: names of the entries whose own error exceeds the tolerance.
        detail: what was compared.
    """

    quantity: str
    max_abs: float
    max_rel: float
    passed: bool
    wrong: list[str] = field(default_factory=list)
    detail: str = ""

    @property
    def required(self) -> bool:
        """Whether the row counts towards the verdict (every row but the skew property)."""
        return self.quantity != "Mdot-2C skew"

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON."""
        return {"quantity": self.quantity, "max_abs": self.max_abs, "max_rel": self.max_rel,
                "tolerance": REL_TOL, "passed": self.passed, "required": self.required,
                "wrong_entries": list(self.wrong), "detail": self.detail}


def random_states(n: int, samples: int, seed: int) -> tuple[FloatArray, FloatArray]:
    """``samples`` random (q, dq): q uniform in [−π, π] rad, dq in [−2, 2] rad/s; (samples, n)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (samples, n)), rng.uniform(-2.0, 2.0, (samples, n))


def evaluate(expr: Any, values: dict[Any, float], n: int, q: FloatArray,
             dq: FloatArray) -> FloatArray:
    """``expr`` at the parameter ``values`` on every state; shape (samples,)."""
    import sympy

    from .formula_symbols import canonical_symbol

    args = [canonical_symbol(f"q{i + 1}") for i in range(n)] + \
        [canonical_symbol(f"dq{i + 1}") for i in range(n)]
    fixed = sympy.sympify(expr).xreplace(values)
    function = sympy.lambdify(args, fixed, modules="numpy")
    out = function(*q.T, *dq.T)
    return np.broadcast_to(np.asarray(out, dtype=float), (len(q),)).copy()


def _row(name: str, quantity: Quantity, mine: dict[tuple[int, int], FloatArray],
         ref: dict[tuple[int, int], FloatArray], detail: str,
         offset: bool = False) -> NumericRow:
    """Compare the entries in ``mine`` with ``ref``'s; an offset is removed when asked."""
    errors, scale = {}, 0.0
    for index, value in mine.items():
        expected = ref[index]
        diff = value - expected
        if offset:   # V: only differences of V matter (its zero is arbitrary)
            diff = diff - np.median(diff)
            expected = expected - np.mean(expected)
        # an entry that is nan or infinite anywhere (0/0, a NaN number) is wrong: inf
        errors[index] = float(np.max(np.abs(diff))) if np.all(np.isfinite(diff)) else np.inf
        scale = max(scale, float(np.max(np.abs(expected))))
    scale = scale or 1.0
    worst = max(errors.values(), default=0.0)
    wrong = [entry_label("Cdq" if name == "C·dq" else quantity.name, i)
             for i, e in errors.items() if e / scale > REL_TOL]
    return NumericRow(name, worst, worst / scale, worst / scale <= REL_TOL, wrong, detail)


def numeric_rows(quantities: dict[str, Quantity], reference: dict[str, Any],
                 values: dict[Any, float], n: int, q: FloatArray, dq: FloatArray,
                 source: str) -> list[NumericRow]:
    """One row per quantity the user gave (C as C·dq), against ``reference``.

    Args:
        quantities: the user's filled quantities.
        reference: ``"M"`` (samples, n, n), ``"g"`` (samples, n), ``"Cdq"`` (samples, n),
            ``"T"``, ``"V"`` (samples,) at the states ``q``, ``dq``.
        values: the parameter values the user's symbols take.
        n: number of joints.
        q: the joint angles of the states [rad], (samples, n).
        dq: their rates [rad/s], (samples, n).
        source: what the reference is (``pinocchio`` or ``symbolic``), for the row's detail.
    """
    import sympy

    rows = []
    for name, quantity in quantities.items():
        if name == "C":
            dq_vec = sympy.Matrix([sympy.Symbol(f"dq{i + 1}", real=True) for i in range(n)])
            given = quantity.entries
            matrix = sympy.Matrix([[given.get((i, j), 0) for j in range(n)] for i in range(n)])
            product = matrix * dq_vec
            mine = {(i, 0): evaluate(product[i], values, n, q, dq) for i in range(n)}
            expected = {ix: reference["Cdq"][:, ix[0]] for ix in mine}
            rows.append(_row("C·dq", quantity, mine, expected,
                             f"your C times dq vs {source} C(q, dq)·dq"))
            continue
        mine = {ix: evaluate(e, values, n, q, dq) for ix, e in quantity.entries.items()}
        ref = reference[name]
        if name == "M":
            expected = {ix: ref[:, ix[0], ix[1]] for ix in mine}
            detail = f"vs {source} M(q)"
        elif name in ("g", "Cdq"):
            expected = {ix: ref[:, ix[0]] for ix in mine}
            detail = f"vs {source} {'g(q)' if name == 'g' else 'C(q, dq)·dq'}"
        else:
            expected = {ix: ref for ix in mine}
            detail = f"vs {source} {name}" + (" (up to a constant)" if name == "V" else "")
        rows.append(_row("C·dq" if name == "Cdq" else name, quantity, mine, expected, detail,
                         offset=name == "V"))
    return rows


def skew_row(M: Any, C: Any, values: dict[Any, float], n: int, q: FloatArray,
             dq: FloatArray, whose_M: str) -> NumericRow:
    """Whether Ṁ − 2C is skew-symmetric (Ṁ = Σ_k ∂M/∂q_k·dq_k, exact), on the states.

    Tolerance :data:`REL_TOL` of max |Ṁ| (exact derivatives: only rounding remains).
    """
    import sympy

    qs = [sympy.Symbol(f"q{i + 1}", real=True) for i in range(n)]
    dqs = [sympy.Symbol(f"dq{i + 1}", real=True) for i in range(n)]
    Mdot = sympy.zeros(n, n)
    for qk, dqk in zip(qs, dqs, strict=True):
        Mdot += M.diff(qk) * dqk
    S = Mdot - 2 * C
    worst, scale = 0.0, 0.0
    for i in range(n):
        for j in range(n):
            worst = max(worst, float(np.max(np.abs(evaluate(S[i, j] + S[j, i], values, n, q,
                                                            dq)))))
            scale = max(scale, float(np.max(np.abs(evaluate(Mdot[i, j], values, n, q, dq)))))
    scale = scale or 1.0
    return NumericRow("Mdot-2C skew", worst, worst / scale, worst / scale <= REL_TOL,
                      detail=f"Ṁ − 2C skew-symmetric, Ṁ from {whose_M} M")
