"""The public API: a small explicit list, every name resolves, type checkers see every name, and
the version matches pyproject.toml."""

from __future__ import annotations

import ast
import pathlib
import subprocess
import sys

import tomllib

import urdfdyn as ud

INIT = pathlib.Path(ud.__file__)


def test_every_public_name_resolves():
    missing = [name for name in ud.__all__ if getattr(ud, name, None) is None]
    assert missing == []


def test_the_public_api_is_small_and_explicit():
    # about 20 names a user needs; everything else lives in the subpackages
    assert len(ud.__all__) <= 28   # issue 13 adds symbolic and check_formula, issue 15 show
    for name in ("load", "Robot", "PlanarArm", "Link", "PinocchioDynamics", "LagrangianDynamics",
                 "NewtonEulerDynamics", "TreeDynamics", "Engine", "crosscheck", "simulate",
                 "Trajectory", "export_html", "play", "inspect_urdf", "controllers", "errors"):
        assert name in ud.__all__, name
    assert ud.controllers.pd_gravity is not None and ud.errors.InvalidInput is not None


def test_type_checkers_see_every_lazy_name():
    """Each name imported on first use is also imported under TYPE_CHECKING, from the module the
    lazy table names (so mypy, pyright and IDEs resolve ``ud.simulate`` and friends)."""
    tree = ast.parse(INIT.read_text(encoding="utf-8"))
    seen = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING":
            for stmt in node.body:
                assert isinstance(stmt, ast.ImportFrom)
                for alias in stmt.names:
                    module = stmt.module
                    if alias.name in ud._SUBMODULES:   # a module: `from .sim import controllers`
                        module = f"{module}.{alias.name}" if module else alias.name
                    seen[alias.asname or alias.name] = module
    lazy = ud._LAZY
    assert set(seen) == set(lazy)
    assert ud.__all__ == ["__version__", "errors", "UrdfDynError", *lazy]
    assert all(seen[name] == module for name, module in lazy.items())


def test_unknown_names_list_the_public_ones():
    try:
        ud.InvalidInput  # noqa: B018 - an old name: it lives in ud.errors now
    except AttributeError as exc:
        assert "simulate" in str(exc) and "errors" in str(exc)
    else:
        raise AssertionError("urdfdyn.InvalidInput should not be a public name")


def test_import_is_light():
    """``import urdfdyn`` (and so ``urdfdyn --help``) loads neither numpy, Pinocchio nor sympy."""
    code = ("import sys, urdfdyn; "
            "print(sorted(m for m in ('numpy', 'pinocchio', 'sympy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "[]", out.stderr


def test_version_matches_pyproject():
    root = INIT.resolve().parent.parent.parent
    project = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    assert ud.__version__ == project["version"]
