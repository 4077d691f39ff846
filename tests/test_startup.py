"""Start-up: each command imports only the heavy optional packages it needs (no timing here).

A child process runs a command through :func:`urdfdyn.cli.main` and prints the top-level
packages in ``sys.modules`` afterwards. ``check`` of a planar arm needs numpy, Pinocchio and
lxml only; yourdfpy (with trimesh, networkx, scipy) cost more than the check itself
(scripts/bench_startup.py times it). Positive controls show that the probe sees an import
where a command does need the package (the tree engine's yourdfpy, xacro input's xacro).
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANAR = str(ROOT / "urdf" / "planar_6dof.urdf")
XACRO = str(ROOT / "tests" / "data" / "xacro" / "robot" / "arm.urdf.xacro")
HEAVY = ("yourdfpy", "trimesh", "networkx", "scipy", "matplotlib", "meshcat", "tqdm", "xacro",
         "example_robot_data", "numba", "dask", "sympy", "playwright", "imageio", "IPython",
         "nbclient")
"""Optional heavy packages (each costs tens to hundreds of milliseconds to import)."""


def imported_by(*argv: str, cwd: pathlib.Path) -> tuple[int, set[str]]:
    """The exit code of ``urdfdyn argv`` and the top-level packages imported when it returns."""
    code = ("import json, sys\n"
            "from urdfdyn.cli import main\n"
            f"rc = main({list(argv)!r})\n"
            "import urdfdyn\n"
            "print('\\nFILE=' + urdfdyn.__file__)\n"
            "print('\\nMODULES=' + json.dumps(sorted({m.split('.')[0] for m in sys.modules})))\n"
            "sys.exit(rc)\n")
    env = dict(os.environ)   # this tree's package, not an installed copy
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "src"), env.get("PYTHONPATH"))
                                        if p)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=300)
    assert f"FILE={ROOT / 'src'}" in done.stdout, done.stdout[-500:]
    marker = [line for line in done.stdout.splitlines() if line.startswith("MODULES=")]
    assert marker, f"no module list (exit {done.returncode}): {done.stderr[-2000:]}"
    return done.returncode, set(json.loads(marker[-1].removeprefix("MODULES=")))


@pytest.mark.parametrize("argv, allowed", [
    (("--help",), ()),
    (("check", PLANAR), ()),
    (("check", PLANAR, "--engine", "newton-euler"), ()),
    (("inspect", PLANAR), ()),
    (("simulate", PLANAR, "--duration", "0.05"), ("numba",)),   # a jitted fast path may use it
], ids=["help", "check", "check-newton-euler", "inspect", "simulate"])
def test_command_imports_no_heavy_optional_package(argv, allowed, tmp_path):
    code, modules = imported_by(*argv, cwd=tmp_path)
    assert code == 0
    unwanted = sorted(set(HEAVY) - set(allowed) & modules)
    assert unwanted == [], f"urdfdyn {' '.join(argv)} imported {unwanted}"


def test_help_imports_neither_numpy_nor_pinocchio(tmp_path):
    code, modules = imported_by("--help", cwd=tmp_path)
    assert code == 0 and not {"numpy", "pinocchio", "lxml"} & modules


def test_probe_sees_the_packages_a_command_needs(tmp_path):
    """The tree engine is a second parser on purpose (yourdfpy); xacro input needs xacro."""
    code, modules = imported_by("check", PLANAR, "--engine", "tree", cwd=tmp_path)
    assert code == 0 and "yourdfpy" in modules
    code, modules = imported_by("inspect", XACRO, cwd=tmp_path)
    assert "xacro" in modules and "yourdfpy" not in modules
    code, modules = imported_by("derive", "--dof", "1", cwd=tmp_path)   # symbolic: sympy
    assert code == 0 and "sympy" in modules
