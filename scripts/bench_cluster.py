"""Time of a batch split across a dask LocalCluster against the same batch in-process.

Cases, planar_6dof, Pinocchio engine (geometry=False):
  forward dynamics of --states random states (one ``abaInParallel`` call in-process; ``map_batch``
  over --workers worker processes of one thread, one chunk each);
  --runs simulations of --steps RK4 steps (``simulate_on``: one ``simulate`` per row).
The cluster is started once (its start-up is printed, not counted); the engine is sent anew in
every cluster call, as a user's call does. The two ways alternate ``--repeat`` times; medians
and their ratio (cluster / in-process) are printed, with whether the results are bit for bit
equal. On the 2-core development machine, shared with other jobs, expect ratios near or above 1:
a cluster pays off when its workers have cores this process does not.

Usage: python scripts/bench_cluster.py [--states 100000] [--runs 16] [--steps 1000]
       [--workers 2] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

import numpy as np  # noqa: E402

import urdfdyn as ud  # noqa: E402
from urdfdyn.sim.cluster import map_batch, simulate_on  # noqa: E402


def forward(engine, q, dq, tau):
    return engine.forward_dynamics(q, dq, tau)


def timed(fn):
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--runs", type=int, default=16)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    from distributed import Client, LocalCluster

    engine = ud.build_engine("pinocchio",
                             ud.load(os.path.join(ROOT, "urdf", "planar_6dof.urdf"),
                                     geometry=False))
    rng = np.random.default_rng(0)
    q, dq, tau = rng.normal(size=(3, args.states, 6))
    q0 = rng.normal(scale=0.3, size=(args.runs, 6))
    dt = 1e-3
    duration = args.steps * dt
    start = time.perf_counter()
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, \
            Client(cluster, set_as_default=False) as client:
        print(f"cluster of {args.workers} worker processes up in "
              f"{time.perf_counter() - start:.1f} s")
        cases = {
            f"forward dynamics, {args.states} states": (
                lambda: engine.forward_dynamics(q, dq, tau),
                lambda: map_batch(client, forward, engine, (q, dq, tau),
                                  combine=np.concatenate),
                np.array_equal),
            f"simulate, {args.runs} runs x {args.steps} RK4 steps": (
                lambda: simulate_on(None, engine, q0, None, duration, dt, integrator="rk4"),
                lambda: simulate_on(client, engine, q0, None, duration, dt, integrator="rk4"),
                lambda a, b: all(np.array_equal(x.q, y.q) for x, y in zip(a, b, strict=True))),
        }
        for label, (here, there, same) in cases.items():
            local, remote, equal = [], [], True
            for _ in range(args.repeat):   # interleaved: both ways see the same machine load
                t_here, a = timed(here)
                t_there, b = timed(there)
                local.append(t_here)
                remote.append(t_there)
                equal = equal and same(a, b)
            m_here, m_there = statistics.median(local), statistics.median(remote)
            print(f"{label}: in-process {m_here:.3f} s, cluster {m_there:.3f} s, "
                  f"ratio {m_there / m_here:.2f}, bit for bit equal: {equal}")


if __name__ == "__main__":
    main()
