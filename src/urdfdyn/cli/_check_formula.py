"""``urdfdyn check URDF --formula FILE.py`` / ``--latex FILE.tex``: a user's formulas checked.

The formulas are compared term by term with urdfdyn's symbolic reference and numerically with
Pinocchio on the URDF (see :func:`urdfdyn.check.formula_check.check_formula_set`). Exit codes as
``check``: 0 every quantity agrees, 1 a mismatch, 2 bad input (the file, its line and entry named).
"""

from __future__ import annotations

__all__ = ["add_formula_options", "wants_formula_check", "run_formula_check"]


def add_formula_options(parser) -> None:
    """Add ``--formula`` and ``--latex`` to the ``check`` parser."""
    parser.add_argument("--formula", metavar="FILE.py",
                        help="check the sympy formulas M, C or Cdq, g, T, V this file defines "
                             "(symbols q1.., dq1.., m1.., l1.., r1.., I1.., g, or your own "
                             "mapped with SYMBOLS = {'theta1': 'q1', ...}) instead of an engine")
    parser.add_argument("--latex", metavar="FILE.tex",
                        help="check the formulas written in this LaTeX file (M_{11} = ..., "
                             "M = \\begin{bmatrix}...\\end{bmatrix}, G_1 = ..., C_{12} = ..., "
                             "T = ..., V = ...; see the README's 'Checking formulas')")


def wants_formula_check(args) -> bool:
    """Whether ``check`` was asked for formulas rather than an engine."""
    return bool(getattr(args, "formula", None) or getattr(args, "latex", None))


def run_formula_check(args) -> int:
    """Run the formula check for ``args``; returns the exit code (0 pass, 1 mismatch)."""
    import os

    from .._util.files import atomic_write_text, check_outputs
    from .._util.optional import require
    from ..check.formula_check import check_formula_set, resolve_arm
    from ..errors import InvalidInput

    require("sympy", "urdfdyn check --formula/--latex")   # the symbolic extra (exit 2 without)
    if args.latex:
        require("lark", "urdfdyn check --latex (sympy's LaTeX parser)")
    if args.formula and args.latex:
        raise InvalidInput("give either --formula FILE.py or --latex FILE.tex, not both")
    if args.engine != "auto":
        raise InvalidInput("--engine checks an engine, --formula/--latex check formulas: "
                           "give one of them")
    if args.samples < 1:
        raise InvalidInput(f"--samples must be >= 1, got {args.samples}")
    source = args.formula or args.latex
    inputs = [("the URDF", args.urdf if os.path.exists(args.urdf) else None),
              ("the formula file", source)]
    check_outputs([("--json", args.json), ("--markdown", args.markdown)], inputs)
    arm, robot, where = resolve_arm(args.urdf)
    if args.formula:
        from ..check.formula_input import from_python_file
        formulas = from_python_file(args.formula, n=arm.n_dof)
    else:
        from ..check.latex_input import from_latex_file
        formulas = from_latex_file(args.latex, n=arm.n_dof)
    report = check_formula_set(formulas, arm, robot, where, samples=args.samples, seed=args.seed)
    if args.json:
        atomic_write_text(args.json, report.to_json() + "\n")
    if args.markdown:
        atomic_write_text(args.markdown, report.to_markdown() + "\n")
    print(report.to_text())
    return 0 if report.passed else 1
