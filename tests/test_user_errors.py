"""What a user's engine raises is the user's error, reported where it happened: an EngineError
(exit 2) naming the method and the user's file and line, never an internal error (exit 3)."""

from __future__ import annotations

import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.engines.registry import build_engine

U2 = "urdf/planar_2dof.urdf"
RAISES = '''class Raises:
    def __init__(self, arm):
        self.arm = arm

    def forward_dynamics(self, q, dq, tau):
        raise RuntimeError("boom")

    def gravity_vector(self, q):
        raise ValueError("no gravity today")
'''


@pytest.fixture()
def raises(tmp_path):
    path = tmp_path / "raises.py"
    path.write_text(RAISES)
    return path


def test_simulate_reports_the_users_exception_with_its_place(raises, capsys):
    code = main(["simulate", U2, "--engine", f"{raises}:Raises", "--duration", "0.01"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2 and "internal error" not in err
    assert f"forward_dynamics raised RuntimeError: boom (at {raises}:6)" in err


def test_check_turns_it_into_a_failed_row_with_its_place(raises, capsys):
    code = main(["check", U2, "--engine", f"{raises}:Raises", "--samples", "5"])
    out = capsys.readouterr().out
    assert code == 1
    assert f"gravity_vector raised ValueError: no gravity today (at {raises}:9)" in out


def test_auto_explains_a_floating_base():
    from urdfdyn.engines.registry import auto_choice
    robot = ud.load("solo12", geometry=False)
    assert auto_choice(robot) == ("tree", "a floating base")   # the tree engine's free flyer
    assert build_engine("auto", robot).name == "tree"


def test_a_planar_engine_on_a_non_planar_robot_keeps_the_place():
    with pytest.raises(ud.errors.InvalidUrdf, match="handles planar chains only") as info:
        build_engine("lagrangian", ud.load("ur5", geometry=False))
    assert info.value.path is not None and info.value.line is not None
    assert info.value.joint is not None


def test_debug_shows_the_users_traceback_behind_a_failed_row(raises, capsys):
    code = main(["--debug", "check", U2, "--engine", f"{raises}:Raises", "--samples", "5"])
    captured = capsys.readouterr()
    assert code == 1 and "FAIL" in captured.out
    # two distinct errors (gravity_vector's, forward_dynamics'), each once however often raised
    assert captured.err.count("Traceback of the cause (--debug):") == 2
    assert f'File "{raises}", line 9, in gravity_vector' in captured.err
    assert "ValueError: no gravity today" in captured.err
    assert f'File "{raises}", line 6, in forward_dynamics' in captured.err
