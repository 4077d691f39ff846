"""The README's Import audit reports are what `urdfdyn audit` prints today (all three peers).

The peers are optional: without one the report differs, so these tests skip unless MuJoCo,
PyBullet and Drake are installed (``.ci/run`` installs them and requires them).
"""

from __future__ import annotations

import pathlib
import re

import pytest

from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
ARM = "examples/audit_arm.urdf"

for _name in ("mujoco", "pybullet", "pydrake"):
    pytest.importorskip(_name)


def _section_text_blocks() -> list[str]:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("\n## Import audit", 1)[1].split("\n### ", 1)[0]
    return re.findall(r"```text\n(.*?)\n```", section, flags=re.S)


def test_readme_audit_report_is_the_real_output(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    assert main(["audit", ARM]) == 1
    assert capsys.readouterr().out.rstrip("\n") == _section_text_blocks()[0]


def test_readme_fix_for_drake_tail_is_the_real_output(capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert main(["audit", str(ROOT / ARM), "--fix-for", "drake", "-o",
                 "audit_arm.drake.urdf"]) == 0
    out = capsys.readouterr().out.rstrip("\n")
    tail = _section_text_blocks()[1]
    assert out.endswith(tail), (tail, out[-len(tail) - 200:])
