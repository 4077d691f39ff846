"""``urdfdyn robots``: the example-robot-data robots urdfdyn can load by name."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``robots`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("robots", help="list the example-robot-data robots loadable by name",
                       description="List every example-robot-data robot with its base (fixed or "
                                   "floating) and size (nq, nv), read through urdfdyn's own "
                                   "loader (each URDF is screened and built by Pinocchio; no "
                                   "meshes are loaded, nothing is cached). Robots that cannot "
                                   "be loaded are listed with the reason.")
    p.add_argument("--json", metavar="PATH", help="also write the list as JSON")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn robots``; returns the exit code."""
    from .._util.files import atomic_write_text
    from ..model.robot_list import list_robots

    robots = list_robots()
    if args.json:      # the file first, then the words (a reader may stop early)
        atomic_write_text(args.json, robots.to_json() + "\n")
    print(robots.to_text())
    return 0
