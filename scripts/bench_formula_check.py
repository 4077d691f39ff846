"""Time ``ud.check_formula`` on the reference's own M, C, g, T, V for the planar presets.

Usage: ``python scripts/bench_formula_check.py [--samples 200]``. Prints one line per n: the
wall time of the whole check (symbolic term tables + numeric rows against Pinocchio).
"""

from __future__ import annotations

import argparse
import time

import urdfdyn as ud


def main() -> None:
    """Run the timings and print them."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200)
    args = parser.parse_args()
    ud.check_formula(g=ud.symbolic.planar(1).g, arm=ud.PlanarArm.uniform(1))   # imports
    print(f"{'n':>2}  {'check_formula [s]':>17}  passed")
    for n in range(2, 7):
        arm = ud.PlanarArm.preset(f"planar_{n}dof")
        sym = ud.symbolic.planar(n)
        start = time.perf_counter()
        report = ud.check_formula(M=sym.M, C=sym.C, g=sym.g, T=sym.T, V=sym.V, arm=arm,
                                  samples=args.samples)
        print(f"{n:>2}  {time.perf_counter() - start:>17.2f}  {report.passed}")


if __name__ == "__main__":
    main()
