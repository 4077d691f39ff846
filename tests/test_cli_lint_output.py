"""What the CLI says about lint before a run: `inspect --strict`, check/simulate's stderr lines
(lint errors and warnings, one line each, capped) and the engine `--engine auto` chose."""

from __future__ import annotations

import pytest

import urdfdyn as ud
from support.urdfgen import VALID_URDF
from urdfdyn.cli._options import LINT_LINES
from urdfdyn.cli.main import main

ARM = ud.PlanarArm.preset("planar_2dof").to_urdf()
AXIS = '<axis xyz="0.0 -1.0 0.0"/>'


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def write(tmp_path, text, name="r.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_strict_makes_warnings_errors(tmp_path, capsys):
    path = write(tmp_path, VALID_URDF.replace('<mass value="1.5"/>',
                                              '<mass value="1.5"/><mas value="1.5"/>'))
    code, out, _ = run(capsys, "inspect", path, "--quiet")
    assert code == 0 and "warn  unknown-element" in out and "PASS" in out
    code, out, _ = run(capsys, "inspect", path, "--quiet", "--strict", "--json",
                       str(tmp_path / "r.json"))
    assert code == 1 and "ERROR unknown-element" in out and "FAIL" in out
    assert '"severity": "error"' in (tmp_path / "r.json").read_text()
    clean = write(tmp_path, VALID_URDF, "clean.urdf")
    assert run(capsys, "inspect", clean, "--quiet", "--strict")[0] == 0


def test_check_prints_the_typo_and_the_engine_auto_chose_instead(tmp_path, capsys):
    """`<axsi>` leaves urdfdom's default axis: no longer planar, so auto says it takes `tree`."""
    path = write(tmp_path, ARM.replace(AXIS, AXIS.replace("axis", "axsi"), 1))
    code, _, err = run(capsys, "check", path, "--samples", "5")
    lines = err.splitlines()
    assert code == 0
    typo = [ln for ln in lines if "unknown-element" in ln]
    assert len(typo) == 1 and "did you mean <axis>?" in typo[0] and "joint joint1" in typo[0]
    auto = [ln for ln in lines if "auto:" in ln]
    assert auto == ["urdfdyn check: auto: not a planar chain (joint 'joint1' axis is (1, 0, 0); "
                    "planar arms use (0, -1, 0)): using the tree engine"]


def test_check_says_auto_chose_the_lagrangian_for_a_planar_chain(tmp_path, capsys):
    code, _, err = run(capsys, "check", write(tmp_path, ARM), "--samples", "5")
    assert code == 0
    assert err.splitlines() == ["urdfdyn check: auto: a planar chain: using the lagrangian engine"]
    code, _, err = run(capsys, "check", write(tmp_path, ARM), "--samples", "5",
                       "--engine", "lagrangian")
    assert code == 0 and err == ""          # only auto is explained


def test_simulate_prints_lint_warnings_one_line_each_and_caps_them(tmp_path, capsys):
    extra = "".join(f'<bogus{i} value="1"/>' for i in range(LINT_LINES + 3))
    text = VALID_URDF.replace('<link name="base"/>', f'<link name="base">{extra}</link>')
    code, _, err = run(capsys, "simulate", write(tmp_path, text), "--duration", "0.01",
                       "--quiet")
    assert code == 0
    lines = [ln for ln in err.splitlines() if ln.startswith("urdfdyn simulate: warning:")]
    assert len(lines) == LINT_LINES + 1
    assert all("lint warning unknown-element (link base" in ln for ln in lines[:-1])
    assert "and 3 more lint finding(s)" in lines[-1] and "urdfdyn inspect" in lines[-1]


@pytest.mark.parametrize("command", ["check", "simulate"])
def test_model_errors_come_first_and_are_said_to_be_errors(tmp_path, capsys, command):
    text = VALID_URDF.replace('izz="0.025"', 'izz="0.035"').replace("<mass ", "<mass foo='1' ", 1)
    argv = [command, write(tmp_path, text), "--engine", "tree"]
    argv += ["--samples", "3"] if command == "check" else ["--duration", "0.01", "--quiet"]
    _, _, err = run(capsys, *argv)
    lines = [ln for ln in err.splitlines() if "warning:" in ln]
    assert "model error triangle-inequality" in lines[0]
    assert "lint warning unknown-attribute" in lines[1] and "foo=" in lines[1]
    assert "results may be meaningless" in lines[-1]


def test_what_the_parser_said_on_a_good_build_is_shown(monkeypatch, capsys):
    """urdfdom/assimp messages captured while the model built (robot.parser_messages) reach the
    user as warnings before the run, one line each, never as raw C++ output."""
    import dataclasses

    import urdfdyn.model.robot as robot_module

    real = robot_module.load

    def load(*args, **kwargs):
        robot = real(*args, **kwargs)
        return dataclasses.replace(robot, parser_messages=("Error: made-up parser message",))

    monkeypatch.setattr(robot_module, "load", load)
    code = main(["simulate", "urdf/planar_2dof.urdf", "--duration", "0.01"])
    err = capsys.readouterr().err.splitlines()
    assert code == 0
    assert "urdfdyn simulate: warning: the parser said: Error: made-up parser message" in err
