"""Measurement internals of :func:`urdfdyn.bench.run_bench`: the timed cases, the targets, memory.

Each case is a zero-argument callable doing one unit of work (a batched call, or a loop of
single-state calls) on prepared states; :func:`measure` times them interleaved.
"""

from __future__ import annotations

import math
import time
import tracemalloc
from typing import Callable

import numpy as np

from .results import Memory, Target, Timing
from .spec import QUANTITIES, TEXTBOOK

__all__ = ["Arm", "measure", "cases_for", "timings_from", "targets", "memory"]

_SHORT = {"mass_matrix": "M", "inverse_dynamics": "ID", "forward_dynamics": "FD"}

# ---------------------------------------------------------------------------- the engines
class Arm:
    """The three engines of one n, and prepared random states."""

    def __init__(self, n: int, states: int, rng: np.random.Generator):
        import pinocchio as pin

        from ..engines.pinocchio import PinocchioDynamics
        from ..engines.registry import build_engine
        from ..model.arm import PRESETS, PlanarArm
        from ..model.robot import from_text
        from .spec import HAND_ENGINES

        name = f"planar_{n}dof"
        self.arm = PlanarArm.preset(name) if name in PRESETS else PlanarArm.uniform(n)
        self.robot = from_text(self.arm.to_urdf(), geometry=False)
        # every engine through the registry, as `check` and `simulate` build them
        wrapper = build_engine("pinocchio", self.robot, gravity=self.arm.gravity)
        if not isinstance(wrapper, PinocchioDynamics):   # the registry's "pinocchio" entry
            raise TypeError(f"the registry's pinocchio engine is {type(wrapper).__name__}")
        self.wrapper = wrapper
        self.engines = {engine: build_engine(engine, self.robot) for engine in HAND_ENGINES}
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
        """The Pinocchio ``ModelPool`` for ``threads`` threads (built once, then reused)."""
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
        """Case: a hand engine's (or the textbook's) ``quantity`` on the first ``k`` states.

        Batched in one call, or one call per state when ``single``.
        """
        fn = (self.textbook_inverse_dynamics if engine == TEXTBOOK
              else getattr(self.engines[engine], quantity))
        args = {"mass_matrix": (self.q,), "inverse_dynamics": (self.q, self.dq, self.ddq),
                "forward_dynamics": (self.q, self.dq, self.tau)}[quantity]
        if single:
            rows = list(zip(*(a[:k] for a in args), strict=True))
            return lambda: [fn(*r) for r in rows]
        sliced = tuple(np.ascontiguousarray(a[:k]) for a in args)
        return lambda: fn(*sliced)

    def pin_loop(self, quantity: str, k: int) -> Callable:
        """Case: one raw Pinocchio call (CRBA, RNEA or ABA) per state, over the first ``k``."""
        pin, model, data = self.pin, self.model, self.data
        qs = self.rows[:k]
        if quantity == "mass_matrix":
            return lambda: [pin.crba(model, data, x) for x in qs]
        other = self.A if quantity == "inverse_dynamics" else self.T
        rows = list(zip(qs, np.ascontiguousarray(self.V.T[:k]), np.ascontiguousarray(other.T[:k]),
                        strict=True))
        f = pin.rnea if quantity == "inverse_dynamics" else pin.aba
        return lambda: [f(model, data, x, v, a) for x, v, a in rows]

    def pin_parallel(self, quantity: str, k: int, threads: int = 1) -> Callable | None:
        """Case: Pinocchio's ``rnea/abaInParallel`` on the first ``k`` states.

        ``None`` for the mass matrix (Pinocchio has no batched CRBA).
        """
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
        """Case: urdfdyn's PinocchioDynamics wrapper, batched, on the first ``k`` states."""
        fn = getattr(self.wrapper, quantity)
        args = {"mass_matrix": (self.q[:k],),
                "inverse_dynamics": (self.q[:k], self.dq[:k], self.ddq[:k]),
                "forward_dynamics": (self.q[:k], self.dq[:k], self.tau[:k])}[quantity]
        return lambda: fn(*args)


# ---------------------------------------------------------------------------- timing
def measure(cases: dict, repeats: int) -> dict:
    """Time every case ``repeats`` times, interleaved; returns name -> array of seconds.

    ``cases`` maps a key to ``(callable, states)``; each callable is called once to warm up.
    """
    for fn, _ in cases.values():
        fn()
    times: dict[object, list[float]] = {key: [] for key in cases}
    for _ in range(repeats):
        for key, (fn, states) in cases.items():
            t0 = time.perf_counter()
            fn()
            times[key].append((time.perf_counter() - t0) / states)
    return {key: np.array(v) for key, v in times.items()}


def timing(engine, quantity, mode, n, samples, states, path="") -> Timing:
    p25, med, p75 = np.percentile(samples, [25, 50, 75])
    return Timing(engine=engine, quantity=quantity, mode=mode, n=n, per_state_s=float(med),
                  p25_s=float(p25), p75_s=float(p75), min_s=float(samples.min()),
                  max_s=float(samples.max()), repeats=len(samples), states=states, path=path)


def cases_for(arm: Arm, batch: int, single_calls: int, threads: int = 1,
               textbook: bool = True) -> dict:
    """The timed cases of one arm: ``{(engine, quantity, mode, path): (callable, states)}``.

    Hand engines batched and single-state, the textbook ID (when ``textbook``), and Pinocchio's
    loop, ``InParallel(threads)`` and single calls.
    """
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


def timings_from(measured: dict, n: int, cases: dict) -> list[Timing]:
    """One Timing per (engine, quantity, mode); Pinocchio's fastest path wins."""
    best: dict[tuple, Timing] = {}
    for key, samples in measured.items():
        engine, quantity, mode, path = key
        t = timing(engine, quantity, mode, n, samples, cases[key][1], path)
        k = (engine, quantity, mode)
        if k not in best or t.per_state_s < best[k].per_state_s:
            best[k] = t
    return list(best.values())


# ---------------------------------------------------------------------------- targets
def targets(batch: int, repeats: int, single_calls: int, rng) -> list[Target]:
    """The project's speed targets at planar_6dof, measured side by side in this process."""
    from ..check.crosscheck import crosscheck

    arm = Arm(6, batch, rng)
    cases = cases_for(arm, batch, single_calls, textbook=False)
    cases[("pinocchio", "inverse_dynamics", "batch2", "InParallel(2)")] = (
        arm.pin_parallel("inverse_dynamics", batch, 2), batch)
    for quantity in QUANTITIES:
        cases[("pinocchio-wrapper", quantity, "batch", "")] = (arm.wrapper_case(quantity, batch),
                                                               batch)
    m = measure(cases, repeats)
    t = {k: v for k, v in ((key, timing(key[0], key[1], key[2], 6, s, cases[key][1], key[3]))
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
    for name, hand_engine in arm.engines.items():
        crosscheck(hand_engine, arm.wrapper, samples=20, seed=1)  # warm-up
        w = []
        for _ in range(max(3, repeats // 2)):
            t0 = time.perf_counter()
            report = crosscheck(hand_engine, arm.wrapper, samples=1000, seed=0)
            w.append(time.perf_counter() - t0)
        walls[name] = (float(np.median(w)), report.passed)
    total = sum(v[0] for v in walls.values())
    out.append(Target("crosscheck of both engines, 1000 states, wall [s]", total, 1.0,
                      ", ".join(f"{k} {v[0]:.3f} s ({'PASS' if v[1] else 'FAIL'})"
                                for k, v in walls.items())))
    return out


def memory(n: int, states: int, rng) -> list[Memory]:
    """Peak traced memory of one batched call of each quantity (and C) at n.

    The hand engines and urdfdyn's PinocchioDynamics (whose C++ work arrays tracemalloc does
    not see; they are O(n²) per call).
    """
    arm = Arm(n, states, rng)
    engines = {**arm.engines, "pinocchio": arm.wrapper}
    out = []
    calls = {"mass_matrix": lambda e: e.mass_matrix(arm.q),
             "coriolis_matrix": lambda e: e.coriolis_matrix(arm.q, arm.dq),
             "inverse_dynamics": lambda e: e.inverse_dynamics(arm.q, arm.dq, arm.ddq),
             "forward_dynamics": lambda e: e.forward_dynamics(arm.q, arm.dq, arm.tau)}
    was_tracing = tracemalloc.is_tracing()
    if not was_tracing:
        tracemalloc.start()
    try:
        for name, engine in engines.items():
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
