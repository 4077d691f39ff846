"""``urdfdyn derive`` end to end: the three forms, -o, the generated engine through ``check``,
and one-line errors for bad input."""

from __future__ import annotations

import pathlib
import re

import pytest

from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF3 = str(ROOT / "urdf" / "planar_3dof.urdf")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_latex_of_symbolic_parameters(capsys):
    code, out, _ = run(capsys, "derive", "--dof", "3", "--latex")
    assert code == 0
    assert "M_{11} &= " in out and "C_{33} &= " in out and "g_{3} &= " in out
    assert r"\begin{tabular}" in out and "parameter & value" not in out   # no values: symbols


def test_text_is_the_default_and_lists_the_urdf_values(capsys):
    code, out, _ = run(capsys, "derive", URDF3)
    assert code == 0 and "M[1,1] = " in out and "V = " in out
    assert "Parameter values of the arm 'planar_3dof'" in out and "1.2" in out   # m1 of the preset


def test_gravity_is_the_arm_value(capsys):
    code, out, _ = run(capsys, "derive", URDF3, "--gravity", "3.71")
    assert code == 0 and re.search(r"^g +3\.71 +m/s²$", out, flags=re.M), out


def test_python_from_a_urdf_passes_check(capsys, tmp_path):
    target = tmp_path / "planar3.py"
    code, out, _ = run(capsys, "derive", URDF3, "--python", "-o", str(target))
    assert code == 0 and target.exists()
    assert f"--engine {target}:Planar3Dynamics" in out
    code, out, _ = run(capsys, "check", URDF3, "--engine", f"{target}:Planar3Dynamics",
                       "--samples", "100")
    assert code == 0 and out.startswith("PASS"), out


@pytest.mark.parametrize("n", [2, 4, 5, 6])
def test_python_of_every_shipped_urdf_passes_check(capsys, tmp_path, n):
    urdf = str(ROOT / "urdf" / f"planar_{n}dof.urdf")
    target = tmp_path / f"planar{n}.py"
    assert run(capsys, "derive", urdf, "--python", "-o", str(target))[0] == 0
    code, out, _ = run(capsys, "check", urdf, "--engine", f"{target}:Planar{n}Dynamics",
                       "--samples", "50")
    assert code == 0 and out.startswith("PASS"), out


def test_python_of_symbolic_parameters_takes_the_urdf_arm(capsys, tmp_path):
    target = tmp_path / "mine.py"
    code, _, _ = run(capsys, "derive", "--dof", "3", "--python", "--class-name", "MyArm",
                     "-o", str(target))
    assert code == 0 and "DEFAULTS = {}" in target.read_text()
    code, out, _ = run(capsys, "check", URDF3, "--engine", f"{target}:MyArm", "--samples", "50")
    assert code == 0 and out.startswith("PASS"), out


def test_a_wrong_generated_engine_fails_check(capsys, tmp_path):
    target = tmp_path / "wrong.py"
    run(capsys, "derive", URDF3, "--python", "-o", str(target))
    text = target.read_text()
    target.write_text(text.replace("out[..., 0] = ", "out[..., 0] = -", 1))   # a sign in g[1]
    code, out, _ = run(capsys, "check", URDF3, "--engine", f"{target}:Planar3Dynamics",
                       "--samples", "20")
    assert code == 1 and "FAIL" in out


@pytest.mark.parametrize("argv, message", [
    (("--dof", "0"), "--dof must be >= 1, got 0"),
    (("--dof", "2", URDF3), "not both"),
    ((), "give --dof N"),
    (("--dof", "2", "--class-name", "X"), "--class-name names the class of --python"),
    (("--dof", "2", "--python", "--class-name", "no name"), "not a Python identifier"),
    (("no_such_file.urdf",), "no_such_file.urdf"),
    (("--dof", "2", "--gravity", "3.7"), "with --dof, g stays a symbol"),
    ((URDF3, "--gravity", "-1"), "gravity"),
])
def test_bad_input_is_one_line(capsys, argv, message):
    code, _, err = run(capsys, "derive", *argv)
    assert code == 2 and message in one_line_error(err)


def test_a_non_planar_urdf_says_why(capsys, tmp_path):
    text = pathlib.Path(URDF3).read_text()
    bent = tmp_path / "bent.urdf"
    bent.write_text(text.replace('<axis xyz="0.0 -1.0 0.0"/>', '<axis xyz="0.0 0.0 1.0"/>', 1))
    code, _, err = run(capsys, "derive", str(bent), "--latex")
    line = one_line_error(err)
    assert code == 2 and "not a urdfdyn planar chain" in line and "joint1" in line


def test_output_never_overwrites_the_urdf(capsys):
    before = pathlib.Path(URDF3).read_bytes()
    code, _, err = run(capsys, "derive", URDF3, "-o", URDF3)
    assert code == 2 and "-o" in one_line_error(err)
    assert pathlib.Path(URDF3).read_bytes() == before
