"""``urdfdyn check --derivatives`` end to end, and the README's "Derivatives and linearisation"
section run as pasted (the example engine passes, its slip is named, a class without derivative
methods is a clear error)."""

from __future__ import annotations

import json
import pathlib
import re
import shlex

from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLE = str(ROOT / "examples" / "derivatives_engine.py")


def test_cli_passes_the_example_and_names_the_slip(capsys, tmp_path):
    urdf = str(ROOT / "urdf" / "planar_2dof.urdf")
    out = tmp_path / "report.json"
    assert main(["check", urdf, "--engine", f"{EXAMPLE}:MyDerivatives", "--derivatives",
                 "--samples", "50", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["passed"] is True
    assert main(["check", urdf, "--engine", f"{EXAMPLE}:MyDerivativesWithASlip",
                 "--derivatives", "--samples", "50"]) == 1
    text = capsys.readouterr().out
    assert "inertial part ∂(M·ddq)/∂q" in text and "∂τ[joint1]/∂q[joint2]" in text


def test_cli_engine_without_derivatives_is_a_clear_error(capsys):
    urdf = str(ROOT / "urdf" / "planar_2dof.urdf")
    assert main(["check", urdf, "--engine", f"{ROOT / 'examples' / 'mycode.py'}:MyDynamics",
                 "--derivatives"]) == 2
    err = capsys.readouterr().err
    assert "defines no derivative method" in err and "dtau_dq" in err and "linearize" in err


def test_cli_checks_a_hand_engine_on_the_6dof_arm(capsys):
    assert main(["check", str(ROOT / "urdf" / "planar_6dof.urdf"), "--engine", "newton-euler",
                 "--derivatives", "--samples", "20"]) == 0
    assert "∂ddq/∂τ" in capsys.readouterr().out


def test_readme_section_runs_as_pasted(capsys, monkeypatch):
    """The README's "Derivatives and linearisation" blocks: python executed, commands run."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("### Derivatives and linearisation", 1)[1].split("\n## ", 1)[0]
    section = section.split("\n### ", 1)[0]
    monkeypatch.chdir(ROOT)
    python = re.findall(r"```python\n(.*?)\n```", section, flags=re.S)
    assert python
    for block in python:
        exec(compile(block, "README.md", "exec"), {})
    commands = [line for block in re.findall(r"```bash\n(.*?)\n```", section, flags=re.S)
                for line in block.splitlines() if line.startswith("urdfdyn ")]
    assert commands
    codes = [main(shlex.split(line)[1:] + ["--samples", "20"]) for line in commands]
    assert codes == [0 if "Slip" not in c else 1 for c in commands]
