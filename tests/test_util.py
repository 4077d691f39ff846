"""The shared helpers of urdfdyn._util.

One JSON rule, one table, one vector validator, atomic files.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn._util.files import atomic_write_text
from urdfdyn._util.jsonio import dumps, to_jsonable
from urdfdyn._util.tables import markdown_table, text_table
from urdfdyn._util.validate import joint_vector


def test_json_writes_non_finite_numbers_as_strings_float_reads_back():
    data = {"a": np.float64("nan"), "b": [np.inf, -np.inf, 1.5], "c": np.arange(2), "d": True}
    text = dumps(data, indent=None)
    back = json.loads(text)                         # strict JSON: no NaN/Infinity tokens
    assert back == {"a": "nan", "b": ["inf", "-inf", 1.5], "c": [0, 1], "d": True}
    assert [float(x) for x in back["b"]] == [np.inf, -np.inf, 1.5]
    assert np.isnan(float(back["a"]))
    assert to_jsonable((np.int64(3), np.float32(0.5))) == [3, 0.5]


def test_every_report_follows_the_one_json_rule(arm2, ref2):
    exact = ud.LagrangianDynamics(arm2)

    class NaNGravity:
        def gravity_vector(self, q):
            return np.full(np.shape(q), np.nan)

    report = ud.crosscheck(NaNGravity(), ref2, samples=5)
    row = json.loads(report.to_json())["rows"][0]
    assert row["quantity"] == "g" and row["max_abs"] == "inf"
    assert json.loads(ud.crosscheck(exact, ref2, samples=5).to_json())["passed"] is True


def test_text_table_aligns_columns_and_has_no_trailing_spaces():
    lines = text_table(["name", "mass [kg]"], [["link1", 1.5], ["l2", 10]], align="<>")
    assert lines == ["name   mass [kg]", "-----  ---------", "link1        1.5", "l2            10"]
    assert markdown_table(["a", "b"], [[1, 2]]) == ["| a | b |", "|---|---|", "| 1 | 2 |"]


@pytest.mark.parametrize("value, message", [
    ("x", "3 numbers"), ([1, 2], "must have 3 entries"), ([1, np.nan, 2], "finite"),
    ([1, np.inf, 2], "finite"), ([1, -1, 2], ">= 0")])
def test_joint_vector_refuses_bad_values_with_the_argument_name(value, message):
    with pytest.raises(ud.errors.InvalidInput, match=message) as info:
        joint_vector(value, 3, "--kp", nonnegative=True)
    assert "--kp" in str(info.value)


def test_joint_vector_broadcasts_a_scalar_and_copies():
    given = np.array([1.0, 2.0, 3.0])
    out = joint_vector(given, 3, "q0")
    out[0] = 99.0
    assert given[0] == 1.0 and joint_vector(2.0, 3, "kd").tolist() == [2.0, 2.0, 2.0]
    assert joint_vector([np.inf, 1, 2], 3, "tau", allow_inf=True)[0] == np.inf


def test_atomic_files_get_the_umask_permissions(tmp_path):
    old = os.umask(0o027)
    try:
        path = tmp_path / "out.txt"
        atomic_write_text(path, "hello")
        assert stat.S_IMODE(path.stat().st_mode) == 0o640
    finally:
        os.umask(old)
    assert path.read_text() == "hello" and [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_importing_urdfdyn_changes_no_process_state():
    """Importing every module must not set the umask, sys.path or argparse internals."""
    code = (
        "import os, sys, pkgutil, importlib\n"
        "calls = []\n"
        "real = os.umask\n"
        "os.umask = lambda m: (calls.append(m), real(m))[1]\n"
        "path = list(sys.path)\n"
        "import urdfdyn\n"
        "for m in pkgutil.walk_packages(urdfdyn.__path__, 'urdfdyn.'):\n"
        "    if m.name != 'urdfdyn.__main__':\n"
        "        importlib.import_module(m.name)\n"
        "assert calls == [], calls\n"
        "assert sys.path == path\n"
        "print('ok')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
