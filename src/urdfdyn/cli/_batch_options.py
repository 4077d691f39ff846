"""The batch options of ``urdfdyn simulate`` (no numpy: building the parser stays light)."""

from __future__ import annotations

from typing import Any

__all__ = ["add_batch_options", "wants_batch", "THREAD_ENGINES", "thread_option"]

THREAD_ENGINES = ("pinocchio", "newton-euler")
"""Engines whose batched calls run on several threads (``--threads``; as
:data:`urdfdyn.engines.registry.THREAD_ENGINES`, not imported here to keep the parser light)."""


def add_batch_options(p: Any) -> None:
    """The batch options of ``urdfdyn simulate``."""
    p.add_argument("--samples", metavar="B", help="run B initial states at once: --q0 plus "
                   "noise of --q0-spread (a Monte-Carlo batch; prints the spread of outcomes)")
    p.add_argument("--q0-spread", metavar="S", default="0.1",
                   help="with --samples: noise added to --q0 [rad] (default 0.1)")
    p.add_argument("--spread-kind", choices=("uniform", "normal"), default="uniform",
                   help="with --samples: uniform in [-S, S] (default) or normal with standard "
                        "deviation S")
    p.add_argument("--seed", default="0", help="with --samples: seed of the noise (default 0)")
    p.add_argument("--initial-states", metavar="FILE",
                   help="run a batch from a file of initial states: .npy (B, n) q0 or (B, 2n) "
                        "q0 then dq0; .npz with arrays q0 (B, n) and optionally dq0; .csv rows "
                        "of n (q0) or 2n (q0, dq0) numbers")
    p.add_argument("--threads", metavar="K",
                   help="with a batch: threads of the engine's batched forward dynamics "
                        "(engines " + ", ".join(THREAD_ENGINES) + "; pinocchio: abaInParallel, "
                        "newton-euler: its compiled kernel); default: one thread (pinocchio), "
                        "the numpy recursion (newton-euler)")


def wants_batch(args: Any) -> bool:
    """Whether the command runs a batch (``--samples`` or ``--initial-states``)."""
    return args.samples is not None or args.initial_states is not None


def thread_option(args: Any) -> dict[str, int]:
    """``{"threads": K}`` for :func:`~urdfdyn.engines.registry.build_engine`, or ``{}``.

    Raises:
        InvalidInput: ``--threads`` without a batch, with another engine, or not an int >= 1.
    """
    from ..errors import InvalidInput

    if args.threads is None:
        return {}
    if not wants_batch(args):
        raise InvalidInput("--threads applies to a batch (--samples or --initial-states)")
    if args.engine not in THREAD_ENGINES + ("auto",):   # auto: build_engine names its pick
        raise InvalidInput(f"--threads applies to the engines {', '.join(THREAD_ENGINES)}; "
                           f"--engine is {args.engine!r}")
    try:
        threads = int(args.threads)
    except ValueError:
        threads = 0
    if threads < 1:
        raise InvalidInput(f"--threads must be an int >= 1, got {args.threads!r}")
    return {"threads": threads}
