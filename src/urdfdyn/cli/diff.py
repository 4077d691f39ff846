"""``urdfdyn diff``: the dynamics difference between two versions of a URDF (or a xacro file)."""

from __future__ import annotations

from ._model_options import add_model_options, model_options


def register(sub) -> None:
    """Add the ``diff`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("diff", help="what changed between two URDFs: links, joints, dynamics",
                       description="Compare two versions of a robot (URDF or xacro files, or "
                                   "robot names): links and joints matched by name (added, "
                                   "removed; mass, centre of mass, inertia in the link frame; "
                                   "joint type, parent, child, origin, axis, limits, damping, "
                                   "friction, mimic), each change with its line in both files; "
                                   "then the largest change of M, g, C·dq, the total mass and "
                                   "the whole-robot centre of mass over seeded random states of "
                                   "the common joints (a joint in one file only is held at 0). "
                                   "Exit 0 (also when things changed), 1 when --fail-above is "
                                   "given and the largest relative change of M, g or the total "
                                   "mass is above it, 2 on bad input.")
    p.add_argument("a", metavar="A", help="the old URDF, xacro file or robot name")
    p.add_argument("b", metavar="B", help="the new URDF, xacro file or robot name")
    add_model_options(p)
    p.add_argument("--samples", type=int, default=100, metavar="N",
                   help="random states (default 100)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--json", metavar="PATH", help="also write the report as JSON")
    p.add_argument("--markdown", metavar="PATH", help="also write the report as Markdown")
    p.add_argument("--fail-above", type=float, default=None, metavar="X",
                   help="exit 1 when the largest relative change of M, g or the total mass "
                        "(each: max |B − A| over entries and states, divided by max |A| over "
                        "entries and states) is above X (e.g. 1e-6); default: never")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn diff``; returns the exit code (1 only with ``--fail-above`` exceeded)."""
    import math
    import os

    from .._util.files import atomic_write_text, check_outputs
    from ..diff import diff_urdfs
    from ..diff.report import GATED
    from ..errors import InvalidInput

    if args.samples < 1:
        raise InvalidInput(f"--samples must be >= 1, got {args.samples}")
    if args.fail_above is not None and not (math.isfinite(args.fail_above)
                                            and args.fail_above >= 0):
        raise InvalidInput(f"--fail-above must be a finite number >= 0, got {args.fail_above}")
    inputs = [(f"the URDF {s}", s) for s in (args.a, args.b) if os.path.exists(s)]
    check_outputs([("--json", args.json), ("--markdown", args.markdown)], inputs)
    options = model_options(args)
    report = diff_urdfs(args.a, args.b, samples=args.samples, seed=args.seed,
                        package_dirs=options["package_dirs"],
                        floating_base=options.get("floating_base"),
                        mimic=options.get("mimic", "coupled"), xacro=options.get("xacro"),
                        xacro_args=options.get("xacro_args"))
    if args.json:      # the files first, then the words (a reader may stop early)
        atomic_write_text(args.json, report.to_json() + "\n")
    if args.markdown:
        atomic_write_text(args.markdown, report.to_markdown() + "\n")
    print(report.to_text())
    if report.fails(args.fail_above):
        print(f"FAIL: largest relative change {report.largest_relative:.3e} of "
              f"{', '.join(GATED)} is above --fail-above {args.fail_above:g}")
        return 1
    return 0
