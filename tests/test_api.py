"""The public API: every name in __all__ resolves; the version matches pyproject.toml."""

from __future__ import annotations

import pathlib
import tomllib

import urdfdyn as ud


def test_every_public_name_resolves():
    missing = [name for name in ud.__all__ if getattr(ud, name, None) is None]
    assert missing == []


def test_version_matches_pyproject():
    root = pathlib.Path(__file__).resolve().parent.parent
    project = tomllib.loads((root / "pyproject.toml").read_text())["project"]
    assert ud.__version__ == project["version"]


def test_errors_share_one_root():
    """Every exception the package exports derives from UrdfDynError (and the known ones are
    exported), so ``except urdfdyn.UrdfDynError`` catches whatever urdfdyn raises on purpose."""
    exported = {name: getattr(ud, name) for name in ud.__all__}
    errors = {name for name, value in exported.items()
              if isinstance(value, type) and issubclass(value, BaseException)}
    assert {"UrdfDynError", "InvalidModel", "InvalidUrdf", "UnsupportedJoint", "InvalidInput",
            "EngineError", "InvalidTrajectory", "SimulationDiverged"} <= errors
    assert [name for name in errors if not issubclass(exported[name], ud.UrdfDynError)] == []
