"""``urdfdyn check``: cross-check an engine against Pinocchio on random states."""

from __future__ import annotations

from ..engines.registry import engine_help
from ._check_formula import add_formula_options, run_formula_check, wants_formula_check
from ._model_options import add_model_options, model_options


def register(sub) -> None:
    """Add the ``check`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("check", help="cross-check an engine against Pinocchio",
                       description="Compare an engine with Pinocchio (CRBA/RNEA/ABA) on random "
                                   "states, term by term. Exit 0 when every row passes, 1 on a "
                                   "mismatch, 2 on bad input.")
    p.add_argument("urdf", metavar="SOURCE",
                   help="URDF file or example-robot-data robot name (see `urdfdyn robots`)")
    p.add_argument("--engine", default="auto",
                   help=f"{engine_help()} (default auto); MODULE:ATTR is an engine object, or "
                        "a class or factory called with the PlanarArm recovered from a planar "
                        "URDF, else a urdfdyn.RobotDescription; MODULE may be a path to a .py "
                        "file.")
    add_model_options(p)
    p.add_argument("--samples", type=int, default=1000, help="random states (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--joint-names", help="the engine's joint order, comma separated, when it "
                                         "differs from the URDF's")
    from ._check_derivatives import HELP as DERIVATIVES_HELP
    p.add_argument("--derivatives", action="store_true", help=DERIVATIVES_HELP)
    p.add_argument("--json", metavar="PATH", help="also write the report as JSON")
    p.add_argument("--markdown", metavar="PATH", help="also write the report as Markdown")
    p.add_argument("--regressor", action="store_true",
                   help="check a joint-torque regressor instead: --engine MODULE:ATTR has "
                        "regressor(q, dq, ddq) -> Y (n, p), compared column by column with "
                        "Pinocchio's (planar chains: base parameters shown too)")
    add_formula_options(p)
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn check``; returns the exit code (0 pass, 1 mismatch)."""
    import os

    from .._util.files import atomic_write_text, check_outputs
    from ..check.crosscheck import crosscheck
    from ..engines import PinocchioDynamics
    from ..engines.registry import build_engine
    from ..errors import InvalidInput
    from ..model.robot import load

    modes = [name for name, on in (("--formula/--latex", wants_formula_check(args)),
                                   ("--regressor", args.regressor),
                                   ("--derivatives", args.derivatives)) if on]
    if len(modes) > 1:
        raise InvalidInput(f"{' and '.join(modes)} are different checks: give one of them")
    if wants_formula_check(args):
        return run_formula_check(args)
    if args.samples < 1:
        raise InvalidInput(f"--samples must be >= 1, got {args.samples}")
    if args.regressor:
        from ._check_regressor import run_regressor
        return run_regressor(args)
    module = args.engine.partition(":")[0] if ":" in args.engine else None
    inputs = [("the URDF", args.urdf if os.path.exists(args.urdf) else None),
              ("the engine module", module if module and os.path.exists(module) else None)]
    outputs = [("--json", args.json), ("--markdown", args.markdown)]
    check_outputs(outputs, inputs)   # before any work
    robot = load(args.urdf, geometry=False, **model_options(args))
    from ._options import print_cause, report_auto_choice, warn_lint_errors
    warn_lint_errors(robot, "check")
    reference = PinocchioDynamics(robot)
    names = None
    if args.joint_names:
        names = [x.strip() for x in args.joint_names.split(",") if x.strip()]
    if args.derivatives:
        from ._check_derivatives import derivative_report
        report = derivative_report(args.engine, robot, reference, samples=args.samples,
                                   seed=args.seed, joint_names=names)
    else:
        report = crosscheck(build_engine(args.engine, robot), reference, samples=args.samples,
                            seed=args.seed, joint_names=names)
    if args.json:      # the files first, then the words (a reader may stop early)
        atomic_write_text(args.json, report.to_json() + "\n")
    if args.markdown:
        atomic_write_text(args.markdown, report.to_markdown() + "\n")
    # said once the run stands (a bad option stays a one-line error), before the verdict
    report_auto_choice(args.engine, robot, "check")
    if args.debug:   # the top-level --debug: where the user's code raised (each error once)
        seen: set[tuple[str, str]] = set()
        for cause in report.causes:
            key = (type(cause).__name__, str(cause))
            if key not in seen:
                seen.add(key)
                print_cause(cause)
    print(report.to_text())
    return 0 if report.passed else 1
