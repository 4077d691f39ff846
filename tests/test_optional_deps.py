"""The symbolic extra (sympy, lark) is optional: without it, what needs it says in one line which
extra to install and exits 2; the rest of the CLI does not notice.

A child process blocks the package (``sys.modules[name] = None`` makes every import of it raise
ImportError, as if it were not installed), then runs :func:`urdfdyn.cli.main`.
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANAR = str(ROOT / "urdf" / "planar_2dof.urdf")
HINT = 'pip install "urdfdyn[symbolic]" (from a checkout: pip install ".[symbolic]")'


def run_without(blocked: tuple[str, ...], *argv: str,
                cwd: pathlib.Path) -> subprocess.CompletedProcess:
    code = ("import sys\n"
            f"for name in {list(blocked)!r}:\n"
            "    sys.modules[name] = None\n"
            "from urdfdyn.cli import main\n"
            f"sys.exit(main({list(argv)!r}))\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=300)


@pytest.mark.parametrize("argv, what", [
    (("derive", "--dof", "2"), "urdfdyn derive needs sympy"),
    (("check", PLANAR, "--formula", str(ROOT / "examples" / "my_derivation.py")),
     "urdfdyn check --formula/--latex needs sympy"),
    (("check", PLANAR, "--latex", str(ROOT / "examples" / "article_2dof.tex")),
     "urdfdyn check --formula/--latex needs sympy"),
    (("check", PLANAR, "--regressor", "--engine",
      str(ROOT / "examples" / "regressor_engine.py") + ":PlanarRegressor"),
     "check --regressor of a planar chain (its base parameters, exact) needs sympy"),
], ids=["derive", "formula", "latex", "regressor"])
def test_without_sympy_one_line_naming_the_extra_exit_2(argv, what, tmp_path):
    done = run_without(("sympy",), *argv, cwd=tmp_path)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr[-2000:]
    assert len(lines) == 1 and what in lines[0] and lines[0].endswith(HINT), lines


def test_without_lark_latex_names_lark(tmp_path):
    done = run_without(("lark",), "check", PLANAR, "--latex",
                       str(ROOT / "examples" / "article_2dof.tex"), cwd=tmp_path)
    assert done.returncode == 2
    assert "needs lark" in done.stderr and HINT in done.stderr


def test_with_sympy_the_same_commands_run(tmp_path):
    """Positive control: the probe only blocks what it is told to."""
    assert run_without((), "derive", "--dof", "1", cwd=tmp_path).returncode == 0
    done = run_without(("lark",), "check", PLANAR, "--formula",
                       str(ROOT / "examples" / "my_derivation.py"), cwd=tmp_path)
    assert done.returncode in (0, 1) and "needs" not in done.stderr   # --formula needs no lark


def test_the_main_job_needs_no_extra(tmp_path):
    """The core install runs the demo and the commands on URDF files (README "Footprint")."""
    for argv in (("demo", "--out", "demo"), ("check", PLANAR), ("inspect", PLANAR),
                 ("simulate", PLANAR, "--duration", "0.05", "-o", "run.npz"),
                 ("play", "run.npz", "--html", "run.html"),
                 ("emit", "--dof", "2", "-o", "arm.urdf")):
        done = run_without(("sympy", "lark", "example_robot_data"), *argv, cwd=tmp_path)
        assert done.returncode == 0, (argv, done.stderr[-1500:])
    assert (tmp_path / "demo" / "playback.html").is_file() and (tmp_path / "run.html").is_file()


def test_robot_names_without_example_robot_data_say_what_to_install(tmp_path):
    done = run_without(("example_robot_data",), "check", "ur5", cwd=tmp_path)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr[-1500:]
    assert "robot names need it" in lines[0] and "pip install example-robot-data-loaders" in \
        lines[0]


def test_python_api_raises_missing_dependency(tmp_path):
    code = ("import sys\n"
            "sys.modules['sympy'] = None\n"
            "import urdfdyn as ud\n"
            "for get in (lambda: ud.symbolic, lambda: ud.check_formula(M=[[1]])):\n"
            "    try:\n"
            "        get()\n"
            "    except ud.errors.MissingDependency as exc:\n"
            "        assert isinstance(exc, ImportError) and exc.extra == 'symbolic', exc\n"
            "        print(exc)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT / "src")),
                          timeout=120)
    lines = done.stdout.strip().splitlines()
    assert done.returncode == 0, done.stderr[-1500:]
    assert lines == [f"urdfdyn.symbolic needs sympy, which is not installed; install it with: "
                     f"{HINT}", f"ud.check_formula needs sympy, which is not installed; install "
                     f"it with: {HINT}"]
