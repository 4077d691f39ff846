"""``urdfdyn derive``: the symbolic equations of a planar chain, as text, LaTeX or Python."""

from __future__ import annotations

import sys

MAX_DOF = 8
"""The most joints ``derive`` derives without ``--force``. The derivation's time about doubles per
joint (``python scripts/bench_symbolic.py --max-dof 9``, one fresh process per n, on the 2-core
machine of the README: planar(n) 0.9 s at n = 6, 2.1 s at 7, 4.4 s at 8, 6.9 s at 9; plus the
LaTeX or Python form), and its memory with it: a mistyped ``--dof 100000`` would fill memory
instead of failing."""


def register(sub) -> None:
    """Add the ``derive`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("derive", help="symbolic M, C, g, T, V of a planar chain (sympy)",
                       description="Derive M(q), the Christoffel C(q, dq), g(q), T and V of a "
                                   "planar chain symbolically, with named parameters (per link "
                                   "m, l, r = com_ratio*l, I; gravity g), for --dof N or the "
                                   "arm of a planar URDF (its values are listed, and are the "
                                   "defaults of the --python engine).")
    p.add_argument("urdf", metavar="SOURCE", nargs="?",
                   help="a planar-chain URDF file (as `urdfdyn emit` writes) or robot name")
    p.add_argument("--dof", type=int, help="number of joints (>= 1), symbolic parameters only")
    form = p.add_mutually_exclusive_group()
    form.add_argument("--text", dest="form", action="store_const", const="text",
                      help="readable text, sympy syntax (the default)")
    form.add_argument("--latex", dest="form", action="store_const", const="latex",
                      help="LaTeX: the notation table and every entry (M_{11} = ...)")
    form.add_argument("--python", dest="form", action="store_const", const="python",
                      help="a numpy engine class for `urdfdyn check --engine FILE.py:CLASS`")
    p.add_argument("--force", action="store_true",
                   help=f"derive more than {MAX_DOF} joints (the time about doubles per joint)")
    p.add_argument("--class-name", help="class name of --python (default Planar<N>Dynamics)")
    p.add_argument("--gravity", type=float,
                   help="gravity along -z of a URDF's arm [m/s^2] (default 9.81; URDF does not "
                        "store it)")
    p.add_argument("-o", "--output", help="output file, written atomically (default: standard "
                                          "output)")
    p.set_defaults(run=run, form="text")


def run(args) -> int:
    """Run ``urdfdyn derive``; returns the exit code."""
    from .._util.files import atomic_write_text, check_outputs
    from .._util.optional import require
    from ..errors import InvalidInput

    require("sympy", "urdfdyn derive")   # the symbolic extra: one line, exit 2 without it
    if args.urdf is not None and args.dof is not None:
        raise InvalidInput("give either --dof N or a planar URDF, not both (a URDF's arm has "
                           "its own number of joints)")
    if args.urdf is None and args.dof is None:
        raise InvalidInput("give --dof N (symbolic parameters) or a planar URDF (its values)")
    if args.dof is not None and args.dof < 1:
        raise InvalidInput(f"--dof must be >= 1, got {args.dof}")
    if args.dof is not None:
        _check_size(args.dof, f"--dof {args.dof} is", args.force)
    if args.gravity is not None and args.urdf is None:
        raise InvalidInput("--gravity sets the value of a URDF's arm; with --dof, g stays a "
                           "symbol")
    if args.class_name is not None and args.form != "python":
        raise InvalidInput("--class-name names the class of --python; add --python")
    check_outputs([("-o", args.output)], [("the URDF", args.urdf)])   # before any work
    gravity = 9.81 if args.gravity is None else args.gravity
    arm = None if args.urdf is None else _planar_arm(args.urdf, gravity)
    if arm is not None:
        _check_size(arm.n_dof, f"{args.urdf} is a planar chain of {arm.n_dof} joints,",
                    args.force)
    from ..symbolic import planar, to_latex, to_python, to_text

    sym = planar(arm.n_dof if arm is not None else args.dof)
    if args.form == "latex":
        text = to_latex(sym, arm)
    elif args.form == "python":
        text = to_python(sym, arm, class_name=args.class_name)
    else:
        text = to_text(sym, arm)
    if args.output is None:
        sys.stdout.write(text)
        return 0
    atomic_write_text(args.output, text)
    what = f"the {sym.n}-DOF planar chain" + ("" if arm is None else f" of {arm.name!r}")
    print(f"wrote {args.output}: {args.form} of {what}")
    if args.form == "python":
        name = args.class_name or f"Planar{sym.n}Dynamics"
        source = args.urdf if arm is not None else "URDF"
        print(f"check it: urdfdyn check {source} --engine {args.output}:{name}")
    return 0


def _check_size(n: int, what: str, force: bool) -> None:
    """Refuse more than :data:`MAX_DOF` joints unless ``--force`` (``what`` begins the line)."""
    from ..errors import InvalidInput

    if n > MAX_DOF and not force:
        raise InvalidInput(f"{what} above derive's limit of {MAX_DOF} joints: the "
                           "derivation's time about doubles per joint (4.4 s at 8 joints, 6.9 s "
                           "at 9, and memory grows with it); add --force to derive it anyway")


def _planar_arm(source: str, gravity: float):
    """The PlanarArm of a planar URDF file or robot name (an error says why it is not planar)."""
    import os

    from ..model.arm import PlanarArm

    if os.path.exists(source):
        return PlanarArm.from_urdf(source, gravity=gravity)
    from ..model.robot import load
    robot = load(source, geometry=False)    # a robot name, or the error naming the valid ones
    return PlanarArm.from_urdf(robot.urdf, gravity=gravity)  # type: ignore[arg-type]
