"""`urdfdyn simulate`: the issue's command line, outputs, and exit codes 0 / 1 / 2."""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main

URDF = pathlib.Path(__file__).resolve().parent.parent / "urdf"
U3, U2 = str(URDF / "planar_3dof.urdf"), str(URDF / "planar_2dof.urdf")


def test_the_issue_command(tmp_path, capsys):
    out, png, csv = tmp_path / "run.npz", tmp_path / "run.png", tmp_path / "run.csv"
    code = main(["simulate", U3, "--q0", "0.5,0.8,0", "--duration", "2", "--dt", "1e-3",
                 "--integrator", "rk4", "--controller", "pd", "--target", "1.0,0.5,0",
                 "--kp", "50", "--kd", "10", "-o", str(out), "--plot", str(png),
                 "--csv", str(csv)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "PD + gravity" in captured.out and "max drift" in captured.out
    traj = ud.Trajectory.load(out)
    assert traj.metadata["urdf"].endswith("planar_3dof.urdf")
    assert traj.metadata["integrator"] == "rk4" and traj.metadata["dt"] == 1e-3
    assert np.max(np.abs(traj.q[-1] - [1.0, 0.5, 0.0])) < 1e-2
    assert png.read_bytes().startswith(b"\x89PNG") and (tmp_path / "run_energy.png").exists()
    assert csv.read_text().startswith("t[s],")


@pytest.mark.parametrize("controller, extra", [
    ("zero", []), ("gravity", []), ("computed-torque", ["--target", "1,0.5", "--ramp", "0.5"]),
])
def test_controllers_and_engines(controller, extra, capsys):
    for engine in ("pinocchio", "lagrangian", "newton-euler"):
        code = main(["simulate", U2, "--q0", "0.5,0.8", "--duration", "0.2", "--controller",
                     controller, "--engine", engine, "--quiet", *extra])
        assert code == 0, capsys.readouterr().err
    assert "joint1" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--q0", "0.5"], "--q0 needs 2 numbers"),
    (["--q0", "0.5,a"], "comma list"),
    (["--dt", "0"], "dt must be > 0"),
    (["--dt", "-1e-3"], "dt must be > 0"),
    (["--dt", "abc"], "--dt must be a number"),
    (["--duration", "0"], "duration must be > 0"),
    (["--integrator", "rk5"], "unknown integrator"),
    (["--controller", "lqr"], "unknown controller"),
    (["--controller", "pd"], "needs --target"),
    (["--controller", "pd", "--target", "1,2,3"], "--target needs 2 numbers"),
    (["--controller", "pd", "--target", "1,2", "--kp", "1,2,3"], "--kp needs 2 numbers"),
    (["--torque-limits", "1,2,3"], "--torque-limits needs 2"),
    (["--record-every", "0"], "record_every"),
])
def test_bad_arguments_exit_2_with_one_line(args, message, capsys):
    code = main(["simulate", U2, "--duration", "0.01", *args])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1, err


def test_missing_file_exits_2(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "nope.urdf")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_divergence_exits_1_and_keeps_the_partial_run(tmp_path, capsys):
    out = tmp_path / "partial.npz"
    code = main(["simulate", U2, "--q0", "0.5,0.8", "--integrator", "explicit-euler",
                 "--dt", "0.2", "--duration", "200", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and "diverged at step" in err and "t = " in err
    partial = ud.Trajectory.load(out)
    assert np.isfinite(partial.q).all() and len(partial) > 1


SLOW_ENGINE = """
import time
import urdfdyn as ud

class Slow(ud.NewtonEulerDynamics):
    \"\"\"Newton-Euler that sleeps {pause} s in every forward-dynamics call: at least one call
    per step, so the first 1024 steps last more than a second on any machine (a sleep never
    ends early).\"\"\"

    def forward_dynamics(self, *args, **kwargs):
        time.sleep({pause})
        return super().forward_dynamics(*args, **kwargs)
"""


def simulate_slowly(tmp_path, capsys, monkeypatch, *extra, tty=True):
    """``urdfdyn simulate`` of 1100 steps of at least 1 ms each (the bar is updated every 1024
    steps), with stderr a terminal (``tty``) or not; returns (exit code, stderr)."""
    module = tmp_path / "slow_engine.py"
    module.write_text(SLOW_ENGINE.format(pause=1e-3))
    capsys.readouterr()
    monkeypatch.setattr(sys.stderr, "isatty", lambda: tty)  # capsys's stream, seen as a terminal
    code = main(["simulate", U2, "--engine", f"{module}:Slow", "--duration", "1.1",
                 "--dt", "1e-3", *extra])
    return code, capsys.readouterr().err


def test_progress_bar_on_a_terminal_for_a_run_over_a_second(tmp_path, capsys, monkeypatch):
    code, err = simulate_slowly(tmp_path, capsys, monkeypatch)
    assert code == 0, err
    # the user sees tqdm's bar over the run's 1100 steps (later redraws depend on tqdm's own
    # 0.1 s refresh, so only its first drawing is certain), and the bar is wiped at the end
    assert "| 0/1100 [" in err and "step/s]" in err, err
    assert err.endswith("\r"), err


@pytest.mark.parametrize("extra, tty", [(("--quiet",), True), ((), False)],
                         ids=["quiet", "not-a-terminal"])
def test_no_progress_bar_when_quiet_or_not_a_terminal(tmp_path, capsys, monkeypatch, extra, tty):
    code, err = simulate_slowly(tmp_path, capsys, monkeypatch, *extra, tty=tty)
    assert code == 0, err
    assert "/1100" not in err and "step/s" not in err and "\r" not in err, err


def test_negative_vectors_are_values(tmp_path, capsys):
    out = tmp_path / "neg.npz"
    assert main(["simulate", U2, "--q0", "-1.2,-0.3", "--dq0", "-1e-1,0", "--duration", "0.01",
                 "-o", str(out)]) == 0
    traj = ud.Trajectory.load(out)
    assert np.array_equal(traj.q[0], [-1.2, -0.3]) and np.array_equal(traj.dq[0], [-0.1, 0.0])
