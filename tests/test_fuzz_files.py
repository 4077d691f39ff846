"""Fuzzing files: deep and wide trees, crafted ``.npz`` trajectories, special files as inputs.

Checked here (holds today): a 1,000-link chain and a 600-link star inspect (no recursion);
trajectories with a missing member or a member of the wrong dtype are refused with exit 2 (or
played); a directory, a symlink loop, an empty file and /dev/null as the input of every command
exit 2. Huge claimed shapes, metadata of the wrong type, FIFOs, special outputs and the CLI on
large trees are issue 10's points 5-7: ``scripts/fuzz_report.py --only trees,npz,special``.
No test here writes to /dev/null or any file outside its tmp_path.
"""

from __future__ import annotations

import pytest

from support.fuzz_files import npz_cases, special_inputs, valid_trajectory, write_npz
from support.fuzz_inputs import chain_urdf, star_urdf
from support.fuzz_oracle import cli


@pytest.mark.parametrize("shape,n", [("chain", 1000), ("star", 600)])
def test_deep_and_wide_trees_inspect(shape, n, tmp_path):
    path = tmp_path / f"{shape}.urdf"
    path.write_text((chain_urdf if shape == "chain" else star_urdf)(n))
    code, last = cli(["inspect", str(path), "--quiet"])
    assert code in (0, 1), last


def test_crafted_trajectories_with_missing_or_mistyped_arrays_exit_0_or_2(tmp_path):
    urdf, npz = valid_trajectory(tmp_path)
    cases = [(label, m) for label, m in npz_cases(npz)
             if label.endswith((" missing", " as complex", " as strings", " as object (pickled)",
                                " as bool")) or label in ("not a zip", "metadata not JSON")]
    assert len(cases) >= 20
    for i, (label, members) in enumerate(cases):
        path = write_npz(tmp_path / f"case{i}.npz", members)
        code, last = cli(["play", str(path), "--urdf", str(urdf), "--html",
                          str(tmp_path / "out.html")])
        assert code in (0, 2), (label, code, last)


def test_non_regular_inputs_exit_2(tmp_path):
    inputs = special_inputs(tmp_path)
    del inputs["fifo"]          # blocks today (issue 10 point 5): in scripts/fuzz_report.py
    for name, path in inputs.items():
        for argv in (["inspect", str(path)], ["check", str(path), "--samples", "5"],
                     ["simulate", str(path), "--duration", "0.01", "--quiet"],
                     ["play", str(path), "--html", str(tmp_path / "o.html")]):
            code, last = cli(argv)
            assert code == 2, (name, argv[0], code, last)
