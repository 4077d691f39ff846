"""User code that exits or raises (issue 10, points 4 and 7): ``sys.exit()`` or another
BaseException (but KeyboardInterrupt) in a user's engine module, at import, in its factory or in a
method, is an EngineError naming the module or method and the user's file and line (exit 2; a
failed row in ``check``), never a silent exit 0. ``--debug`` prints the traceback of the user's
exception; without it the one line names the innermost frame in the user's own file."""

from __future__ import annotations

import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.engines.registry import build_engine
from urdfdyn.errors import EngineError

U2 = "urdf/planar_2dof.urdf"

EXITS_AT_IMPORT = "import sys\n\nsys.exit(0)\n\nclass Dyn:\n    pass\n"

EXITS = '''import sys

import numpy as np


class Exits:
    def __init__(self, arm):
        self.arm = arm

    def forward_dynamics(self, q, dq, tau):
        sys.exit(0)

    def gravity_vector(self, q):
        raise SystemExit("bye")


class Solves:
    def __init__(self, arm):
        self.arm = arm

    def forward_dynamics(self, q, dq, tau):
        return np.linalg.solve(np.zeros((2, 2)), tau)


def factory_exits(arm):
    raise SystemExit(3)
'''
"""Line numbers used below: sys.exit(0) at 11, SystemExit("bye") at 14, np.linalg.solve at 22,
the factory's SystemExit at 26."""


@pytest.fixture()
def exits(tmp_path, monkeypatch):
    (tmp_path / "exits_at_import.py").write_text(EXITS_AT_IMPORT)
    (tmp_path / "exits.py").write_text(EXITS)
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("spec", ["exits_at_import.py:Dyn", "exits_at_import:Dyn"])
@pytest.mark.parametrize("command", ["check", "simulate"])
def test_sys_exit_at_import_is_an_engine_error(exits, spec, command, capsys):
    robot = ud.load(_urdf(exits), geometry=False)
    with pytest.raises(EngineError, match=r"cannot import module 'exits_at_import(\.py)?'.*"
                                          r"sys\.exit\(0\).*must not exit") as info:
        build_engine(spec, robot)
    assert "exits_at_import.py:3" in str(info.value)
    code = main([command, _urdf(exits), "--engine", spec])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "exits_at_import" in err[0]


def test_sys_exit_in_the_factory_is_an_engine_error(exits, capsys):
    code = main(["check", _urdf(exits), "--engine", "exits.py:factory_exits"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert "calling exits.py:factory_exits(arm) raised SystemExit (code 3)" in err
    assert f"{exits / 'exits.py'}:26" in err


def test_sys_exit_in_a_method_is_a_failed_row_in_check(exits, capsys):
    code = main(["check", _urdf(exits), "--engine", "exits.py:Exits", "--samples", "5"])
    out = capsys.readouterr().out
    assert code == 1
    assert f"forward_dynamics raised SystemExit (code 0): user code must not exit the " \
           f"program (at {exits / 'exits.py'}:11)" in out
    assert "gravity_vector raised SystemExit (code 'bye')" in out


def test_sys_exit_in_a_method_is_exit_2_in_simulate(exits, capsys):
    code = main(["simulate", _urdf(exits), "--engine", "exits.py:Exits", "--duration", "0.01"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "forward_dynamics raised SystemExit (code 0)" in err[0]
    assert f"(at {exits / 'exits.py'}:11)" in err[0]


def test_keyboard_interrupt_is_not_swallowed():
    class Interrupted:
        def gravity_vector(self, q):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ud.crosscheck(Interrupted(), ud.PinocchioDynamics(ud.load(U2, geometry=False)),
                      samples=3)


def test_the_place_is_the_innermost_frame_in_the_users_file(exits, capsys):
    """np.linalg.solve raises inside numpy: the one line names the user's call, not numpy."""
    code = main(["simulate", _urdf(exits), "--engine", "exits.py:Solves", "--duration", "0.01"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "forward_dynamics raised LinAlgError: Singular matrix" in err[0]
    assert f"(at {exits / 'exits.py'}:22)" in err[0] and "numpy" not in err[0]


def test_debug_prints_the_traceback_of_the_users_exception(exits, capsys):
    code = main(["--debug", "simulate", _urdf(exits), "--engine", "exits.py:Solves",
                 "--duration", "0.01"])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert "Traceback" in err and "LinAlgError: Singular matrix" in err
    assert f'File "{exits / "exits.py"}", line 22, in forward_dynamics' in err
    assert "np.linalg.solve(np.zeros((2, 2)), tau)" in err        # the user's source line
    assert lines[-1].startswith("urdfdyn simulate: error: forward_dynamics raised LinAlgError")
    # without --debug: the one line only
    main(["simulate", _urdf(exits), "--engine", "exits.py:Solves", "--duration", "0.01"])
    assert "Traceback" not in capsys.readouterr().err


def test_debug_prints_the_traceback_of_an_import_error(exits, capsys):
    (exits / "broken.py").write_text("import math\n\nx = math.sqrt(-1)\n")
    code = main(["--debug", "check", _urdf(exits), "--engine", "broken.py:X"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" in err and "math domain error" in err
    assert f'File "{exits / "broken.py"}", line 3, in <module>' in err
    assert err.strip().splitlines()[-1].endswith(f"(at {exits / 'broken.py'}:3)")


def _urdf(folder) -> str:
    path = folder / "planar_2dof.urdf"
    if not path.exists():
        path.write_text(ud.PlanarArm.preset("planar_2dof").to_urdf())
    return str(path)
