"""``urdfdyn bench``: cost of Lagrangian vs Newton–Euler vs Pinocchio as the DOF grows."""

from __future__ import annotations

from typing import Literal


def _dofs(text: str) -> list[int]:
    from ..errors import InvalidInput

    try:
        dofs = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InvalidInput(f"--dofs must be comma-separated integers, got {text!r}") from None
    if not dofs or min(dofs) < 1:
        raise InvalidInput(f"--dofs must list integers >= 1, got {text!r}")
    return sorted(set(dofs))


DEFAULT_MAX_DOF = 50   # urdfdyn.bench.spec.DEFAULT_MAX_DOF (not imported: the parser is built
                       # at start-up, the bench package only when the command runs)


def register(sub) -> None:
    """Add the ``bench`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser(
        "bench", help="time Lagrangian vs Newton-Euler vs Pinocchio as the DOF grows",
        description="Time the mass matrix, inverse and forward dynamics of planar arms for "
                    "n = 2..N, single-state and batched, for the Lagrangian, Newton-Euler and "
                    "Pinocchio engines (median of repeats, interleaved); fit the growth "
                    "exponents; check the speed targets at planar_6dof; report peak memory. "
                    "Absolute times vary with the machine: read the ratios.")
    p.add_argument("--max-dof", type=int, default=DEFAULT_MAX_DOF,
                   help="largest n of the default sweep 2,3,4,6,8,12,16,24,32,40,50,64,80,100 "
                        f"(default {DEFAULT_MAX_DOF})")
    p.add_argument("--dofs", help="explicit comma-separated list of n (overrides --max-dof)")
    p.add_argument("--batch", type=int, default=10_000,
                   help="states per batched call up to n = 16, batch*(16/n)^2 beyond "
                        "(default 10000)")
    p.add_argument("--repeats", type=int, default=5, help="timed repeats per case (default 5)")
    p.add_argument("--single-calls", type=int, default=200,
                   help="single-state calls per timed repeat (default 200)")
    p.add_argument("--memory-dof", type=int, default=None,
                   help="n for the peak-memory measurement (default: the largest n of the "
                        "sweep; 0 skips it)")
    p.add_argument("--no-targets", action="store_true", help="skip the speed targets")
    p.add_argument("--no-textbook", action="store_true",
                   help="skip the textbook Lagrangian M*ddq + C*dq + g (O(n^3), slow at large n)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    p.add_argument("--markdown", metavar="PATH", help="also write the tables as Markdown")
    p.add_argument("--plot", metavar="PATH", help="also write a log-log plot (PNG)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--strict", action="store_true", help="exit 1 when a speed target is not met")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn bench``; returns the exit code."""
    from .._util.files import atomic_write_text, check_outputs
    from ..bench import default_dofs, run_bench
    from ..errors import InvalidInput
    from ._options import Progress

    if args.max_dof < 1:
        raise InvalidInput(f"--max-dof must be >= 1, got {args.max_dof}")
    # before the sweep, not after it
    check_outputs([("--json", args.json), ("--markdown", args.markdown), ("--plot", args.plot)])
    dofs = _dofs(args.dofs) if args.dofs else list(default_dofs(args.max_dof))
    memory_dof: int | Literal["largest"] | None = (
        "largest" if args.memory_dof is None else args.memory_dof if args.memory_dof > 0
        else None)
    steps = len(dofs) + (not args.no_targets) + (memory_dof is not None)
    done = 0

    with Progress(not args.no_progress, description="urdfdyn bench", delay=0.0) as bar:
        def progress(label: str) -> None:
            nonlocal done
            done += 1
            bar(done, steps, label)

        result = run_bench(dofs, batch=args.batch, repeats=args.repeats,
                           single_calls=args.single_calls, targets=not args.no_targets,
                           memory_dof=memory_dof, textbook=not args.no_textbook,
                           seed=args.seed, progress=progress)
    if args.json:      # the files first, then the words (a reader may stop early)
        atomic_write_text(args.json, result.to_json() + "\n")
    if args.markdown:
        atomic_write_text(args.markdown, result.to_markdown() + "\n")
    if args.plot:
        result.plot(args.plot)
    print(result.to_text())
    missed = [t for t in result.targets if t.met is False]
    return 1 if (args.strict and missed) else 0
