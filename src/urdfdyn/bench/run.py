"""Benchmarks: the cost of Lagrangian vs recursive Newton–Euler vs Pinocchio as the DOF grows.

:func:`run_bench` times, for planar arms of n = 2 … N links and each engine, the mass matrix,
inverse dynamics and forward dynamics, for one state per call and per state in a batch. Every
case of one n is timed interleaved with the others (engine after engine, repeat after repeat),
so the ratios compare numbers taken under the same machine load; each figure is the median of
the repeats after a warm-up call, with the spread (quartiles, extremes). Pinocchio is timed on
its fastest single-threaded path from Python (raw ``pin`` calls on prepared (cos, sin)
configurations: ``rneaInParallel``/``abaInParallel`` with one thread, or a loop of single calls,
whichever is faster; CRBA has no batch function, so a loop).

The result (:class:`BenchResult`) carries the timings, the fitted log-log growth exponents, the
speed targets of the project (ratios measured side by side at planar_6dof) and peak memory of
large batched calls; it renders as text, Markdown, JSON and a matplotlib plot. Nothing here
prints; the CLI (``urdfdyn bench``) does. Absolute times depend on the machine; read the ratios.
"""

from __future__ import annotations

import os
import platform
import sys
from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np

from ..errors import InvalidInput
from . import cases as _cases
from .results import BenchResult, fits_of
from .spec import DEFAULT_DOFS, batch_for

__all__ = ["run_bench", "machine_info"]


def machine_info() -> dict:
    """The machine and package versions the numbers were taken on."""
    import pinocchio as pin

    from .._version import __version__

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f
                        if line.startswith("model name")), cpu)
    except OSError:
        pass
    info = {"cpu": cpu, "machine": platform.machine(), "cores": os.cpu_count(),
            "platform": platform.platform(), "python": sys.version.split()[0],
            "numpy": np.__version__, "pinocchio": pin.__version__, "urdfdyn": __version__,
            "env": {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE",
                                               "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")
                    if k in os.environ}}
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        info["blas"] = f"{blas.get('name')} {blas.get('version')}"
    except Exception:  # older numpy: no dict mode
        pass
    try:
        from threadpoolctl import threadpool_info
        info["blas_runtime"] = [{k: d.get(k) for k in ("internal_api", "version",
                                                       "architecture", "num_threads")}
                                for d in threadpool_info()]
    except ImportError:
        pass
    return info


def run_bench(dofs: Sequence[int] = DEFAULT_DOFS, *, batch: int = 10_000, repeats: int = 5,
              single_calls: int = 200, targets: bool = True,
              memory_dof: int | Literal["largest"] | None = "largest",
              memory_states: int | None = None, textbook: bool = True, seed: int = 0,
              progress: Callable[[str], None] | None = None) -> BenchResult:
    """Run the sweep (and the targets and memory measurements).

    Args:
        dofs: the arm sizes n (each >= 1); presets planar_2dof … planar_6dof, uniform rods beyond.
        batch: states per batched call up to n = 16; beyond, ``batch·(16/n)²``
            (:func:`~urdfdyn.bench.spec.batch_for`).
        repeats: timed repetitions per case (after one warm-up call); the median is reported.
        single_calls: single-state calls per timed repetition.
        targets: also measure the speed targets at planar_6dof.
        memory_dof: n for the peak-memory measurement: ``"largest"`` (the default) is the
            largest n of the sweep; ``None`` skips it.
        memory_states: states for the memory measurement (default the batch at that n).
        textbook: also time the textbook Lagrangian inverse dynamics (:data:`TEXTBOOK`).
        seed: seed of the random states.
        progress: called with a label after each step (``len(dofs) + targets + memory`` steps).

    Returns:
        A :class:`BenchResult`.

    Raises:
        InvalidInput: a non-positive size or count.
    """
    dofs = tuple(int(n) for n in dofs)
    for label, value in (("batch", batch), ("repeats", repeats), ("single_calls", single_calls),
                         *(("n", n) for n in dofs)):
        if value < 1:
            raise InvalidInput(f"{label} must be >= 1, got {value}")
    if not dofs:
        raise InvalidInput("give at least one n to benchmark")
    if memory_dof == "largest":
        memory_dof = max(dofs)
    if memory_dof is not None:
        memory_states = memory_states or batch_for(memory_dof, batch)
    rng = np.random.default_rng(seed)
    result = BenchResult(machine=machine_info(), config={
        "dofs": list(dofs), "batch": batch, "repeats": repeats, "single_calls": single_calls,
        "seed": seed, "threads": 1, "textbook": textbook, "memory_dof": memory_dof,
        "memory_states": memory_states, "timer": "time.perf_counter",
        "batches": {str(n): batch_for(n, batch) for n in dofs}})
    step = progress or (lambda label: None)
    for n in dofs:
        k = batch_for(n, batch)
        arm = _cases.Arm(n, max(k, single_calls), rng)
        cases = _cases.cases_for(arm, k, single_calls, textbook=textbook)
        result.timings += _cases.timings_from(_cases.measure(cases, repeats), n, cases)
        step(f"n = {n}")
    result.fits = fits_of(result.timings)
    if targets:
        result.targets = _cases.targets(batch, max(repeats, 7), single_calls, rng)
        step("targets")
    if memory_dof is not None:
        result.memory = _cases.memory(memory_dof, memory_states or batch, rng)
        step("memory")
    return result
