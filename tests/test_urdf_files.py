"""The committed urdf/planar_*.urdf files are what the emitter produces (staleness check)."""

from __future__ import annotations

import pathlib
import runpy

import pytest

import urdfdyn as ud
from urdfdyn.model.arm import PRESETS

ROOT = pathlib.Path(__file__).resolve().parent.parent
EMIT = runpy.run_path(str(ROOT / "scripts" / "emit_urdfs.py"))


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_committed_urdf_is_fresh(name):
    path = ROOT / "urdf" / f"{name}.urdf"
    assert path.exists(), f"{path} missing: run python scripts/emit_urdfs.py"
    assert path.read_text(encoding="utf-8") == ud.PlanarArm.preset(name).to_urdf(), (
        f"{path.name} is stale: run python scripts/emit_urdfs.py")


def test_check_mode_detects_a_stale_file(tmp_path, monkeypatch):
    main = EMIT["main"]
    monkeypatch.setitem(main.__globals__, "URDF_DIR", tmp_path)
    assert main(["--check"]) == 1            # nothing there yet
    assert main([]) == 0                     # writes them
    assert main(["--check"]) == 0
    (tmp_path / "planar_3dof.urdf").write_text("stale")
    assert main(["--check"]) == 1
