"""Time the symbolic derivation of planar chains (urdfdyn.symbolic.planar) for n = 2..6.

Usage: python scripts/bench_symbolic.py [--max-dof N] [--repeat R]

Each n runs in a fresh Python process (sympy caches expressions, so a second derivation in the
same process is faster than a user's first one). Prints, per n, the wall time of ``planar(n)``
(M, Christoffel C, g, T, V), of its LaTeX and Python forms, of lambdifying M, C, g with numpy,
and the size of the result (operations in M and C, ``sympy.count_ops``); the best of R runs.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

CHILD = """
import json, sys, time
import sympy
from urdfdyn.symbolic import planar, to_latex, to_python
n = int(sys.argv[1])
t0 = time.perf_counter(); sym = planar(n); t1 = time.perf_counter()
to_latex(sym); t2 = time.perf_counter()
to_python(sym); t3 = time.perf_counter()
sympy.lambdify(sym.q + sym.dq + sym.parameters(), [sym.M, sym.C, sym.g], "numpy")
t4 = time.perf_counter()
print(json.dumps({"derive": t1 - t0, "latex": t2 - t1, "python": t3 - t2, "lambdify": t4 - t3,
                  "ops": int(sympy.count_ops(sym.M) + sympy.count_ops(sym.C))}))
"""


def one(n: int) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "src"), env.get("PYTHONPATH"))
                                        if p)
    done = subprocess.run([sys.executable, "-c", CHILD, str(n)], capture_output=True, text=True,
                          env=env, check=True, timeout=3600)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-dof", type=int, default=6)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print("| n | planar(n) [s] | to_latex [s] | to_python [s] | lambdify M, C, g [s] | "
          "ops in M, C |")
    print("|---|---|---|---|---|---|")
    for n in range(2, args.max_dof + 1):
        runs = [one(n) for _ in range(args.repeat)]
        best = {k: min(r[k] for r in runs) for k in ("derive", "latex", "python", "lambdify")}
        print(f"| {n} | {best['derive']:.2f} | {best['latex']:.2f} | {best['python']:.2f} | "
              f"{best['lambdify']:.2f} | {runs[0]['ops']} |", flush=True)


if __name__ == "__main__":
    main()
