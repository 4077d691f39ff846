"""``urdfdyn expand``: write the URDF a xacro file expands to (the text urdfdyn reads)."""

from __future__ import annotations

import sys


def register(sub) -> None:
    """Add the ``expand`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("expand", help="expand a xacro file into the URDF urdfdyn reads",
                       description="Expand a xacro file in-process (the xacro package; "
                                   "$(find pkg) is looked up in --package-dir folders, then in "
                                   "the folders above the file) and write the URDF: the text "
                                   "that check, inspect, simulate and play read for a xacro "
                                   "source, so the line numbers of their messages (\"FILE "
                                   "(expanded):LINE\") are lines of this output. xacro evaluates "
                                   "the Python expressions of ${...} and $(eval ...): expand "
                                   "only files you trust.")
    p.add_argument("source", metavar="SOURCE", help="xacro file (e.g. my_robot.urdf.xacro)")
    p.add_argument("--xacro-arg", action="append", default=[], metavar="NAME:=VALUE",
                   help="a xacro argument (repeatable), e.g. --xacro-arg prefix:=left_")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="folder containing the packages of $(find pkg) (repeatable)")
    p.add_argument("-o", "--output", metavar="PATH",
                   help="write the URDF here (atomically; never over the xacro file or one it "
                        "includes); default: standard output")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn expand``; returns the exit code."""
    from .._util.files import atomic_write_text, check_outputs
    from ..model.xacro import expand_xacro

    outputs = [("-o", args.output)]
    check_outputs(outputs, [("the xacro file", args.source)])
    expansion = expand_xacro(args.source, args.xacro_arg, package_dirs=args.package_dir)
    for message in expansion.messages:
        print(f"urdfdyn expand: xacro says: {message}", file=sys.stderr)
    if args.output is None:
        sys.stdout.write(expansion.text)
        return 0
    check_outputs(outputs, [("a file the xacro file includes", f) for f in expansion.files])
    atomic_write_text(args.output, expansion.text)
    lines = expansion.text.count("\n")
    print(f"wrote {args.output}: {lines} lines, {expansion.source} expanded"
          + (f" with {' '.join(f'{k}:={v}' for k, v in expansion.args.items())}"
             if expansion.args else ""))
    return 0
