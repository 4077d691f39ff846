#!/usr/bin/env python
"""Peak memory above the output of every batched call of every engine, at large n.

    python scripts/bench_memory.py                  # n = 50 and 100, M outputs of ~256 MiB
    python scripts/bench_memory.py --dofs 50 --mib 128

For planar arms of n links (uniform rods) and the engines pinocchio, tree, lagrangian and
newton-euler, one batched call of each of mass_matrix, coriolis_matrix, gravity_vector,
inverse_dynamics, bias_forces, forward_dynamics, kinetic_energy and potential_energy is traced
with tracemalloc (numpy's allocations are traced; Pinocchio's C++ work arrays are not, they are
O(n²) per call). The batch is chosen so that M's output is about ``--mib`` MiB; every call gets
the same states. The bound is the bench's: peak − output ≤ 64 MiB
(:data:`urdfdyn.bench.spec.MEMORY_BOUND_BYTES`). Exit status 1 when a call exceeds it.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time
import tracemalloc

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from urdfdyn.bench.spec import MEMORY_BOUND_BYTES  # noqa: E402
from urdfdyn.engines.registry import build_engine  # noqa: E402
from urdfdyn.model.arm import PlanarArm  # noqa: E402
from urdfdyn.model.robot import from_text  # noqa: E402

ENGINES = ("pinocchio", "tree", "lagrangian", "newton-euler")
SLOW = {("tree", "coriolis_matrix"): 1024, ("tree", "forward_dynamics"): 1024}
"""States for calls too slow for the full batch (tree C: n + 2 spatial RNEAs per state, ~0.1 s per
state at n = 100; tree FD: a LAPACK solve per state). The tree engine works in blocks of at most
2²⁰/n² states (419 at n = 50, 104 at n = 100), so 1,024 states span several blocks and its
temporaries are those of any larger batch."""
CALLS = {
    "mass_matrix": lambda e, s: e.mass_matrix(s[0]),
    "coriolis_matrix": lambda e, s: e.coriolis_matrix(s[0], s[1]),
    "gravity_vector": lambda e, s: e.gravity_vector(s[0]),
    "inverse_dynamics": lambda e, s: e.inverse_dynamics(s[0], s[1], s[2]),
    "bias_forces": lambda e, s: e.bias_forces(s[0], s[1]),
    "forward_dynamics": lambda e, s: e.forward_dynamics(s[0], s[1], s[3]),
    "kinetic_energy": lambda e, s: e.kinetic_energy(s[0], s[1]),
    "potential_energy": lambda e, s: e.potential_energy(s[0]),
}


def traced(call) -> tuple[int, int, float]:
    """(peak bytes above the start, output bytes, wall seconds) of ``call()``."""
    tracemalloc.reset_peak()
    before = tracemalloc.get_traced_memory()[0]
    t0 = time.perf_counter()
    result = call()
    wall = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1] - before
    return peak, int(np.asarray(result).nbytes), wall


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dofs", default="50,100", help="comma-separated n (default 50,100)")
    p.add_argument("--mib", type=float, default=256.0,
                   help="size of M's output [MiB] that sets the batch (default 256)")
    p.add_argument("--engines", default=",".join(ENGINES))
    p.add_argument("--calls", default=",".join(CALLS))
    args = p.parse_args(argv)
    rng = np.random.default_rng(0)
    failed = []
    print(f"bound: peak − output ≤ {MEMORY_BOUND_BYTES / 2**20:g} MiB (tracemalloc)")
    print(f"{'n':>4} {'states':>7} {'engine':<13} {'call':<17} {'peak':>9} {'output':>9} "
          f"{'above':>8} {'wall [s]':>8}  ok")
    for n in (int(x) for x in args.dofs.split(",")):
        arm = PlanarArm.uniform(n)
        robot = from_text(arm.to_urdf(), geometry=False)
        states = int(args.mib * 2**20 / (8 * n * n))
        q = rng.uniform(-np.pi, np.pi, (states, n))
        dq = rng.uniform(-2.0, 2.0, (states, n))
        ddq = rng.uniform(-5.0, 5.0, (states, n))
        for name in args.engines.split(","):
            engine = build_engine(name, robot)
            tau = engine.inverse_dynamics(q, dq, ddq)
            s = (q, dq, ddq, tau)
            for call in args.calls.split(","):
                k = SLOW.get((name, call), states)
                part = tuple(x[:k] for x in s)
                tracemalloc.start()
                try:
                    peak, out, wall = traced(lambda c=call, e=engine, x=part: CALLS[c](e, x))
                finally:
                    tracemalloc.stop()
                above = peak - out
                ok = above <= MEMORY_BOUND_BYTES
                if not ok:
                    failed.append((n, name, call))
                print(f"{n:>4} {k:>7} {name:<13} {call:<17} {peak / 2**20:>8.1f}M "
                      f"{out / 2**20:>8.1f}M {above / 2**20:>7.1f}M {wall:>8.2f}  "
                      f"{'yes' if ok else 'NO'}", flush=True)
    if failed:
        print(f"{len(failed)} call(s) above the bound: {failed}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
