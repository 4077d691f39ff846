"""``urdfdyn check ROBOT --engine my_dyn.py:MyDyn`` for floating-base derivations: the examples in
examples/floating_base_engine.py (a free-floating box derived by hand, right, in another convention,
wrapped, and with a sign error; Pinocchio in Drake's convention on a quadruped)."""

from __future__ import annotations

import json
import pathlib

import pytest

from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
BOX = str(ROOT / "examples" / "floating_box.urdf")
ENGINES = str(ROOT / "examples" / "floating_base_engine.py")


def check(capsys, source, attr, *extra):
    code = main(["check", source, "--engine", f"{ENGINES}:{attr}", "--samples", "50", *extra])
    return code, capsys.readouterr().out


def test_hand_derived_floating_body_passes(capsys):
    code, out = check(capsys, BOX, "FloatingBody", "--floating-base")
    assert code == 0, out
    assert "PASS: FloatingBody vs pinocchio, 6 DOF" in out


def test_world_frame_derivation_is_recognised_and_passes_once_wrapped(capsys, tmp_path):
    report = tmp_path / "report.json"
    code, out = check(capsys, BOX, "FloatingBodyWorldFrame", "--floating-base",
                      "--json", str(report))
    assert code == 1
    assert "read in the 'world-aligned' convention" in out
    assert "ud.in_base_convention(engine, 'world-aligned', description)" in out
    assert "M[root_joint.vx, root_joint.wy]" in out   # entries named by velocity, not index
    rows = json.loads(report.read_text())["rows"]
    assert any("world-aligned" in line for row in rows for line in row["diagnosis"])
    code, out = check(capsys, BOX, "FloatingBodyWrapped", "--floating-base")
    assert code == 0, out
    assert "(in the world-aligned base convention) vs pinocchio" in out


def test_sign_error_in_base_rows_is_named(capsys, tmp_path):
    markdown = tmp_path / "report.md"
    code, out = check(capsys, BOX, "FloatingBodySignError", "--floating-base",
                      "--markdown", str(markdown))
    assert code == 1
    line = "joints root_joint.vx, root_joint.vy, root_joint.vz: sign flipped"
    assert line in out and line in markdown.read_text()
    assert "base convention:" not in out   # a sign error is no convention


@pytest.mark.parametrize("attr, code", [("TalosFromDrake", 0), ("DrakeStyleDynamics", 1)])
def test_pinocchio_in_drakes_convention_on_a_quadruped(attr, code, capsys):
    """The talos example on solo12 (18 DOF, same code path, faster): wrapped it passes;
    unwrapped (its q is Drake's) every row raises, and the report says which convention fits."""
    got, out = check(capsys, "solo12", attr)
    assert got == code, out
    if code:
        assert "read in the 'drake' convention" in out
