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

import json
import os
import platform
import sys
from dataclasses import asdict, dataclass, field
from typing import Callable, Sequence

import numpy as np

__all__ = ["run_bench", "BenchResult", "Timing", "Fit", "Target", "Memory", "DEFAULT_DOFS",
           "default_dofs", "ENGINES", "SWEEP_ENGINES", "TEXTBOOK", "QUANTITIES"]

SCHEMA = "urdfdyn.bench/1"
MEMORY_BOUND_BYTES = 64 << 20
"""The stated bound on peak memory above a batched call's output (temporaries are processed in
blocks of O(block · n²) bytes, independent of the batch size)."""
ENGINES = ("lagrangian", "newton-euler", "pinocchio")
TEXTBOOK = "lagrangian-textbook"
"""The textbook Lagrangian inverse dynamics ``M(q) q̈ + C(q, q̇) q̇ + g(q)`` with the full
Christoffel C (urdfdyn's ``coriolis_matrix``, O(n³)), timed for inverse dynamics only: the
article's way, next to urdfdyn's Jacobian-factored Lagrangian (O(n²))."""
SWEEP_ENGINES = ("lagrangian", TEXTBOOK, "newton-euler", "pinocchio")
QUANTITIES = ("mass_matrix", "inverse_dynamics", "forward_dynamics")
MODES = ("batch", "single")
DEFAULT_DOFS = (2, 3, 4, 6, 8, 12, 16, 24)
_LONG_DOFS = (32, 40, 50, 64, 80, 100)


def default_dofs(max_dof: int = 24) -> tuple[int, ...]:
    """The default sweep up to ``max_dof``: 2, 3, 4, 6, 8, 12, 16, 24, 32, 40, 50, … ≤ max_dof,
    always ending at ``max_dof``."""
    dofs = [n for n in DEFAULT_DOFS + _LONG_DOFS if n <= max_dof]
    if not dofs or dofs[-1] != max_dof:
        dofs.append(max_dof)
    return tuple(dofs)


# ---------------------------------------------------------------------------- result objects
@dataclass
class Timing:
    """Per-state time of one engine, quantity and mode at one n [s].

    ``mode`` is ``"batch"`` (one call on ``batch`` states, divided by ``batch``) or ``"single"``
    (one call per state, ``calls`` of them, divided by ``calls``). ``path`` names the code path
    timed (for Pinocchio: which of its batch/loop paths was fastest).
    """

    engine: str
    quantity: str
    mode: str
    n: int
    per_state_s: float
    p25_s: float
    p75_s: float
    min_s: float
    max_s: float
    repeats: int
    states: int
    path: str = ""

    @property
    def spread(self) -> float:
        """Half the interquartile range relative to the median."""
        return 0.5 * (self.p75_s - self.p25_s) / self.per_state_s if self.per_state_s else 0.0


@dataclass
class Fit:
    """Log-log slope of per-state time vs n: time ∝ n^exponent over ``n_min`` … ``n_max``.

    ``span`` is ``"all"`` (every n of the sweep) or ``"large"`` (the larger half of the n, at
    least 3 points: closer to the asymptotic exponent, less call overhead in it).
    """

    engine: str
    quantity: str
    mode: str
    exponent: float
    n_min: int
    n_max: int
    span: str = "all"


@dataclass
class Target:
    """A speed target: ``ratio`` (engine / reference, or seconds for wall-clock targets) and
    whether it meets ``limit`` (``None``: reported only)."""

    name: str
    ratio: float
    limit: float | None
    detail: str

    @property
    def met(self) -> bool | None:
        return None if self.limit is None else bool(self.ratio <= self.limit)


@dataclass
class Memory:
    """Peak memory traced (tracemalloc) during one batched call [bytes], and its output's size."""

    engine: str
    quantity: str
    n: int
    states: int
    peak_bytes: int
    output_bytes: int

    @property
    def within_bound(self) -> bool:
        """``peak − output <= MEMORY_BOUND_BYTES``."""
        return self.peak_bytes - self.output_bytes <= MEMORY_BOUND_BYTES


@dataclass
class BenchResult:
    """Everything one benchmark run measured; see :func:`run_bench`."""

    machine: dict
    config: dict
    timings: list[Timing] = field(default_factory=list)
    fits: list[Fit] = field(default_factory=list)
    targets: list[Target] = field(default_factory=list)
    memory: list[Memory] = field(default_factory=list)

    def timing(self, engine: str, quantity: str, mode: str, n: int) -> Timing | None:
        return next((t for t in self.timings if (t.engine, t.quantity, t.mode, t.n)
                     == (engine, quantity, mode, n)), None)

    def to_dict(self) -> dict:
        """Plain data with stable keys (``schema`` names the layout)."""
        return {"schema": SCHEMA, "machine": self.machine, "config": self.config,
                "timings": [asdict(t) for t in self.timings],
                "fits": [asdict(f) for f in self.fits],
                "targets": [{**asdict(t), "met": t.met} for t in self.targets],
                "memory": [{**asdict(m), "within_bound": m.within_bound} for m in self.memory],
                "memory_bound_bytes": MEMORY_BOUND_BYTES}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False)

    def to_text(self) -> str:
        from .format import to_text
        return to_text(self)

    def to_markdown(self) -> str:
        from .format import to_markdown
        return to_markdown(self)

    def plot(self, path: str | os.PathLike) -> None:
        """Write a log-log plot of per-state cost vs n (one line per engine and quantity)."""
        from .format import plot
        plot(self, path)


def _fits(timings: list[Timing]) -> list[Fit]:
    """Least-squares slope of log(time) vs log(n) per engine, quantity and mode, over all n
    and over the larger half of them."""
    dofs = sorted({t.n for t in timings})
    large = [n for n in dofs if n >= dofs[len(dofs) // 2]]
    spans = [("all", dofs)] + ([("large", large)] if 3 <= len(large) < len(dofs) else [])
    fits = []
    for engine in SWEEP_ENGINES:
        for quantity in QUANTITIES:
            for mode in MODES:
                for span, ns in spans:
                    pts = sorted((t.n, t.per_state_s) for t in timings
                                 if (t.engine, t.quantity, t.mode) == (engine, quantity, mode)
                                 and t.n in ns)
                    if len(pts) < 2:
                        continue
                    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
                    fits.append(Fit(engine, quantity, mode, float(np.polyfit(x, y, 1)[0]),
                                    pts[0][0], pts[-1][0], span))
    return fits


# ---------------------------------------------------------------------------- the run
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
              single_calls: int = 200, targets: bool = True, memory_dof: int | None = 24,
              memory_states: int | None = None, textbook: bool = True, seed: int = 0,
              progress: Callable[[str], None] | None = None) -> BenchResult:
    """Run the sweep (and the targets and memory measurements).

    Args:
        dofs: the arm sizes n (each >= 1); presets planar_2dof … planar_6dof, uniform rods beyond.
        batch: states per batched call.
        repeats: timed repetitions per case (after one warm-up call); the median is reported.
        single_calls: single-state calls per timed repetition.
        targets: also measure the speed targets at planar_6dof.
        memory_dof: n for the peak-memory measurement (``None`` skips it).
        memory_states: states for the memory measurement (default ``batch``).
        textbook: also time the textbook Lagrangian inverse dynamics (:data:`TEXTBOOK`).
        seed: seed of the random states.
        progress: called with a label after each step (``len(dofs) + targets + memory`` steps).

    Returns:
        A :class:`BenchResult`.

    Raises:
        InvalidInput: a non-positive size or count.
    """
    from . import cases as _cases
    from ..errors import InvalidInput

    dofs = tuple(int(n) for n in dofs)
    for label, value in (("batch", batch), ("repeats", repeats), ("single_calls", single_calls),
                         *(("n", n) for n in dofs)):
        if value < 1:
            raise InvalidInput(f"{label} must be >= 1, got {value}")
    if not dofs:
        raise InvalidInput("give at least one n to benchmark")
    rng = np.random.default_rng(seed)
    states = max(batch, single_calls)
    result = BenchResult(machine=machine_info(), config={
        "dofs": list(dofs), "batch": batch, "repeats": repeats, "single_calls": single_calls,
        "seed": seed, "threads": 1, "textbook": textbook, "memory_dof": memory_dof,
        "memory_states": memory_states or batch, "timer": "time.perf_counter"})
    step = progress or (lambda label: None)
    for n in dofs:
        arm = _cases.Arm(n, states, rng)
        cases = _cases.cases_for(arm, batch, single_calls, textbook=textbook)
        result.timings += _cases.timings_from(_cases.measure(cases, repeats), n, cases)
        step(f"n = {n}")
    result.fits = _fits(result.timings)
    if targets:
        result.targets = _cases.targets(batch, max(repeats, 7), single_calls, rng)
        step("targets")
    if memory_dof is not None:
        result.memory = _cases.memory(memory_dof, memory_states or batch, rng)
        step("memory")
    return result
