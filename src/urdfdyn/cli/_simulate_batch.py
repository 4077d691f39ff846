"""``urdfdyn simulate --samples B`` / ``--initial-states FILE``: a batch of runs (Monte-Carlo).

The initial states are ``--q0`` (default zeros inside the limits) plus noise of ``--q0-spread``
(uniform in ±spread, or normal with that standard deviation: ``--spread-kind``), drawn from
``numpy.random.default_rng(--seed)``; or read from a file (:func:`read_initial_states`). Every
run has the command's other settings (``--dq0`` shared). The summary (a
:class:`~urdfdyn.sim.batch_summary.BatchSummary`) renders itself; ``-o`` writes the batch,
``--plot`` the spread of the angles. Exit 0 when every run finished, 1 when any diverged (the
summary names them; ``-o`` is still written).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInput

__all__ = ["add_batch_options", "wants_batch", "read_initial_states", "batch_initial_states",
           "run_batch"]

FloatArray = NDArray[np.float64]
MAX_SAMPLES = 10**6
"""Most runs of one batch from the command line."""


from ._batch_options import add_batch_options, wants_batch  # noqa: E402,F401 (re-exported)


def _split(arr: FloatArray, n: int, path: str) -> tuple[FloatArray, FloatArray | None]:
    if arr.ndim == 1 and arr.shape[0] in (n, 2 * n):
        arr = arr[None]
    if arr.ndim != 2 or arr.shape[1] not in (n, 2 * n) or len(arr) == 0:
        raise InvalidInput(f"initial states must have shape (B, {n}) (q0) or (B, {2 * n}) "
                           f"(q0 then dq0) for this {n}-joint robot, got {arr.shape}", path=path)
    if arr.shape[1] == n:
        return arr, None
    return arr[:, :n], arr[:, n:]


def read_initial_states(path: str, n: int) -> tuple[FloatArray, FloatArray | None]:
    """``(q0 (B, n), dq0 (B, n) or None)`` from a .npy, .npz or .csv file (see the options).

    Raises:
        InvalidInput: unreadable file, another extension, wrong shapes (naming the file).
    """
    ext = os.path.splitext(path)[1].lower()
    if not os.path.isfile(path):
        raise InvalidInput("no such file (--initial-states)", path=path)
    try:
        if ext == ".npy":
            q0, dq0 = _split(np.asarray(np.load(path, allow_pickle=False), dtype=float), n, path)
        elif ext == ".npz":
            with np.load(path, allow_pickle=False) as npz:
                if "q0" not in npz.files:
                    raise InvalidInput(f"needs an array named q0 (found: "
                                       f"{', '.join(npz.files) or 'none'})", path=path)
                q0 = np.atleast_2d(np.asarray(npz["q0"], dtype=float))
                dq0 = (np.atleast_2d(np.asarray(npz["dq0"], dtype=float))
                       if "dq0" in npz.files else None)
            if q0.ndim != 2 or q0.shape[1] != n:
                raise InvalidInput(f"q0 must have shape (B, {n}), got {q0.shape}", path=path)
        elif ext == ".csv":
            q0, dq0 = _split(np.loadtxt(path, delimiter=",", ndmin=2, dtype=float), n, path)
        else:
            raise InvalidInput(f"initial states are read from .npy, .npz or .csv, not "
                               f"{ext or 'a file without extension'}", path=path)
    except InvalidInput:
        raise
    except (OSError, ValueError) as exc:
        raise InvalidInput(f"cannot read initial states ({type(exc).__name__}: {exc})",
                           path=path) from None
    if dq0 is not None and dq0.shape != q0.shape:
        raise InvalidInput(f"dq0 must have the shape of q0 {q0.shape}, got {dq0.shape}",
                           path=path)
    if len(q0) > MAX_SAMPLES:
        raise InvalidInput(f"{len(q0)} initial states, more than the {MAX_SAMPLES} a batch "
                           "takes here", path=path)
    return q0, dq0


def batch_initial_states(args: Any, q0: FloatArray, dq0: FloatArray | None,
                         n: int) -> tuple[FloatArray, FloatArray | None, str]:
    """The batch's (q0, dq0) from the options, and one line saying where they came from."""
    if args.initial_states is not None:
        if args.samples is not None:
            raise InvalidInput("give --samples or --initial-states, not both")
        Q0, V0 = read_initial_states(args.initial_states, n)
        if V0 is None and dq0 is not None:
            V0 = np.broadcast_to(dq0, Q0.shape).copy()
        return Q0, V0, f"{len(Q0)} initial states from {args.initial_states}"
    try:
        B, seed = int(args.samples), int(args.seed)
        spread = float(args.q0_spread)
    except ValueError:
        raise InvalidInput("--samples and --seed must be integers, --q0-spread a number") from None
    if not 1 <= B <= MAX_SAMPLES:
        raise InvalidInput(f"--samples must be in [1, {MAX_SAMPLES}], got {B}")
    if not (spread >= 0 and np.isfinite(spread)):
        raise InvalidInput(f"--q0-spread must be >= 0 and finite, got {args.q0_spread}")
    rng = np.random.default_rng(seed)
    noise = (rng.uniform(-spread, spread, (B, n)) if args.spread_kind == "uniform"
             else rng.normal(0.0, spread, (B, n)))
    Q0 = q0[None, :] + noise
    kind = "uniform in ±" if args.spread_kind == "uniform" else "normal, sd "
    return Q0, dq0, f"{B} initial states: q0 + noise {kind}{spread:g} rad (seed {seed})"


def run_batch(args: Any, robot: Any, engine: Any, q0: FloatArray, dq0: FloatArray | None,
              settings: dict[str, Any], lines: list[str]) -> int:
    """Simulate the batch, print its summary, write ``-o`` / ``--plot``; the exit code."""
    from ..sim.batch_controllers import make_batch_controller
    from ..sim.batch_simulator import simulate_batch
    from ._options import Progress

    n = engine.n_dof
    if robot.floating_base:
        raise InvalidInput(f"--samples / --initial-states need a fixed base; {robot.name} has a "
                           "floating base (weld it with --fixed-base, or run one state at a "
                           "time)", joint="root_joint")
    for flag, value in (("--csv", args.csv), ("--html", args.html)):
        if value:
            raise InvalidInput(f"{flag} writes one run; with a batch write -o runs.npz and use "
                               "urdfdyn play runs.npz --html PAGE (overlays the runs)")
    Q0, V0, origin = batch_initial_states(args, q0, dq0, n)
    lines.append(origin)
    kind = args.controller.strip().lower().replace("_", "-")
    target = settings.pop("target")
    controller = make_batch_controller(kind, engine, q0=Q0, target=target, kp=settings.pop("kp"),
                                       kd=settings.pop("kd"), ramp=settings.pop("ramp"))
    progress = Progress(not args.quiet)
    try:
        batch = simulate_batch(engine, Q0, V0, controller=controller, progress=progress,
                               **settings)
    finally:
        progress.close()
    summary = batch.summary()
    lines.append(summary.to_text())
    if args.output:
        batch.save(args.output)
        lines.append(f"wrote {args.output}")
    if args.plot:
        from ..viz.batch_plots import plot_batch
        plot_batch(batch, args.plot)
        lines.append(f"wrote {args.plot}")
    print("\n".join(lines))
    return 1 if len(summary.diverged) else 0
