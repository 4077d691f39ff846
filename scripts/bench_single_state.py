"""One-state calls of urdfdyn's engines against the raw ``pin`` call, side by side in one process.

Targets (issue 12, point 3), one state of shape (n,) as float64 ndarrays:
  PinocchioDynamics g, τ, M, FD at planar_6dof and UR5   <= 1.5 x the raw pin call;
  Lagrangian and Newton–Euler g, τ, M, FD at planar_6dof <= 3 x the raw pin call;
  the tree engine is timed for information.
The raw call is ``pin.computeGeneralizedGravity`` / ``rnea`` / ``crba`` / ``aba`` on a
preallocated Data of a model whose joints are all revolute, with joint angles as Pinocchio's q
(planar_6dof's URDF has continuous joints: the raw call runs on its revolute twin; the same call
on the URDF's own model with prepared (cos, sin) configurations is shown too, as "raw (cos, sin)").

Method: every case is a loop of ``--calls`` calls on the same state, timed right next to the
same loop of the raw call (the pair's order alternating), round after round (``--rounds``), so
that the load of other processes hits both sides of a ratio alike; a case's ratio is the median
over rounds of (its time / the raw call's time in the same pair); the tree engine, about a
thousand times slower, runs ``--calls`` / 100 calls per loop. ``--first-call`` also measures, in
fresh child processes, the time of the first single-state calls of each hand engine (numba's
import and compilation, without and with numba's cache).

Usage: python scripts/bench_single_state.py [--rounds 101] [--calls 500] [--first-call]
       [--markdown FILE]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))
QUANTITIES = ("g", "tau", "M", "FD")
LIMITS = {"pinocchio": 1.5, "lagrangian": 3.0, "newton-euler": 3.0, "tree": None}


def _cases(robot_name: str, rng) -> tuple[dict, list[str]]:
    """``{(engine, quantity): zero-argument callable}`` for one robot; the engines in order."""
    import numpy as np
    import pinocchio as pin

    import urdfdyn as ud
    from urdfdyn.engines._pinocchio_twin import twin_model

    if robot_name == "planar_6dof":
        ref = ud.PinocchioDynamics.from_urdf(os.path.join(ROOT, "urdf", "planar_6dof.urdf"))
        arm = ud.PlanarArm.preset("planar_6dof")
        hand = {"lagrangian": ud.LagrangianDynamics(arm), "newton-euler":
                ud.NewtonEulerDynamics(arm),
                "tree": ud.TreeDynamics(os.path.join(ROOT, "urdf", "planar_6dof.urdf"))}
    else:
        ref = ud.PinocchioDynamics(ud.load(robot_name))
        hand = {}
    n = ref.n_dof
    q, dq, x = (np.ascontiguousarray(rng.uniform(-1, 1, n)) for _ in range(3))
    revolute = twin_model(ref.model)
    data = revolute.createData()
    own, own_data, Q = ref.model, ref.model.createData(), ref.robot.q_from_angles(q)
    raw = {"g": lambda: pin.computeGeneralizedGravity(revolute, data, q),
           "tau": lambda: pin.rnea(revolute, data, q, dq, x),
           "M": lambda: pin.crba(revolute, data, q),
           "FD": lambda: pin.aba(revolute, data, q, dq, x)}
    cases = {("raw", k): fn for k, fn in raw.items()}
    if own.nq != own.nv:
        cases.update({("raw (cos, sin)", "g"): lambda: pin.computeGeneralizedGravity(own, own_data,
                                                                                     Q),
                      ("raw (cos, sin)", "tau"): lambda: pin.rnea(own, own_data, Q, dq, x),
                      ("raw (cos, sin)", "M"): lambda: pin.crba(own, own_data, Q),
                      ("raw (cos, sin)", "FD"): lambda: pin.aba(own, own_data, Q, dq, x)})
    engines = {"pinocchio": ref, **hand}
    for name, e in engines.items():
        e.forward_dynamics(q, dq, x)   # the first single-state call (compiles jitted kernels)
        cases.update({(name, "g"): lambda e=e: e.gravity_vector(q),
                      (name, "tau"): lambda e=e: e.inverse_dynamics(q, dq, x),
                      (name, "M"): lambda e=e: e.mass_matrix(q),
                      (name, "FD"): lambda e=e: e.forward_dynamics(q, dq, x)})
    order = [e for e in ("raw (cos, sin)", *engines) if any(k[0] == e for k in cases)]
    return cases, order


def _loop(fn, calls: int) -> float:
    start = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - start) / calls


def measure(robot_name: str, rounds: int, calls: int, seed: int = 0) -> dict:
    """Per case: median time per call [s] and median ratio to the raw call, over the rounds.

    Each round times every case right next to the raw call it is compared with (a pair of
    loops, their order alternating from round to round), so that a burst of load from other
    processes rarely hits one side of a ratio only.
    """
    import numpy as np

    cases, order = _cases(robot_name, np.random.default_rng(seed))
    keys = [k for k in cases if k[0] != "raw"]
    times: dict = {k: [] for k in cases}
    ratios: dict = {k: [] for k in keys}
    for r in range(rounds):
        for k in (keys if r % 2 == 0 else keys[::-1]):
            # the tree engine (numpy over a general tree) is ~1000 x slower: fewer calls
            pair = [("raw", k[1]), k] if r % 2 == 0 else [k, ("raw", k[1])]
            measured = {key: _loop(cases[key], max(calls // 100, 5) if key[0] == "tree"
                                   else calls) for key in pair}
            for key, t in measured.items():
                times[key].append(t)
            ratios[k].append(measured[k] / measured[("raw", k[1])])
    out: dict = {"order": order, "cases": {}}
    for k in cases:
        out["cases"][k] = {"time": statistics.median(times[k]),
                           "ratio": 1.0 if k[0] == "raw" else statistics.median(ratios[k])}
    return out


_FIRST_CALL = """
import sys, time
t0 = time.perf_counter()
import numpy as np, urdfdyn as ud
arm = ud.PlanarArm.preset("planar_6dof")
e = ud.{cls}(arm)
q = np.zeros(6)
t1 = time.perf_counter()
e.gravity_vector(q); e.inverse_dynamics(q, q, q); e.mass_matrix(q); e.forward_dynamics(q, q, q)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def first_calls() -> dict:
    """Seconds of the first four single-state calls of each hand engine in a fresh process."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"), NUMBA_CACHE_DIR=cache)
        for cls in ("LagrangianDynamics", "NewtonEulerDynamics"):
            for label in ("cold (empty numba cache)", "warm (numba cache filled)"):
                run = subprocess.run([sys.executable, "-c", _FIRST_CALL.format(cls=cls)],
                                     env=env, capture_output=True, text=True, check=True)
                setup, first = (float(x) for x in run.stdout.split())
                out[(cls, label)] = (setup, first)
    return out


def table(robot_name: str, result: dict) -> list[str]:
    lines = [f"**{robot_name}**: ratio to the raw pin call (median over rounds; µs per call)",
             "", "| engine | " + " | ".join(QUANTITIES) + " | limit | status |",
             "|---|" + "---|" * (len(QUANTITIES) + 2)]
    cases = result["cases"]
    raw = "| raw pin (revolute) | " + " | ".join(
        f"1 ({cases[('raw', k)]['time'] * 1e6:.2f} µs)" for k in QUANTITIES) + " | – | – |"
    lines.append(raw)
    for engine in result["order"]:
        cells = []
        limit = LIMITS.get(engine)
        met = True
        for k in QUANTITIES:
            c = cases[(engine, k)]
            cells.append(f"{c['ratio']:.2f} ({c['time'] * 1e6:.2f} µs)")
            met &= limit is None or c["ratio"] <= limit
        status = "–" if limit is None else ("met" if met else "NOT met")
        lines.append(f"| {engine} | " + " | ".join(cells) +
                     f" | {'–' if limit is None else f'≤ {limit:g}'} | {status} |")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=101)
    parser.add_argument("--calls", type=int, default=500)
    parser.add_argument("--robots", nargs="+", default=["planar_6dof", "ur5"])
    parser.add_argument("--first-call", action="store_true")
    parser.add_argument("--markdown", metavar="FILE", help="also write the tables to FILE")
    args = parser.parse_args()
    lines: list[str] = []
    ok = True
    for robot_name in args.robots:
        result = measure(robot_name, args.rounds, args.calls)
        lines += table(robot_name, result) + [""]
        for (engine, _), c in result["cases"].items():
            limit = LIMITS.get(engine)
            ok &= limit is None or c["ratio"] <= limit
    if args.first_call:
        lines += ["**First single-state calls** (g, τ, M, FD once each) in a fresh process [s]",
                  "", "| engine | numba cache | import + build | first four calls |",
                  "|---|---|---|---|"]
        for (cls, label), (setup, first) in first_calls().items():
            lines.append(f"| {cls} | {label} | {setup:.2f} | {first:.2f} |")
        lines.append("")
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(text)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
