"""Benchmark of the simulator's hot path against bare ``pin.aba`` calls, in one process.

Targets (issue 3): Pinocchio engine, planar_6dof, no controller, 10,000 steps:
  semi-implicit Euler total time <= 2.5 x (10,000 bare pin.aba calls),
  RK4 total time                 <= 2.5 x (40,000 bare pin.aba calls).
Each figure is the best of ``--repeat`` runs. ``simulate()`` computes energies lazily (on first
access of ``traj.energy``); the time with that access is printed as well, for information.

Usage: python scripts/bench_simulate.py [--steps 10000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

import pinocchio as pin  # noqa: E402

import urdfdyn as ud  # noqa: E402


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    steps, repeat = args.steps, args.repeat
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
    ok = True
    print(f"planar_6dof, {steps} steps, best of {repeat}")
    for integ, calls in (("semi_implicit_euler", steps), ("rk4", 4 * steps)):
        # interleaved, so that load from other processes hits both sides alike
        pairs = [(best(bare(calls), 1),
                  best(lambda: ud.simulate(ref, q0, dq0, duration, 1e-3, integrator=integ), 1),
                  best(lambda: ud.simulate(ref, q0, dq0, duration, 1e-3,
                                           integrator=integ).energy, 1))
                 for _ in range(repeat)]
        t_aba, t_sim, t_energy = (min(p[i] for p in pairs) for i in range(3))
        ratio = t_sim / t_aba
        met = ratio <= 2.5
        ok &= met
        print(f"{integ:<20} {calls:>6} bare aba {t_aba * 1e3:7.2f} ms | simulate "
              f"{t_sim * 1e3:7.2f} ms | ratio {ratio:.2f} (target <= 2.5: "
              f"{'met' if met else 'NOT met'}) | with energies {t_energy * 1e3:7.2f} ms "
              f"(ratio {t_energy / t_aba:.2f})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
