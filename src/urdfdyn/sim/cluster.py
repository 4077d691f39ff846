"""Batches split across a ``dask.distributed`` cluster, or run in-process in the same chunks.

:func:`map_batch` splits arrays of shape (B, ...) into chunks along axis 0, sends the engine
once to every worker (pickled as a recipe, :mod:`urdfdyn.engines.recipes`: the robot's URDF text
and load options, rebuilt there), calls ``function(engine, *chunk, **kwargs)`` on the workers and
returns the results in chunk order. Without a client it makes the same calls in this process:
with the same ``chunks`` the results are bit for bit those of the cluster (the rebuilt engine is
the same model running the same code on the same rows). A different split can move the last
bits where an engine picks its algorithm by batch size (the planar engines' forward dynamics
solve fewer than 32 states with LAPACK, more with their own Cholesky); Pinocchio's batched
calls and :func:`~urdfdyn.sim.simulator.simulate` per row never depend on it.

:func:`simulate_on` runs one :func:`~urdfdyn.sim.simulator.simulate` per initial state.

dask is imported only here, inside the functions that need it (``pip install urdfdyn[cluster]``).
"""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput

__all__ = ["map_batch", "chunk_bounds", "simulate_on", "simulate_rows", "worker_threads"]


def chunk_bounds(size: int, chunks: int | Sequence[int]) -> list[tuple[int, int]]:
    """``(start, stop)`` of each chunk of ``size`` rows.

    Args:
        size: rows B, >= 1.
        chunks: a number of chunks (sizes as even as possible, larger ones first, like
            ``numpy.array_split``; at most ``size``) or the size of every chunk (they sum to B).

    Raises:
        InvalidInput: no rows, a number of chunks < 1, or sizes that are not positive or do not
            sum to B.
    """
    if size < 1:
        raise InvalidInput("the batch is empty (0 rows); give arrays of shape (B, ...), B >= 1")
    if isinstance(chunks, (int, np.integer)):
        if chunks < 1:
            raise InvalidInput(f"chunks must be >= 1, got {chunks}")
        count = min(int(chunks), size)
        base, extra = divmod(size, count)
        sizes = [base + 1] * extra + [base] * (count - extra)
    else:
        sizes = [int(s) for s in chunks]
        if not sizes or min(sizes) < 1 or sum(sizes) != size:
            raise InvalidInput(f"chunk sizes {sizes} must be positive and sum to the batch size "
                               f"{size}")
    stops = np.cumsum(sizes).tolist()
    return list(zip([0] + stops[:-1], stops, strict=True))


def worker_threads(client: Any) -> int:
    """The number of worker threads of a ``dask.distributed`` client's cluster (>= 1)."""
    return max(1, sum(client.nthreads().values()))


def _split(arrays: Sequence[ArrayLike], keywords: Sequence[ArrayLike]
           ) -> tuple[list[np.ndarray], int]:
    if isinstance(arrays, np.ndarray) or not isinstance(arrays, (list, tuple)):
        raise InvalidInput("arrays must be a tuple or list of arrays of shape (B, ...), e.g. "
                           "(q, dq, tau)")
    if not arrays:
        raise InvalidInput("arrays is empty; give at least one array of shape (B, ...)")
    values = [np.asarray(a) for a in (*arrays, *keywords)]
    if any(v.ndim == 0 for v in values):
        raise InvalidInput("every array needs a batch axis: shape (B, ...), not a scalar")
    sizes = {len(v) for v in values}
    if len(sizes) != 1:
        raise InvalidInput(f"the arrays have different batch sizes {[len(v) for v in values]}; "
                           "give arrays with the same leading length B")
    return values, sizes.pop()


@dataclass(frozen=True)
class _Job:
    """What every chunk's call shares: the function, its whole keywords, the per-row names."""

    function: Callable[..., Any]
    kwargs: dict[str, Any]
    names: tuple[str, ...] = ()   # the last len(names) arrays of a chunk are these keywords

    def __call__(self, engine: Any, part: tuple[np.ndarray, ...]) -> Any:
        """One chunk's call (on a worker, or here)."""
        count = len(part) - len(self.names)
        rows = dict(zip(self.names, part[count:], strict=True))
        return self.function(engine, *part[:count], **self.kwargs, **rows)


def map_batch(client: Any, function: Callable[..., Any], engine: Any,
              arrays: Sequence[ArrayLike], *, chunks: int | Sequence[int] | None = None,
              combine: Callable[[list[Any]], Any] | None = None, timeout: float | None = None,
              per_row: Mapping[str, ArrayLike] | None = None,
              progress: Callable[[int, int], Any] | None = None, **kwargs: Any) -> Any:
    """Call ``function(engine, *chunk, **kwargs)`` on chunks of a batch, on a cluster or here.

    Args:
        client: a ``dask.distributed.Client``; an address such as ``"tcp://host:8786"`` (a
            client is opened there and closed again, also on error); or ``None``: in-process.
        function: ``(engine, *arrays, **kwargs) -> result``, picklable (a module-level function;
            dask sends lambdas and local functions by value). Each call gets the rows
            ``start:stop`` of every array.
        engine: any urdfdyn engine (or a picklable object): sent once to each worker.
        arrays: arrays of shape (B, ...), the same B.
        chunks: a number of chunks or every chunk's size (:func:`chunk_bounds`). Default: one
            chunk per worker thread of the cluster, one chunk in-process. Give the same value to
            both to compare results bit for bit.
        combine: called with the list of results (in chunk order), e.g. ``np.concatenate``;
            default: the list itself.
        timeout: seconds to wait for the cluster's results (``None``: no limit).
        per_row: keyword arguments with one row per batch entry (shape (B, ...): per-run gains,
            targets), split like ``arrays``: each call gets its chunk's rows.
        progress: optional ``(rows_done, rows_total)``, called as each chunk's result arrives
            (in chunk order).
        **kwargs: passed whole to every call of ``function``.

    Returns:
        The results in chunk order, or ``combine(results)``.

    Raises:
        InvalidInput: arrays without a common batch axis, bad ``chunks``, or ``client`` none of
            the above.
        EngineError: ``engine`` cannot be sent (naming the attribute that does not pickle).
        TimeoutError: the cluster did not finish within ``timeout``.
        Exception: whatever ``function`` raised on a worker, re-raised here.
    """
    job = _Job(function, dict(kwargs), tuple(per_row or {}))
    values, size = _split(arrays, list((per_row or {}).values()))
    finish = list if combine is None else combine
    report = progress if progress is not None else (lambda done, total: None)
    if client is None:
        results = []
        for a, b in chunk_bounds(size, 1 if chunks is None else chunks):
            # each chunk a fresh array, as a worker receives it
            results.append(job(engine, tuple(v[a:b].copy() for v in values)))
            report(b, size)
        return finish(results)
    from ..engines.recipes import check_sendable
    if isinstance(client, str):
        from distributed import Client

        check_sendable(engine)   # before connecting: a clear error, no cluster needed
        wait_for = {} if timeout is None else {"timeout": timeout}
        with Client(client, set_as_default=False, **wait_for) as opened:
            return finish(_on_cluster(opened, job, engine, values, chunks, timeout, report))
    if not (callable(getattr(client, "submit", None)) and callable(getattr(client, "scatter",
                                                                          None))):
        raise InvalidInput(f"client must be a dask.distributed.Client, an address such as "
                           f"'tcp://127.0.0.1:8786', or None (in-process), got "
                           f"{type(client).__name__}")
    check_sendable(engine)
    return finish(_on_cluster(client, job, engine, values, chunks, timeout, report))


def _on_cluster(client: Any, job: _Job, engine: Any, values: list[np.ndarray],
                chunks: int | Sequence[int] | None, timeout: float | None,
                report: Callable[[int, int], Any]) -> list[Any]:
    """The chunks' results from the cluster; every future is released, also on error."""
    size = len(values[0])
    bounds = chunk_bounds(size, worker_threads(client) if chunks is None else chunks)
    tag = uuid.uuid4().hex[:12]
    futures: list[Any] = []
    try:
        sent = client.scatter(engine, broadcast=True, hash=False)
        futures.append(sent)
        parts = client.scatter([tuple(v[a:b] for v in values) for a, b in bounds], hash=False)
        futures += parts
        tasks = [client.submit(job, sent, part, pure=False, key=f"urdfdyn-chunk-{i}-{tag}")
                 for i, part in enumerate(parts)]
        futures += tasks
        deadline = None if timeout is None else time.monotonic() + timeout
        results = []
        for task, (_, stop) in zip(tasks, bounds, strict=True):
            left = None if deadline is None else max(deadline - time.monotonic(), 0.0)
            results.append(task.result(timeout=left))
            report(stop, size)
        return results
    finally:
        client.cancel(futures)


# ---------------------------------------------------------------------------- simulation
def simulate_rows(engine: Any, q0: np.ndarray, dq0: np.ndarray, **kwargs: Any) -> list[Any]:
    """One :func:`~urdfdyn.sim.simulator.simulate` per row of ``q0`` (B, n) and ``dq0`` (B, n)."""
    from .simulator import simulate
    return [simulate(engine, q, dq, **kwargs) for q, dq in zip(q0, dq0, strict=True)]


def _flatten(results: list[list[Any]]) -> list[Any]:
    return [trajectory for chunk in results for trajectory in chunk]


def simulate_on(client: Any, engine: Any, q0: ArrayLike, dq0: ArrayLike | None = None,
                duration: float = 1.0, dt: float = 1e-3, *,
                chunks: int | Sequence[int] | None = None, timeout: float | None = None,
                progress: Callable[[int, int], Any] | None = None, **kwargs: Any) -> list[Any]:
    """Simulate B initial states on a cluster (or in-process): one trajectory per row.

    Args:
        client: as in :func:`map_batch` (a Client, an address, or ``None``).
        engine: the engine every run uses.
        q0: initial joint angles [rad], shape (B, n) (or Pinocchio configurations (B, nq)).
        dq0: initial velocities [rad/s], shape (B, n); default 0.
        duration: simulated time [s] of every run.
        dt: step [s].
        chunks: as in :func:`map_batch` (a number of chunks or their sizes).
        timeout: seconds to wait for the cluster (``None``: no limit).
        progress: optional ``(runs_done, runs_total)``, called as each chunk of runs arrives.
        **kwargs: passed to :func:`~urdfdyn.sim.simulator.simulate` (controller, integrator,
            torque_limits, ...; picklable, since they travel to the workers).

    Returns:
        The B :class:`~urdfdyn.sim.trajectory.Trajectory` objects, in row order (their energies
        computed on the workers).
    """
    Q0 = np.asarray(q0, float)
    if Q0.ndim != 2:
        raise InvalidInput(f"q0 must have shape (B, n) (one initial state per row), got "
                           f"{Q0.shape}")
    V0 = np.zeros((len(Q0), engine.n_dof)) if dq0 is None else np.asarray(dq0, float)
    return map_batch(client, simulate_rows, engine, (Q0, V0), chunks=chunks, combine=_flatten,
                     timeout=timeout, progress=progress, duration=duration, dt=dt, **kwargs)
