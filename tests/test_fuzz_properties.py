"""Every fuzzer of scripts/fuzz_report.py, on a small budget, finds no property violation.

The properties (issue 10): for every generated URDF that ``urdfdyn.load`` accepts, what the file
says equals what Pinocchio built (joint names, origins, axes, limits, total mass, M(q) and g(q) at
seeded random states against urdfdyn's own tree engine reading the file through yourdfpy, to 1e-9
relative: both are exact, only the parsers could differ); every CLI run on a generated input
exits 0, 1 or 2 (never 3, never a hang: each call has a timeout); special files are refused and
never replaced; stderr is urdfdyn's own lines only. The script runs the same fuzzers with a large
budget and prints the counts (see the notes of issue 10).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_no_fuzzer_finds_a_violation():
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "fuzz_report.py"),
                          "--budget", "6"], capture_output=True, text=True, timeout=1200,
                         cwd=ROOT)
    report = out.stdout
    assert "VIOLATION" not in report, report
    assert out.returncode == 0, report + out.stderr
    fuzzers = [line for line in report.splitlines() if line.startswith("== ")]
    assert len(fuzzers) == 9, report     # numbers, namespaces, encodings, typos, trees, npz,
    assert all(" 0 inputs" not in line for line in fuzzers), report  # special, cli, stderr
