"""Benchmark of the simulator's hot path against bare ``pin.aba`` calls, in one process.

Targets (issue 3, kept by issue 9): Pinocchio engine, planar_6dof, no controller, 10,000 steps:
  semi-implicit Euler total time <= 2.5 x (10,000 bare pin.aba calls),
  RK4 total time                 <= 2.5 x (40,000 bare pin.aba calls).
Each figure is the best of ``--repeat`` runs, bare calls and simulate interleaved. ``simulate()``
computes energies lazily (on first access of ``traj.energy``); the time with that access is printed
as well, for information.

``--baseline SRC`` measures another source tree (e.g. an export of the previous commit) side by
side: the two trees run in alternating child processes, ``--rounds`` times each, and the best ratio
of each is reported.

Usage: python scripts/bench_simulate.py [--steps 10000] [--repeat 5] [--baseline DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = (("semi_implicit_euler", 1), ("rk4", 4))


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def measure(steps: int, repeat: int) -> dict:
    """Times [s] of the bare calls, simulate, and simulate with energies, per integrator."""
    import numpy as np
    import pinocchio as pin

    import urdfdyn as ud

    ref = ud.PinocchioDynamics.from_urdf(os.path.join(ROOT, "urdf", "planar_6dof.urdf"))
    model, data = ref.model, ref.data
    rng = np.random.default_rng(0)
    q = ref.robot.q_from_angles(rng.uniform(-1, 1, ref.n_dof))
    v, tau = rng.uniform(-1, 1, ref.n_dof), np.zeros(ref.n_dof)

    def bare(calls):
        def run():
            for _ in range(calls):
                pin.aba(model, data, q, v, tau)
        return run

    q0, dq0 = rng.uniform(-1, 1, ref.n_dof), np.zeros(ref.n_dof)
    duration = steps * 1e-3
    out = {}
    for integ, per_step in CASES:
        # interleaved, so that load from other processes hits both sides alike
        pairs = [(best(bare(per_step * steps), 1),
                  best(lambda integ=integ: ud.simulate(ref, q0, dq0, duration, 1e-3,
                                                       integrator=integ), 1),
                  best(lambda integ=integ: ud.simulate(ref, q0, dq0, duration, 1e-3,
                                                       integrator=integ).energy, 1))
                 for _ in range(repeat)]
        out[integ] = [min(p[i] for p in pairs) for i in range(3)]
    return out


def report(label: str, times: dict, steps: int) -> bool:
    ok = True
    for integ, per_step in CASES:
        t_aba, t_sim, t_energy = times[integ]
        ratio = t_sim / t_aba
        met = ratio <= 2.5
        ok &= met
        print(f"{label}{integ:<20} {per_step * steps:>6} bare aba {t_aba * 1e3:7.2f} ms | "
              f"simulate {t_sim * 1e3:7.2f} ms | ratio {ratio:.2f} (target <= 2.5: "
              f"{'met' if met else 'NOT met'}) | with energies {t_energy * 1e3:7.2f} ms "
              f"(ratio {t_energy / t_aba:.2f})")
    return ok


def child(src: str, steps: int, repeat: int) -> dict:
    env = dict(os.environ, PYTHONPATH=src)
    code = ("import json, sys; sys.path.insert(0, sys.argv[1]); import bench_simulate as b; "
            "print(json.dumps(b.measure(int(sys.argv[2]), int(sys.argv[3]))))")
    result = subprocess.run([sys.executable, "-c", code, os.path.join(ROOT, "scripts"),
                             str(steps), str(repeat)], env=env, capture_output=True, text=True,
                            check=True)
    return json.loads(result.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--baseline", metavar="SRC", help="another source tree to measure "
                        "side by side (its src/ folder)")
    parser.add_argument("--rounds", type=int, default=3, help="alternations with --baseline")
    args = parser.parse_args()
    steps, repeat = args.steps, args.repeat
    print(f"planar_6dof, {steps} steps, best of {repeat}")
    if not args.baseline:
        sys.path.insert(0, os.path.join(ROOT, "src"))
        return 0 if report("", measure(steps, repeat), steps) else 1
    runs: dict[str, list[dict]] = {"baseline": [], "this tree": []}
    for _ in range(args.rounds):
        runs["baseline"].append(child(os.path.abspath(args.baseline), steps, repeat))
        runs["this tree"].append(child(os.path.join(ROOT, "src"), steps, repeat))
    ok = True
    for label, results in runs.items():
        # per integrator, the round with the best simulate/aba ratio
        times = {integ: min((r[integ] for r in results), key=lambda t: t[1] / t[0])
                 for integ, _ in CASES}
        print(f"{label}:")
        ok &= report("  ", times, steps) if label == "this tree" else (report("  ", times, steps)
                                                                      or True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
