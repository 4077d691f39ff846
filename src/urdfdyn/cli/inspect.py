"""``urdfdyn inspect``: the kinematic tree, masses, inertias and the problems found (lint)."""

from __future__ import annotations

from ._model_options import add_model_options, model_options


def register(sub) -> None:
    """Add the ``inspect`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("inspect", help="show a URDF's tree, masses and inertias; lint it",
                       description="Print the link/joint tree (types, axes, limits), each link's "
                                   "mass, centre of mass and inertia, the total mass, and every "
                                   "problem found (inconsistent inertias, links without "
                                   "<inertial>, zero or non-unit axes, mimic and continuous "
                                   "joints, missing meshes, duplicate names, several roots, "
                                   "dangling joints, unknown elements and attributes with the "
                                   "valid name meant). Exit 0 without errors (warnings "
                                   "allowed unless --strict), 1 when any error is found, 2 on "
                                   "bad input.")
    p.add_argument("source", metavar="SOURCE",
                   help="URDF file or example-robot-data robot name (see `urdfdyn robots`)")
    add_model_options(p)
    p.add_argument("--json", metavar="PATH", help="also write the report as JSON")
    p.add_argument("--quiet", action="store_true", help="print only the findings")
    p.add_argument("--strict", action="store_true",
                   help="warnings are errors (exit 1 when any warning is found)")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn inspect``; returns the exit code (1 when an error is found).

    With ``--strict`` every warning is reported as an error (and so exits 1).
    """
    import os
    from dataclasses import replace

    from .._util.files import atomic_write_text, check_outputs
    from ..lint.inspect import inspect_urdf

    source = args.source if os.path.exists(args.source) else None
    check_outputs([("--json", args.json)], [("the URDF", source)])
    report = inspect_urdf(args.source, **model_options(args))
    if args.strict:   # the report itself says so: its text, JSON and exit code agree
        report.findings = [replace(f, severity="error") if f.severity == "warning" else f
                           for f in report.findings]
    if args.json:      # the file first, then the words (a reader may stop early)
        atomic_write_text(args.json, report.to_json() + "\n")
    print(report.to_text(quiet=args.quiet))
    return 0 if report.passed else 1
