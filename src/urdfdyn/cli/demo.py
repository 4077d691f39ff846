"""``urdfdyn demo``: the main job on the built-in arm (the article's 2-DOF arm)."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``demo`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser(
        "demo", help="the main job on the built-in arm: cross-check, simulate, audit, plot",
        description="Emit the article's 2-DOF arm as URDF, load it into Pinocchio, cross-check "
                    "the Lagrangian and Newton-Euler engines, audit the article's energy example, "
                    "compare four controllers, and write plots and trajectories. Exit 0 when the "
                    "cross-checks pass, 1 otherwise.")
    p.add_argument("--out", default="urdfdyn-demo", metavar="DIR",
                   help="output folder (default ./urdfdyn-demo/)")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn demo``; returns the exit code (0 when the cross-checks pass)."""
    import os

    from .._util.inputs import file_kind
    from ..demo import run_demo
    from ..errors import OutputError
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        kind = file_kind(os.stat(args.out).st_mode)
        raise OutputError(args.out, f"it is {kind}; --out names a folder")
    report = run_demo(args.out)      # writes every file into the folder (atomically) first
    print(report.to_text())
    return 0 if report.passed else 1
