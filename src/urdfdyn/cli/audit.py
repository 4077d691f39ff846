"""``urdfdyn audit``: how MuJoCo, PyBullet and Drake read a URDF, compared with Pinocchio."""

from __future__ import annotations

from ._model_options import add_model_options, model_options


def register(sub) -> None:
    """Add the ``audit`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser(
        "audit", help="how MuJoCo, PyBullet and Drake read a URDF, vs Pinocchio",
        description="Load the URDF into every installed peer (MuJoCo, PyBullet, Drake), as a "
                    "user would (as-loaded) and as the file says (as-intended), and compare M, "
                    "g, C·dq, tau, ddq and the total mass with Pinocchio on random states; "
                    "every disagreement is explained by a known importer behaviour (with the "
                    "URDF line and the remedy) or reported as UNEXPLAINED. Exit 0 when every "
                    "as-intended reading agrees and nothing is unexplained, 1 otherwise, 2 on "
                    "bad input (with --fix-for: see there). Peers: pip install "
                    "urdfdyn[peers].")
    p.add_argument("urdf", metavar="SOURCE",
                   help="URDF file or example-robot-data robot name (see `urdfdyn robots`)")
    p.add_argument("--peers", metavar="NAMES",
                   help="comma-separated peers (default: every registered peer)")
    add_model_options(p)
    p.add_argument("--samples", type=int, default=None, help="random states (default 20)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", metavar="PATH", help="also write the report as JSON")
    p.add_argument("--markdown", metavar="PATH", help="also write the report as Markdown")
    p.add_argument("--fix-for", metavar="PEER",
                   help="write (-o) a copy of the URDF rewritten for PEER (each change listed); "
                        "then say whether urdfdyn reads the copy as the original (max relative "
                        "change of M, g, C·dq, total mass, COM; a different robot names each "
                        "changed link and why) and audit the copy with PEER in both readings: "
                        "PASS, or each finding left with why no file change can remove it. "
                        "Exit 0 then, 1 when something unexplained (or a behaviour the copy "
                        "should have removed) is left, 2 on bad input; --json writes this "
                        "result (the copy's audit inside), --markdown the copy's audit")
    p.add_argument("-o", "--output", metavar="OUT", help="the fixed copy (with --fix-for)")
    p.set_defaults(run=run)


def _peer_names(text: str | None) -> list[str] | None:
    from ..errors import InvalidInput

    if text is None:
        return None
    names = [x.strip() for x in text.split(",") if x.strip()]
    if not names:
        raise InvalidInput("--peers needs at least one peer name")
    return names


def run(args) -> int:
    """Run ``urdfdyn audit``; returns the exit code (0 pass, 1 a disagreement)."""
    import os

    from .._util.files import atomic_write_text, check_outputs
    from ..audit.run import DEFAULT_SAMPLES, audit_urdf
    from ..errors import InvalidInput

    samples = DEFAULT_SAMPLES if args.samples is None else args.samples
    if samples < 1:
        raise InvalidInput(f"--samples must be >= 1, got {samples}")
    if (args.fix_for is None) != (args.output is None):
        raise InvalidInput("--fix-for PEER and -o OUT go together: give both")
    peers = _peer_names(args.peers)
    inputs = [("the URDF", args.urdf if os.path.exists(args.urdf) else None)]
    outputs = [("--json", args.json), ("--markdown", args.markdown), ("-o", args.output)]
    check_outputs(outputs, inputs)   # before any work
    options = model_options(args)
    if args.fix_for is not None:
        return _fix(args, options, samples)
    report = audit_urdf(args.urdf, peers, samples=samples, seed=args.seed, load_options=options)
    if args.json:      # the files first, then the words
        atomic_write_text(args.json, report.to_json() + "\n")
    if args.markdown:
        atomic_write_text(args.markdown, report.to_markdown())
    print(report.to_text(), end="")
    return report.exit_code()


def _fix(args, options: dict, samples: int) -> int:
    """``--fix-for PEER -o OUT``: write the copy, print the changes, what the copy is, its audit.

    Exit 0 when the copy passes (or everything left cannot be fixed in the file, or the peer is
    not installed), 1 when something unexplained or fixable is left (see
    :mod:`urdfdyn.audit.fixcheck`).
    """
    from .._util.files import atomic_write_text
    from ..audit.fixcheck import fix_copy

    report = fix_copy(args.urdf, args.fix_for, args.output, samples=samples, seed=args.seed,
                      load_options=options)
    if args.json:      # the files first, then the words
        atomic_write_text(args.json, report.to_json() + "\n")
    if args.markdown and report.audit is not None:
        atomic_write_text(args.markdown, report.audit.to_markdown())
    count = len(report.changes)
    print(f"wrote {args.output}: a copy of {args.urdf} for {report.peer} "
          f"({count} change{'s' if count != 1 else ''})")
    for change in report.changes:
        print(f"  {change}")
    if report.audit is not None:
        print()
        print(report.audit.to_text(), end="")
        print()
    print(report.to_text(), end="")
    return report.exit_code
