#!/usr/bin/env python
"""Scale: Newton–Euler forward dynamics' growth with n, and PinocchioDynamics' batched M.

    python scripts/bench_scale.py                  # n = 12 … 100, batch 2000, 7 repeats
    python scripts/bench_scale.py --dofs 12,24,50 --batch 1000 --repeats 5

1. Forward dynamics per state, batched: Newton–Euler (the articulated-body recursion,
   ``forward_dynamics``), the Cholesky solve it replaced (``_forward_by_solve``), the Lagrangian
   (its solve), and Pinocchio's ``abaInParallel`` on one thread; single-state Newton–Euler too.
   The growth exponent is the least-squares slope of log(time) against log(n) over the n given.
2. ``PinocchioDynamics.mass_matrix`` batched against a plain loop of ``pin.crba`` copied into a
   preallocated (B, n, n) array (the least any batched M can cost from Python).

Every case of one n is timed interleaved with the others (case after case, repeat after repeat);
the figures are medians. The machine is shared: read the ratios and slopes, not the times.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

import pinocchio as pin  # noqa: E402

from urdfdyn.engines.registry import build_engine  # noqa: E402
from urdfdyn.model.arm import PlanarArm  # noqa: E402
from urdfdyn.model.robot import from_text  # noqa: E402


def interleaved(cases: dict, repeats: int) -> dict:
    """Median seconds per call of each zero-argument callable, timed interleaved."""
    for fn in cases.values():
        fn()
    times: dict = {k: [] for k in cases}
    for _ in range(repeats):
        for k, fn in cases.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: float(np.median(v)) for k, v in times.items()}


def slope(ns, ts) -> float:
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dofs", default="12,16,24,32,50,64,100")
    p.add_argument("--batch", type=int, default=2000)
    p.add_argument("--single", type=int, default=100, help="single-state calls per repeat")
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--mass-dofs", default="6,24,50")
    args = p.parse_args(argv)
    rng = np.random.default_rng(0)
    dofs = [int(x) for x in args.dofs.split(",")]
    B, S = args.batch, args.single
    per_state: dict = {}
    print(f"forward dynamics, µs per state (batch {B}; single: {S} calls), median of "
          f"{args.repeats}")
    print(f"{'n':>4} {'ne ABA':>9} {'ne solve':>9} {'lagrangian':>10} {'pin ABA':>9} "
          f"{'ne single':>9} {'ABA/pin':>8} {'solve/ABA':>9}")
    for n in dofs:
        arm = PlanarArm.uniform(n)
        robot = from_text(arm.to_urdf(), geometry=False)
        ne, lag = build_engine("newton-euler", robot), build_engine("lagrangian", robot)
        pd = build_engine("pinocchio", robot)
        model = pd.model
        q = rng.uniform(-np.pi, np.pi, (B, n))
        dq = rng.uniform(-2, 2, (B, n))
        tau = rng.uniform(-5, 5, (B, n))
        Qp = np.asfortranarray(robot.q_from_angles(q).T)
        V, T = np.asfortranarray(dq.T), np.asfortranarray(tau.T)
        out = np.empty((n, B), order="F")
        pool = pin.ModelPool(model, 1)
        rows = [(q[i], dq[i], tau[i]) for i in range(S)]
        a = (q, dq, tau)
        cases = {
            "ne": lambda ne=ne, a=a: ne.forward_dynamics(*a),
            "solve": lambda ne=ne, a=a: ne._forward_by_solve(*a),
            "lag": lambda lag=lag, a=a: lag.forward_dynamics(*a),
            "pin": lambda p=(pool, Qp, V, T, out): pin.abaInParallel(1, *p),
            "single": lambda ne=ne, rows=rows: [ne.forward_dynamics(*r) for r in rows],
        }
        t = interleaved(cases, args.repeats)
        us = {k: v / (S if k == "single" else B) * 1e6 for k, v in t.items()}
        per_state[n] = us
        print(f"{n:>4} {us['ne']:>9.3g} {us['solve']:>9.3g} {us['lag']:>10.3g} "
              f"{us['pin']:>9.3g} {us['single']:>9.3g} {us['ne'] / us['pin']:>8.2f} "
              f"{us['solve'] / us['ne']:>9.2f}", flush=True)
    print(f"growth exponent (log-log slope over n = {dofs[0]}…{dofs[-1]}):")
    for key, label in (("ne", "newton-euler FD batched (ABA)"), ("single", "newton-euler FD "
                       "single state"), ("solve", "newton-euler FD by the solve (before)"),
                       ("lag", "lagrangian FD (solve)"), ("pin", "pinocchio abaInParallel(1)")):
        print(f"  {label:<40} {slope(dofs, [per_state[n][key] for n in dofs]):.2f}")

    print(f"\nPinocchioDynamics.mass_matrix batched vs a plain CRBA loop into a preallocated "
          f"(B, n, n) array, batch {B}, median of {args.repeats}")
    for n in (int(x) for x in args.mass_dofs.split(",")):
        arm = PlanarArm.uniform(n)
        robot = from_text(arm.to_urdf(), geometry=False)
        pd = build_engine("pinocchio", robot)
        model, data = pd.model, pd.model.createData()
        q = rng.uniform(-np.pi, np.pi, (B, n))
        Qp = np.ascontiguousarray(robot.q_from_angles(q))

        def plain(Qp=Qp, model=model, data=data, n=n):
            M = np.empty((B, n, n))
            for i, x in enumerate(Qp):
                M[i] = pin.crba(model, data, x)
            return M

        t = interleaved({"wrapper": lambda pd=pd, q=q: pd.mass_matrix(q), "plain": plain},
                        args.repeats)
        print(f"  n = {n:>3}: wrapper / plain loop = {t['wrapper'] / t['plain']:.3f} "
              f"({t['wrapper'] / B * 1e6:.3g} vs {t['plain'] / B * 1e6:.3g} µs per state)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
