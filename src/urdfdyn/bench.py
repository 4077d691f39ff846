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
import math
import os
import platform
import sys
import time
import tracemalloc
from dataclasses import asdict, dataclass, field
from typing import Callable, Sequence

import numpy as np

__all__ = ["run_bench", "BenchResult", "Timing", "Fit", "Target", "Memory", "DEFAULT_DOFS",
           "default_dofs", "ENGINES", "SWEEP_ENGINES", "TEXTBOOK", "QUANTITIES"]

SCHEMA = "urdfdyn.bench/1"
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
_SHORT = {"mass_matrix": "M", "inverse_dynamics": "ID", "forward_dynamics": "FD"}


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
                "memory": [asdict(m) for m in self.memory]}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False)

    def to_text(self) -> str:
        from ._bench_format import to_text
        return to_text(self)

    def to_markdown(self) -> str:
        from ._bench_format import to_markdown
        return to_markdown(self)

    def plot(self, path: str | os.PathLike) -> None:
        """Write a log-log plot of per-state cost vs n (one line per engine and quantity)."""
        from ._bench_format import plot
        plot(self, path)


# ---------------------------------------------------------------------------- the engines
class _Arm:
    """The three engines of one n, and prepared random states."""

    def __init__(self, n: int, states: int, rng: np.random.Generator):
        import pinocchio as pin

        from .arm import PRESETS, PlanarArm
        from .engines import LagrangianDynamics, NewtonEulerDynamics, PinocchioDynamics
        from .robot import from_text

        name = f"planar_{n}dof"
        self.arm = PlanarArm.preset(name) if name in PRESETS else PlanarArm.uniform(n)
        self.robot = from_text(self.arm.to_urdf())
        self.wrapper = PinocchioDynamics(self.robot, gravity=self.arm.gravity)
        self.engines = {"lagrangian": LagrangianDynamics(self.arm),
                        "newton-euler": NewtonEulerDynamics(self.arm)}
        self.pin, self.model = pin, self.wrapper.model
        self.data = self.model.createData()
        self.q = rng.uniform(-math.pi, math.pi, (states, n))
        self.dq = rng.uniform(-2.0, 2.0, (states, n))
        self.ddq = rng.uniform(-5.0, 5.0, (states, n))
        self.tau = self.wrapper.inverse_dynamics(self.q, self.dq, self.ddq)
        # Pinocchio's own layout: (nq, B) / (nv, B) Fortran arrays and per-state rows
        self.Qp = np.asfortranarray(self.robot.q_from_angles(self.q).T)
        self.V, self.A = np.asfortranarray(self.dq.T), np.asfortranarray(self.ddq.T)
        self.T = np.asfortranarray(self.tau.T)
        self.out = np.empty((n, states), order="F")
        self.rows = [np.ascontiguousarray(x) for x in self.Qp.T]
        self._pools: dict[int, object] = {}

    def pool(self, threads: int):
        if threads not in self._pools:
            self._pools[threads] = self.pin.ModelPool(self.model, threads)
        return self._pools[threads]

    # Each case returns a zero-argument callable doing the work for the first ``k`` states.
    def textbook_inverse_dynamics(self, q, dq, ddq):
        """τ = M q̈ + C q̇ + g from the three matrices/vectors, shape (..., n)."""
        lag = self.engines["lagrangian"]
        M, C = lag.mass_matrix(q), lag.coriolis_matrix(q, dq)
        return (np.matmul(M, ddq[..., None]) + np.matmul(C, dq[..., None]))[..., 0] \
            + lag.gravity_vector(q)

    def hand(self, engine: str, quantity: str, k: int, single: bool) -> Callable:
        fn = (self.textbook_inverse_dynamics if engine == TEXTBOOK
              else getattr(self.engines[engine], quantity))
        args = {"mass_matrix": (self.q,), "inverse_dynamics": (self.q, self.dq, self.ddq),
                "forward_dynamics": (self.q, self.dq, self.tau)}[quantity]
        if single:
            rows = list(zip(*(a[:k] for a in args)))
            return lambda: [fn(*r) for r in rows]
        sliced = tuple(np.ascontiguousarray(a[:k]) for a in args)
        return lambda: fn(*sliced)

    def pin_loop(self, quantity: str, k: int) -> Callable:
        pin, model, data = self.pin, self.model, self.data
        qs = self.rows[:k]
        if quantity == "mass_matrix":
            return lambda: [pin.crba(model, data, x) for x in qs]
        other = self.A if quantity == "inverse_dynamics" else self.T
        rows = list(zip(qs, np.ascontiguousarray(self.V.T[:k]), np.ascontiguousarray(other.T[:k])))
        f = pin.rnea if quantity == "inverse_dynamics" else pin.aba
        return lambda: [f(model, data, x, v, a) for x, v, a in rows]

    def pin_parallel(self, quantity: str, k: int, threads: int = 1) -> Callable | None:
        if quantity == "mass_matrix":
            return None  # Pinocchio has no batch CRBA
        pin, pool = self.pin, self.pool(threads)
        Q, V = self.Qp[:, :k], self.V[:, :k]
        other = (self.A if quantity == "inverse_dynamics" else self.T)[:, :k]
        out = self.out[:, :k]
        f = pin.rneaInParallel if quantity == "inverse_dynamics" else pin.abaInParallel
        Q, V, other, out = (np.asfortranarray(x) for x in (Q, V, other, out))
        return lambda: f(threads, pool, Q, V, other, out)

    def wrapper_case(self, quantity: str, k: int) -> Callable:
        fn = getattr(self.wrapper, quantity)
        args = {"mass_matrix": (self.q[:k],),
                "inverse_dynamics": (self.q[:k], self.dq[:k], self.ddq[:k]),
                "forward_dynamics": (self.q[:k], self.dq[:k], self.tau[:k])}[quantity]
        return lambda: fn(*args)


# ---------------------------------------------------------------------------- timing
def _measure(cases: dict, repeats: int) -> dict:
    """Time every case ``repeats`` times, interleaved; returns name -> array of seconds.

    ``cases`` maps a key to ``(callable, states)``; each callable is called once to warm up.
    """
    for fn, _ in cases.values():
        fn()
    times = {key: [] for key in cases}
    for _ in range(repeats):
        for key, (fn, states) in cases.items():
            t0 = time.perf_counter()
            fn()
            times[key].append((time.perf_counter() - t0) / states)
    return {key: np.array(v) for key, v in times.items()}


def _timing(engine, quantity, mode, n, samples, states, path="") -> Timing:
    p25, med, p75 = np.percentile(samples, [25, 50, 75])
    return Timing(engine=engine, quantity=quantity, mode=mode, n=n, per_state_s=float(med),
                  p25_s=float(p25), p75_s=float(p75), min_s=float(samples.min()),
                  max_s=float(samples.max()), repeats=len(samples), states=states, path=path)


def _cases_for(arm: _Arm, batch: int, single_calls: int, threads: int = 1,
               textbook: bool = True) -> dict:
    cases = {}
    for quantity in QUANTITIES:
        for engine in ("lagrangian", "newton-euler"):
            cases[(engine, quantity, "batch", "")] = (arm.hand(engine, quantity, batch, False),
                                                     batch)
            cases[(engine, quantity, "single", "")] = (
                arm.hand(engine, quantity, single_calls, True), single_calls)
        if quantity == "inverse_dynamics" and textbook:
            for mode, k in (("batch", batch), ("single", single_calls)):
                cases[(TEXTBOOK, quantity, mode, "")] = (arm.hand(TEXTBOOK, quantity, k,
                                                                 mode == "single"), k)
        cases[("pinocchio", quantity, "batch", "loop")] = (arm.pin_loop(quantity, batch), batch)
        par = arm.pin_parallel(quantity, batch, threads)
        if par is not None:
            cases[("pinocchio", quantity, "batch", f"InParallel({threads})")] = (par, batch)
        cases[("pinocchio", quantity, "single", "call")] = (arm.pin_loop(quantity, single_calls),
                                                           single_calls)
    return cases


def _timings_from(measured: dict, n: int, cases: dict) -> list[Timing]:
    """One Timing per (engine, quantity, mode); Pinocchio's fastest path wins."""
    best: dict[tuple, Timing] = {}
    for key, samples in measured.items():
        engine, quantity, mode, path = key
        t = _timing(engine, quantity, mode, n, samples, cases[key][1], path)
        k = (engine, quantity, mode)
        if k not in best or t.per_state_s < best[k].per_state_s:
            best[k] = t
    return list(best.values())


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


# ---------------------------------------------------------------------------- targets
def _targets(batch: int, repeats: int, single_calls: int, rng) -> list[Target]:
    """The project's speed targets at planar_6dof, measured side by side in this process."""
    from .crosscheck import crosscheck

    arm = _Arm(6, batch, rng)
    cases = _cases_for(arm, batch, single_calls, textbook=False)
    cases[("pinocchio", "inverse_dynamics", "batch2", "InParallel(2)")] = (
        arm.pin_parallel("inverse_dynamics", batch, 2), batch)
    for quantity in QUANTITIES:
        cases[("pinocchio-wrapper", quantity, "batch", "")] = (arm.wrapper_case(quantity, batch),
                                                               batch)
    m = _measure(cases, repeats)
    t = {k: v for k, v in ((key, _timing(*key[:3], 6, s, cases[key][1], key[3]))
                           for key, s in m.items())}

    def best(engine, quantity, mode="batch"):
        return min((v for k, v in t.items() if k[:3] == (engine, quantity, mode)),
                   key=lambda x: x.per_state_s)

    def ratio(name, engine, quantity, ref_quantity, limit, mode="batch", note=""):
        e, r = best(engine, quantity, mode), best("pinocchio", ref_quantity, mode)
        return Target(name, e.per_state_s / r.per_state_s, limit,
                      f"{e.per_state_s * 1e6:.3g} µs vs {r.per_state_s * 1e6:.3g} µs "
                      f"(pinocchio {r.path}){note}")

    out = [ratio("newton-euler batched ID / pinocchio RNEA", "newton-euler", "inverse_dynamics",
                 "inverse_dynamics", 1.0),
           ratio("lagrangian batched ID / pinocchio RNEA", "lagrangian", "inverse_dynamics",
                 "inverse_dynamics", 3.0),
           ratio("lagrangian batched M / pinocchio CRBA", "lagrangian", "mass_matrix",
                 "mass_matrix", 2.0),
           ratio("newton-euler batched M / pinocchio CRBA", "newton-euler", "mass_matrix",
                 "mass_matrix", 2.0)]
    ne, two = best("newton-euler", "inverse_dynamics"), best("pinocchio", "inverse_dynamics",
                                                            "batch2")
    out.append(Target("newton-euler batched ID / pinocchio rneaInParallel(2 threads)",
                      ne.per_state_s / two.per_state_s, None,
                      f"{ne.per_state_s * 1e6:.3g} µs vs {two.per_state_s * 1e6:.3g} µs"))
    for engine in ("lagrangian", "newton-euler"):
        for q in QUANTITIES:
            out.append(ratio(f"{engine} single-state {_SHORT[q]} / pinocchio", engine, q, q,
                             None, mode="single"))
    for q in QUANTITIES:
        out.append(ratio(f"urdfdyn PinocchioDynamics wrapper batched {_SHORT[q]} / raw pinocchio",
                         "pinocchio-wrapper", q, q, None))
    walls = {}
    for name, engine in arm.engines.items():
        crosscheck(engine, arm.wrapper, samples=20, seed=1)  # warm-up
        w = []
        for _ in range(max(3, repeats // 2)):
            t0 = time.perf_counter()
            report = crosscheck(engine, arm.wrapper, samples=1000, seed=0)
            w.append(time.perf_counter() - t0)
        walls[name] = (float(np.median(w)), report.passed)
    total = sum(v[0] for v in walls.values())
    out.append(Target("crosscheck of both engines, 1000 states, wall [s]", total, 1.0,
                      ", ".join(f"{k} {v[0]:.3f} s ({'PASS' if v[1] else 'FAIL'})"
                                for k, v in walls.items())))
    return out


def _memory(n: int, states: int, rng) -> list[Memory]:
    """Peak traced memory of one batched call of each hand engine quantity (and C) at n."""
    arm = _Arm(n, states, rng)
    out = []
    calls = {"mass_matrix": lambda e: e.mass_matrix(arm.q),
             "coriolis_matrix": lambda e: e.coriolis_matrix(arm.q, arm.dq),
             "inverse_dynamics": lambda e: e.inverse_dynamics(arm.q, arm.dq, arm.ddq),
             "forward_dynamics": lambda e: e.forward_dynamics(arm.q, arm.dq, arm.tau)}
    was_tracing = tracemalloc.is_tracing()
    if not was_tracing:
        tracemalloc.start()
    try:
        for name, engine in arm.engines.items():
            for quantity, call in calls.items():
                tracemalloc.reset_peak()
                before = tracemalloc.get_traced_memory()[0]
                result = call(engine)
                peak = tracemalloc.get_traced_memory()[1] - before
                out.append(Memory(name, quantity, n, states, int(peak), int(result.nbytes)))
                del result
    finally:
        if not was_tracing:
            tracemalloc.stop()
    return out


# ---------------------------------------------------------------------------- the run
def machine_info() -> dict:
    """The machine and package versions the numbers were taken on."""
    import pinocchio as pin

    from ._version import __version__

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
    from .errors import InvalidInput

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
        arm = _Arm(n, states, rng)
        cases = _cases_for(arm, batch, single_calls, textbook=textbook)
        result.timings += _timings_from(_measure(cases, repeats), n, cases)
        step(f"n = {n}")
    result.fits = _fits(result.timings)
    if targets:
        result.targets = _targets(batch, max(repeats, 7), single_calls, rng)
        step("targets")
    if memory_dof is not None:
        result.memory = _memory(memory_dof, memory_states or batch, rng)
        step("memory")
    return result
