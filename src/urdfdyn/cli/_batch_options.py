"""The batch options of ``urdfdyn simulate`` (no numpy: building the parser stays light)."""

from __future__ import annotations

from typing import Any

__all__ = ["add_batch_options", "wants_batch"]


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


def wants_batch(args: Any) -> bool:
    """Whether the command runs a batch (``--samples`` or ``--initial-states``)."""
    return args.samples is not None or args.initial_states is not None
