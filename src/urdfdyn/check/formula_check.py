"""Check a user's M, C (or C·dq), g, T, V formulas: :func:`check_formula`.

Symbolically against :func:`urdfdyn.symbolic.planar` (term by term, in the user's symbols), then
numerically against Pinocchio on the URDF at the arm's parameter values, so an equivalent form
passes; a quantity that differs term by term but agrees there is compared again at random
parameter values (:mod:`.formula_general`), so a slip the URDF's numbers hide fails. C is
compared through C·dq (several C give the same C·dq), and the skew property of Ṁ − 2C is
reported alongside.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ..errors import InvalidFormula
from .formula_angles import absolute_angle_hint
from .formula_diff import Finding, diff_entries
from .formula_numeric import NumericRow, evaluate, numeric_rows, random_states, skew_row
from .formula_report import FormulaReport
from .formula_set import FormulaSet, Quantity

__all__ = ["check_formula", "check_formula_set"]


def check_formula(M: Any = None, C: Any = None, Cdq: Any = None, g: Any = None, T: Any = None,
                  V: Any = None, *, arm: Any = None, symbols: dict[str, str] | None = None,
                  latex: str | os.PathLike[str] | None = None, samples: int = 200,
                  seed: int = 0) -> FormulaReport:
    """Check sympy formulas of a planar chain against urdfdyn's reference and Pinocchio.

    Args:
        M: joint-space inertia [kg·m²], n×n sympy Matrix (or nested list).
        C: Coriolis matrix [kg·m²/s], n×n; compared through C·dq and the skew property.
        Cdq: C(q, dq)·dq [N·m], n×1, when given directly.
        g: gravity torques [N·m], n×1.
        T: kinetic energy [J], an expression.
        V: potential energy [J], an expression (compared up to a constant).
        arm: a :class:`~urdfdyn.model.arm.PlanarArm` or the path of a planar URDF: the numbers
            come from Pinocchio on it; ``None`` compares with the symbolic reference at random
            parameter values.
        symbols: your symbol names -> urdfdyn's (``{"theta1": "q1", "L1": "l1"}``); urdfdyn's
            names are ``q1.., dq1.., m1.., l1.., r1.., I1.., g``.
        latex: instead of sympy objects, LaTeX text or the path of a ``.tex`` file (see
            :mod:`urdfdyn.check.latex_input`).
        samples: number of random states of the numeric comparison.
        seed: their seed.

    Returns:
        the :class:`~urdfdyn.check.formula_report.FormulaReport`.

    Raises:
        InvalidFormula: nothing given, an unknown symbol, or a wrong matrix size.
        MissingDependency: sympy (or, for ``latex``, lark) is not installed.
    """
    from .._util.optional import require
    from .formula_input import from_objects

    require("sympy", "ud.check_formula")
    if latex is not None:
        require("lark", "ud.check_formula(latex=...) (sympy's LaTeX parser)")

    planar_arm, robot, where = resolve_arm(arm)
    given = {"M": M, "C": C, "Cdq": Cdq, "g": g, "T": T, "V": V}
    n = planar_arm.n_dof if planar_arm is not None else None
    if latex is not None:
        from .latex_input import from_latex_file, from_latex_text

        if any(value is not None for value in given.values()):
            raise InvalidFormula("give the formulas either as sympy objects or as latex=, "
                                 "not both")
        text = os.fspath(latex)
        is_file = not isinstance(latex, str) or (text.endswith(".tex") and "\\" not in text
                                                 and os.path.isfile(text))
        formulas = from_latex_file(text, n) if is_file else from_latex_text(text, n)
        return check_formula_set(formulas, planar_arm, robot, where, samples=samples,
                                 seed=seed, source=text if is_file else "LaTeX text")
    if all(value is None for value in given.values()):
        raise InvalidFormula("give at least one of M, C, Cdq, g, T, V (or latex=)")
    formulas = from_objects(given, symbols=symbols, n=n)
    return check_formula_set(formulas, planar_arm, robot, where, samples=samples, seed=seed,
                             source="Python objects")


def resolve_arm(arm: Any) -> tuple[Any, Any, str]:
    """``arm`` (PlanarArm, URDF path or None) -> (PlanarArm, Robot, what to call the reference)."""
    from ..model.arm import PlanarArm
    from ..model.robot import from_text, load

    if arm is None:
        return None, None, "the symbolic reference"
    if isinstance(arm, (str, os.PathLike)):
        if not os.path.isfile(arm):
            raise InvalidFormula(f"formulas are checked on a planar chain's URDF file (e.g. "
                                 f"urdf/planar_2dof.urdf); {os.fspath(arm)!r} is not a file")
        planar_arm = PlanarArm.from_urdf(arm)
        return planar_arm, load(arm, geometry=False), f"pinocchio on {os.fspath(arm)}"
    planar_arm = PlanarArm.from_model(arm)
    return planar_arm, from_text(planar_arm.to_urdf()), f"pinocchio on the arm {planar_arm.name}"


def _fill(formulas: FormulaSet, notes: list[str]) -> None:
    """M's missing entries from symmetry; C's missing entries are 0 (each said in a note)."""
    M = formulas.quantities.get("M")
    if M is not None:
        filled = [ix for ix in M.all_indices() if ix not in M.entries and ix[::-1] in M.entries]
        for ix in filled:
            M.entries[ix] = M.entries[ix[::-1]]
        if filled:
            notes.append("by symmetry: " + ", ".join(f"{M.label(ix)} = {M.label(ix[::-1])}"
                                                     for ix in filled))
    C = formulas.quantities.get("C")
    if C is not None:
        zero = [ix for ix in C.all_indices() if ix not in C.entries]
        for ix in zero:
            C.entries[ix] = 0
        if zero:
            notes.append("taken as 0 (not given): " + ", ".join(C.label(ix) for ix in zero))


def _substitutions(formulas: FormulaSet, arm: Any, sym: Any, notes: list[str]) -> dict[Any, Any]:
    """r_i -> com_ratio_i·l_i for each link whose l_i the user writes but never its r_i."""
    import sympy

    subs = {}
    for i in range(sym.n):
        if formulas.names.uses("r", i + 1) or not formulas.names.uses("l", i + 1):
            continue
        ratio = 0.5 if arm is None else float(arm.links[i].com_ratio)
        subs[sym.r[i]] = sympy.nsimplify(ratio, rational=True) * sym.l[i]
    full = _reference_entries(sym, {})
    compared = set().union(*(full[name][ix].free_symbols for name, quantity
                             in formulas.quantities.items() for ix in quantity.entries))
    shown = {r: v for r, v in subs.items() if r in compared}   # only the r_i that matter
    if shown:
        from .formula_canon import describe, number_text

        names = formulas.names
        text = ", ".join(f"{names.user_name(str(r))} = {number_text(v.as_coeff_Mul()[0])}·"
                         f"{describe(v.as_coeff_Mul()[1], names)}" for r, v in shown.items())
        where = "the URDF's com_ratio" if arm is not None else "no arm given: com_ratio 1/2"
        notes.append(f"your formulas use lengths but no COM distance r_i; compared with {text} "
                     f"({where})")
    return subs


def _reference_entries(sym: Any, subs: dict[Any, Any]) -> dict[str, Any]:
    import sympy

    dq = sympy.Matrix(sym.dq)
    ref = {"M": sym.M, "C": sym.C, "Cdq": sym.C * dq, "g": sym.g,
           "T": sympy.Matrix([[sym.T]]), "V": sympy.Matrix([[sym.V]])}
    return {name: value.xreplace(subs) for name, value in ref.items()}


def _random_values(sym: Any, subs: dict[Any, Any], seed: int) -> dict[Any, float]:
    """Parameter values for a check without an arm (masses, lengths, inertias of a real arm)."""
    rng = np.random.default_rng(seed + 1)
    values: dict[Any, float] = {sym.gravity: 9.81}
    for i in range(sym.n):
        values[sym.m[i]] = float(rng.uniform(0.5, 2.0))
        values[sym.l[i]] = float(rng.uniform(0.3, 1.0))
        values[sym.r[i]] = float(rng.uniform(0.2, 0.8)) * values[sym.l[i]]
        values[sym.I[i]] = float(rng.uniform(0.01, 0.1))
    for r, expr in subs.items():
        values[r] = float(expr.xreplace(values))
    return values


def check_formula_set(formulas: FormulaSet, arm: Any, robot: Any, where: str, *,
                      samples: int = 200, seed: int = 0, source: str | None = None
                      ) -> FormulaReport:
    """Check a :class:`~urdfdyn.check.formula_set.FormulaSet` (from any input) and report.

    Args:
        formulas: the user's formulas.
        arm: the PlanarArm, or ``None`` (symbolic reference at random parameters).
        robot: its loaded Robot (for Pinocchio), or ``None``.
        where: what the reference is called in the report.
        samples: number of random states.
        seed: their seed.
        source: the report's name for the input (default: the formulas' file).
    """
    from ..symbolic import planar

    n = formulas.n if arm is None else arm.n_dof
    if n is None or (formulas.n is not None and formulas.n != n):
        raise InvalidFormula(f"wrong matrix size: the formulas are for {formulas.n} joints but "
                             f"the robot has {n}", path=formulas.source)
    notes: list[str] = list(formulas.notes)
    _fill(formulas, notes)
    sym = planar(n)
    subs = _substitutions(formulas, arm, sym, notes)
    ref = _reference_entries(sym, subs)
    undefined = _undefined(formulas)
    findings = undefined + _symbolic(formulas, ref, notes, {(f.quantity, f.index)
                                                             for f in undefined})
    compared = _as_compared(formulas)
    convention = None
    if any(f.kind not in ("constant", "undefined") for f in findings) and not undefined:
        convention = absolute_angle_hint(compared, ref, n, formulas.names)
        if convention and len(findings) > 1:    # all from the angles: said once, not each
            findings = []
    values = sym.values(arm) if arm is not None else _random_values(sym, subs, seed)
    values.update({r: float(expr.xreplace(values)) for r, expr in subs.items()})
    q, dq = random_states(n, samples, seed)
    numbers = _reference_numbers(robot, ref, values, n, q, dq,
                                 gravity=None if arm is None else arm.gravity)
    kind = "pinocchio" if robot is not None else "symbolic"
    rows: list[NumericRow] = numeric_rows(formulas.quantities, numbers, values, n, q, dq, kind)
    general = _general(findings, compared, rows, ref, sym, values, formulas, seed, arm)
    if general is not None and general.kind == "coincidence":
        rows = [_coincidence_row(row, general) for row in rows]
    if "C" in formulas.quantities:
        import sympy

        C = sympy.Matrix(n, n, lambda i, j: formulas.quantities["C"].entries[(i, j)])
        M_user = formulas.quantities.get("M")
        full = M_user is not None and len(M_user.entries) == n * n
        M = sympy.Matrix(n, n, lambda i, j: M_user.entries[(i, j)]) if full and M_user \
            else ref["M"]
        rows.append(skew_row(M, C, values, n, q, dq, "your" if full else "the reference"))
    return FormulaReport(source or formulas.source or "Python objects", n, where, samples, seed,
                         rows, findings, notes, convention=convention, generality=general)


_ROW_NAME = {"Cdq": "C·dq"}


def _as_compared(formulas: FormulaSet) -> dict[str, dict[tuple[int, int], Any]]:
    """The user's quantities as the numbers compare them: a C matrix as its C·dq."""
    import sympy

    out = {}
    for name, quantity in formulas.quantities.items():
        if name != "C":
            out[name] = dict(quantity.entries)
            continue
        n = quantity.shape[0]
        dq = sympy.Matrix([sympy.Symbol(f"dq{i + 1}", real=True) for i in range(n)])
        entries = quantity.entries
        C = sympy.Matrix([[entries[(i, j)] for j in range(n)] for i in range(n)])
        product = C * dq
        out["Cdq"] = {(i, 0): product[i] for i in range(n)}
    return out


def _undefined(formulas: FormulaSet) -> list[Finding]:
    """An entry that is nan, ±oo or zoo (``0/0``, ``1/0``, a NaN float): one finding."""
    import sympy

    found = []
    bad = (sympy.nan, sympy.zoo, sympy.oo, -sympy.oo)
    for name, quantity in formulas.quantities.items():
        for index in sorted(quantity.entries):
            expr = sympy.sympify(quantity.entries[index])
            if any(expr.has(b) for b in bad) or (expr.is_Float and not expr.is_finite):
                found.append(Finding(name, index, quantity.label(index), "undefined",
                                     f"{quantity.where(index)}the entry is undefined "
                                     f"({sympy.sstr(expr)}: e.g. 0/0, 1/0 or a NaN number)"))
    return found


def _general(findings: list[Finding], compared: dict[str, dict[tuple[int, int], Any]],
             rows: list[NumericRow], ref: dict[str, Any], sym: Any, values: dict[Any, float],
             formulas: FormulaSet, seed: int, arm: Any) -> Any:
    """Random-parameter comparison of the quantities that differ term by term but pass."""
    from .formula_general import generality

    passed = {row.quantity for row in rows if row.passed}
    differing = {"Cdq" if f.quantity == "C" else f.quantity for f in findings
                 if f.kind not in ("constant", "undefined")}
    chosen = {name: compared[name] for name in compared
              if name in differing and _ROW_NAME.get(name, name) in passed}
    if not chosen:
        return None
    return generality(chosen, ref, sym, values, formulas.names, seed, arm is not None)


def _coincidence_row(row: NumericRow, general: Any) -> NumericRow:
    """A row that passed only at the URDF's values: FAIL, with the random-parameter numbers."""
    from dataclasses import replace

    from .formula_set import entry_label

    for name in general.wrong:
        if _ROW_NAME.get(name, name) == row.quantity:
            return replace(row, max_abs=general.max_abs[name], max_rel=general.max_rel[name],
                           passed=False, wrong=[entry_label(name, ix)
                                                for ix in general.wrong[name]],
                           detail=row.detail + " at random parameter values (the URDF's "
                                               "hide the difference)")
    return row


def _symbolic(formulas: FormulaSet, ref: dict[str, Any], notes: list[str],
              skip: set[tuple[str, tuple[int, int]]]) -> list[Finding]:
    """Every symbolic finding; C through C·dq, its entries only when C·dq differs.

    ``skip``: (quantity, index) of undefined entries (a C with one is not compared by terms).
    """
    import sympy

    findings: list[Finding] = []
    names = formulas.names
    for name, quantity in formulas.quantities.items():
        table = ref[name]
        given = {ix: e for ix, e in quantity.entries.items() if (name, ix) not in skip}
        reference = {ix: table[ix] for ix in given}
        labels = {ix: quantity.label(ix) for ix in given}
        if name != "C":
            findings += diff_entries(name, labels, given, reference, names)
            continue
        if len(given) < len(quantity.entries):
            continue
        n = quantity.shape[0]
        dq = sympy.Matrix([sympy.Symbol(f"dq{i + 1}", real=True) for i in range(n)])
        entries = quantity.entries
        product = sympy.Matrix([[entries[(i, j)] for j in range(n)] for i in range(n)]) * dq
        cdq = Quantity("Cdq", (n, 1), {(i, 0): product[i] for i in range(n)})
        by_product = diff_entries("Cdq", {ix: cdq.label(ix) + " of your C" for ix in cdq.entries},
                                  cdq.entries, {ix: ref["Cdq"][ix] for ix in cdq.entries}, names)
        by_entry = diff_entries("C", labels, quantity.entries, reference, names)
        findings += by_product
        if by_product:
            findings += by_entry
        elif by_entry:
            notes.append("your C differs from the Christoffel C entry by entry ("
                         + ", ".join(sorted({f.label for f in by_entry})) + ") but gives the "
                         "same C·dq: C is not unique (see the skew row)")
    return findings


def _reference_numbers(robot: Any, ref: dict[str, Any], values: dict[Any, float], n: int,
                       q: np.ndarray, dq: np.ndarray, gravity: float | None = None
                       ) -> dict[str, Any]:
    """The reference's M, g, C·dq, T, V on the states: Pinocchio's, or the symbolic ones'."""
    if robot is not None:
        from ..engines.pinocchio import PinocchioDynamics

        engine = PinocchioDynamics(robot, gravity=gravity)
        gvec = engine.gravity_vector(q)
        return {"M": engine.mass_matrix(q), "g": gvec,
                "Cdq": engine.bias_forces(q, dq) - gvec,
                "T": engine.kinetic_energy(q, dq), "V": engine.potential_energy(q)}

    def each(name: str) -> np.ndarray:
        matrix = ref[name]
        out = np.empty((len(q), matrix.rows, matrix.cols))
        for i in range(matrix.rows):
            for j in range(matrix.cols):
                out[:, i, j] = evaluate(matrix[i, j], values, n, q, dq)
        return out

    return {"M": each("M"), "g": each("g")[:, :, 0], "Cdq": each("Cdq")[:, :, 0],
            "T": each("T")[:, 0, 0], "V": each("V")[:, 0, 0]}
