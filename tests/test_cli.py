"""The CLI end to end: urdfdyn emit / check, exit codes and one-line messages."""

from __future__ import annotations

import json
import os
import pathlib
import re
import subprocess
import sys
import textwrap

import pytest

from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
URDF6 = str(ROOT / "urdf" / "planar_6dof.urdf")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    lines = [l for l in err.splitlines() if l.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def test_emit_then_check(capsys, tmp_path):
    out_path = tmp_path / "my_arm.urdf"
    code, out, _ = run(capsys, "emit", "--dof", "3", "-o", str(out_path))
    assert code == 0 and "3-DOF" in out and out_path.exists()
    code, out, _ = run(capsys, "check", str(out_path), "--engine", "newton-euler",
                       "--samples", "50")
    assert code == 0 and out.startswith("PASS: newton-euler vs pinocchio, 3 DOF")


def test_emit_uniform_and_stdout(capsys):
    code, out, _ = run(capsys, "emit", "--dof", "9", "--mass", "2")
    assert code == 0 and out.count("<joint ") == 10  # 9 joints + the tip


@pytest.mark.parametrize("engine, urdf", [("lagrangian", URDF2), ("newton-euler", URDF6)])
def test_check_builtin_engines_pass(capsys, tmp_path, engine, urdf):
    report = tmp_path / "r.json"
    code, out, _ = run(capsys, "check", urdf, "--engine", engine, "--json", str(report))
    assert code == 0, out
    assert "PASS" in out.splitlines()[0]
    data = json.loads(report.read_text())
    assert data["passed"] and data["samples"] == 1000


USER_ENGINE = textwrap.dedent('''
    import numpy as np
    import urdfdyn as ud

    class MyDynamics:
        """Correct except for a sign flip of gravity on every joint."""
        def __init__(self, robot):
            self.robot = robot
            self._ne = ud.NewtonEulerDynamics(robot)
        def gravity_vector(self, q):
            return -self._ne.gravity_vector(q)
        def mass_matrix(self, q):
            return self._ne.mass_matrix(q)

    class Good:
        def __init__(self, robot):
            self._lag = ud.LagrangianDynamics(robot)
        def compute_torques(self, q, dq, ddq):
            return self._lag.inverse_dynamics(q, dq, ddq)

    engine_object = Good(ud.PlanarArm.preset("planar_2dof"))
    not_an_engine = 42
''')


def test_user_engine_module(capsys, tmp_path, monkeypatch):
    (tmp_path / "mycode.py").write_text(USER_ENGINE)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    code, out, _ = run(capsys, "check", URDF2, "--engine", "mycode:MyDynamics", "--samples",
                       "40")
    assert code == 1
    assert re.search(r"^g\s+FAIL", out, re.M) and re.search(r"^M\s+PASS", out, re.M)
    assert "all joints: sign flipped" in out
    code, out, _ = run(capsys, "check", URDF2, "--engine", "mycode:engine_object")
    assert code == 0 and "skipped: mass_matrix" in out
    code, out, _ = run(capsys, "check", URDF2, "--engine", str(tmp_path / "mycode.py") + ":Good")
    assert code == 0


@pytest.mark.parametrize("argv, message", [
    (["check", "missing.urdf"], "missing.urdf: no such file"),
    (["check", URDF2, "--engine", "nosuchmodule:X"], "cannot import module 'nosuchmodule'"),
    (["check", URDF2, "--engine", "mycode:Nope"], "module 'mycode' has no attribute 'Nope'"),
    (["check", URDF2, "--engine", "mycode:not_an_engine"], "neither an engine"),
    (["check", URDF2, "--engine", "bogus"], "not one of auto, lagrangian, newton-euler, tree"),
    (["check", URDF2, "--samples", "0"], "--samples must be >= 1"),
    (["emit", "--dof", "0"], "n_dof must be an integer >= 1"),
    (["emit"], "give --dof N or --preset NAME"),
])
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, monkeypatch, argv, message):
    (tmp_path / "mycode.py").write_text(USER_ENGINE)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in one_line_error(err)


def test_malformed_xml_gives_the_line(capsys, tmp_path):
    path = tmp_path / "broken.urdf"
    text = pathlib.Path(URDF2).read_text().replace("</joint>", "</jont>", 1)
    path.write_text(text)
    code, _, err = run(capsys, "check", str(path))
    line = one_line_error(err)
    broken_line = next(i for i, l in enumerate(text.splitlines(), 1) if "</jont>" in l)
    assert code == 2 and f"broken.urdf:{broken_line}: malformed XML" in line


def test_not_a_planar_chain_names_the_joint(capsys, tmp_path):
    path = tmp_path / "prismatic.urdf"
    path.write_text(pathlib.Path(URDF2).read_text().replace('type="continuous"',
                                                            'type="prismatic"', 1))
    code, _, err = run(capsys, "check", str(path), "--engine", "lagrangian")
    line = one_line_error(err)
    assert code == 2 and "joint 'joint1' is 'prismatic'" in line and "planar chains only" in line


def test_usage_errors_exit_2(capsys):
    assert main(["check"]) == 2
    assert main(["frobnicate"]) == 2
    assert main([]) == 2
    assert main(["--help"]) == 0


def test_help_does_not_import_heavy_modules():
    """`urdfdyn --help` stays fast: building the parser imports neither numpy nor Pinocchio."""
    code = ("import sys; from urdfdyn.cli.main import build_parser; build_parser(); "
            "heavy = [m for m in ('numpy', 'pinocchio', 'yourdfpy', 'lxml') if m in sys.modules];"
            "print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout.strip()
    assert out == ""


def _console_script() -> pathlib.Path:
    """The installed ``urdfdyn`` command, found from the installation, not from ``PATH``.

    The files pip recorded for the distribution (its RECORD) name the script; failing that, the
    script sits next to the interpreter (a venv's ``bin/``) or in the interpreter's scripts folder.
    """
    import importlib.metadata as metadata
    import sysconfig

    points = [e for e in metadata.entry_points(group="console_scripts") if e.name == "urdfdyn"]
    assert points, "urdfdyn is not installed (pip install .): no console_scripts entry point"
    assert points[0].value == "urdfdyn.cli:entry_point"
    names = ("urdfdyn", "urdfdyn.exe")
    recorded = [pathlib.Path(f.locate()).resolve() for f in metadata.distribution("urdfdyn").files
                or () if f.name in names and f.parent.name in ("bin", "Scripts")]
    folders = (pathlib.Path(sys.executable).parent, pathlib.Path(sysconfig.get_path("scripts")))
    candidates = recorded + [folder / name for folder in folders for name in names]
    found = [c for c in candidates if c.is_file()]
    assert found, f"no urdfdyn console script among {candidates}"
    return found[0]


def test_console_script_runs():
    """The installed `urdfdyn` command (pip install . writes it beside the interpreter) and
    `python -m urdfdyn`, with a PATH that does not hold the venv's bin/."""
    script = _console_script()
    env = {**os.environ, "PATH": os.pathsep.join(["/usr/bin", "/bin"])}
    for argv in ([str(script), "--version"], [sys.executable, "-m", "urdfdyn", "--version"]):
        result = subprocess.run(argv, capture_output=True, text=True, cwd=ROOT, env=env)
        assert result.returncode == 0 and result.stdout.startswith("urdfdyn "), (argv, result)


def test_readme_example_engine(capsys):
    """examples/mycode.py: the textbook derivation passes; its typo is found and hinted at."""
    example = str(ROOT / "examples" / "mycode.py")
    code, out, _ = run(capsys, "check", URDF2, "--engine", example + ":MyDynamics")
    assert code == 0, out
    code, out, _ = run(capsys, "check", URDF2, "--engine", example + ":MyDynamicsWithATypo",
                       "--samples", "100")
    assert code == 1
    assert "the error vanishes whenever joint1 = 0" in out
    assert "inertial part M(q)·ddq = tau(q, 0, ddq) − tau(q, 0, 0): agrees" in out


@pytest.mark.parametrize("argv, message", [
    (["check", URDF2, "--json", "/nonexistent-dir/r.json"],
     "cannot write /nonexistent-dir/r.json: folder /nonexistent-dir does not exist"),
    (["check", URDF2, "--seed", "-1"], "seed must be an integer >= 0"),
    (["emit", "--dof", "2", "-o", "/"], "cannot write /: it is a directory"),
    (["simulate", URDF2, "--duration", "1", "-o", "/nonexistent-dir/a.npz"],
     "cannot write /nonexistent-dir/a.npz"),
    (["simulate", URDF2, "--duration", "1e9", "--dt", "1e-9"], "allowed in one run"),
    (["simulate", URDF2, "--duration", "1e5", "--dt", "1e-3"], "GiB allowed"),
])
def test_unwritable_outputs_and_bad_sizes_exit_2_before_any_work(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2 and message in one_line_error(err)


def test_a_module_that_fails_on_import_exits_2(capsys, tmp_path):
    broken = tmp_path / "broken_engine.py"
    broken.write_text("raise RuntimeError('boom at import')\n")
    code, _, err = run(capsys, "check", URDF2, "--engine", f"{broken}:X")
    assert code == 2 and "RuntimeError: boom at import" in one_line_error(err)
    broken.write_text("def f(:\n")
    code, _, err = run(capsys, "check", URDF2, "--engine", f"{broken}:X")
    assert code == 2 and "SyntaxError" in one_line_error(err)
