"""A batch of forward dynamics and of simulations on a dask cluster, checked against this process.

    python examples/cluster_batch.py                       # a LocalCluster of 2 worker processes
    python examples/cluster_batch.py tcp://127.0.0.1:8786  # a running scheduler (dask scheduler)

Every worker needs urdfdyn installed (``pip install "urdfdyn[cluster]"``); the engine travels as
its robot's URDF text and load options and is rebuilt on each worker.
"""

import sys

import numpy as np

import urdfdyn as ud
from urdfdyn.sim.cluster import map_batch, simulate_on


def forward(engine, q, dq, tau):
    """One chunk's forward dynamics [rad/s²], shape (rows, n)."""
    return engine.forward_dynamics(q, dq, tau)


def main(client):
    """Run on ``client`` (a Client or an address) and in-process; print whether they agree."""
    engine = ud.build_engine("pinocchio", ud.load("urdf/planar_6dof.urdf", geometry=False))
    rng = np.random.default_rng(0)
    q, dq, tau = rng.normal(size=(3, 100_000, 6))
    spread = map_batch(client, forward, engine, (q, dq, tau), chunks=4, combine=np.concatenate)
    here = map_batch(None, forward, engine, (q, dq, tau), chunks=4, combine=np.concatenate)
    print(f"forward dynamics of {len(q)} states: equal bit for bit: "
          f"{np.array_equal(spread, here)}")
    q0 = rng.normal(scale=0.3, size=(8, 6))
    runs = simulate_on(client, engine, q0, None, 0.5, 1e-3, integrator="rk4", chunks=4)
    alone = [ud.simulate(engine, x, None, 0.5, 1e-3, integrator="rk4") for x in q0]
    same = all(np.array_equal(a.q, b.q) for a, b in zip(runs, alone, strict=True))
    print(f"{len(runs)} simulations of 0.5 s: equal bit for bit: {same}")


if __name__ == "__main__":   # the guard dask's worker processes need
    if len(sys.argv) > 1:
        main(sys.argv[1])
    else:
        from distributed import Client, LocalCluster
        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, \
                Client(cluster, set_as_default=False) as client:
            main(client)
