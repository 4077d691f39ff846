#!/usr/bin/env python
"""Time the symbolic planar regressor and base parameters, and the reference regressor.

    python scripts/bench_regressors.py            # n = 1..6, one fresh process per n

Each n runs in its own interpreter (sympy's caches would make later runs look faster); the
times include the sympy derivation, not the sympy import (timed separately).
"""

from __future__ import annotations

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

CODE = """
import sys, time
sys.path.insert(0, {src!r})
t = time.perf_counter(); import sympy; t_import = time.perf_counter() - t
from urdfdyn.regressors.planar_base import base_parameters
from urdfdyn.regressors.planar_regressor import planar_regressor
n = {n}
t = time.perf_counter(); planar_regressor(n); t_reg = time.perf_counter() - t
t = time.perf_counter(); base_parameters(n); t_base = time.perf_counter() - t
print(f"{{n}}  {{t_import:.2f}}  {{t_reg:.2f}}  {{t_base:.2f}}")
"""


def main() -> int:
    print("n  sympy import [s]  planar_regressor(n) [s]  base_parameters(n) [s]")
    for n in range(1, 7):
        out = subprocess.run([sys.executable, "-c", CODE.format(src=str(ROOT / "src"), n=n)],
                             capture_output=True, text=True, check=True)
        print(out.stdout.strip())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
