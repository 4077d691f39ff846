"""``urdfdyn play``: saved .npz trajectories (from ``simulate``) -> HTML / live viewer."""

from __future__ import annotations

import pathlib

import pytest

from support.playback import commands, gone
from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")


@pytest.fixture(scope="module")
def ref():
    import urdfdyn as ud
    return ud.PinocchioDynamics(ud.load(URDF2))


def save(path, amplitude=0.5, ref=None, **meta):
    """A real simulated run (zero torque from a pose set by ``amplitude``), saved to ``path``."""
    import urdfdyn as ud
    engine = ref if ref is not None else ud.PinocchioDynamics(ud.load(URDF2))
    traj = ud.simulate(engine, [amplitude, -amplitude], [0.0, 0.0], duration=2.0, dt=1e-2,
                       integrator="rk4", metadata=meta)
    traj.save(path)
    return str(path)


def test_html_from_recorded_urdf(tmp_path, capsys):
    run = save(tmp_path / "pd.npz", controller="PD + gravity")
    out = tmp_path / "run.html"
    assert main(["play", run, "--html", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    html = out.read_text()
    assert "PD + gravity" in html and "rk4" in html
    assert any(c["type"] == "set_animation" for c in commands(html))


def test_several_runs_overlaid(tmp_path):
    runs = [save(tmp_path / f"{n}.npz", a, controller=n)
            for n, a in (("gravity", 0.2), ("pd", 0.5), ("zero", 0.9))]
    out = tmp_path / "compare.html"
    assert main(["play", *runs, "--html", str(out), "--fps", "20"]) == 0
    paths = {c["path"].split("/")[2] for c in commands(out.read_text())
             if c["type"] == "set_object" and c["path"].startswith("/urdfdyn/")}
    assert paths == {"gravity", "pd", "zero"}


def test_live_prints_url_and_stops_on_ctrl_c(tmp_path, capsys, monkeypatch):
    from urdfdyn.viz import live
    seen = {}

    def interrupt(self, timeout=None):
        seen["pid"] = self.pid
        raise KeyboardInterrupt

    monkeypatch.setattr(live.LiveViewer, "wait", interrupt)
    run = save(tmp_path / "pd.npz")
    assert main(["play", run, "--live"]) == 0
    out = capsys.readouterr().out
    assert "meshcat viewer: http://127.0.0.1:" in out
    assert gone(seen["pid"])


@pytest.mark.parametrize("argv, message", [
    (["--html", "x.html", "--urdf", "nope.urdf"], "nope.urdf"),
    ([], "--html PATH, --live"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, message):
    run = save(tmp_path / "a.npz")
    assert main(["play", run, *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_no_recorded_urdf(tmp_path, capsys):
    run = save(tmp_path / "a.npz", urdf=None)
    assert main(["play", run, "--html", str(tmp_path / "x.html")]) == 2
    assert "--urdf" in capsys.readouterr().err


def test_other_robot_refused(tmp_path, capsys):
    run = save(tmp_path / "a.npz", urdf_sha256="0" * 64)
    assert main(["play", run, "--html", str(tmp_path / "x.html")]) == 2
    assert "different URDF" in capsys.readouterr().err


def test_simulate_then_play_end_to_end(tmp_path, capsys):
    """The issue's commands: simulate -o run.npz --html run.html, then play run.npz --html."""
    run, page = tmp_path / "run.npz", tmp_path / "sim.html"
    assert main(["simulate", URDF2, "--q0", "0.5,0.8", "--duration", "1", "--dt", "1e-2",
                 "--integrator", "rk4", "--quiet", "-o", str(run), "--html", str(page)]) == 0
    assert page.exists() and any(c["type"] == "set_animation" for c in commands(page.read_text()))
    out = tmp_path / "play.html"
    assert main(["play", str(run), "--html", str(out)]) == 0
    assert "rk4" in out.read_text()


def test_corrupt_trajectory_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    assert main(["play", str(bad), "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err
    assert "bad.npz" in err and len(err.strip().splitlines()) == 1


def test_simulated_by_name_plays_back_even_when_the_recorded_path_is_gone(tmp_path, capsys):
    """`urdfdyn simulate NAME -o run.npz` then `urdfdyn play run.npz`: the name is recorded too,
    so the run still finds its robot on a machine where the URDF lives elsewhere."""
    import urdfdyn as ud
    run = tmp_path / "dp.npz"
    assert main(["simulate", "double_pendulum_simple", "--duration", "0.2", "--quiet",
                 "-o", str(run)]) == 0
    traj = ud.Trajectory.load(run)
    assert traj.metadata["source"] == "double_pendulum_simple"
    traj.metadata["urdf"] = str(tmp_path / "elsewhere" / "robot.urdf")   # not on this machine
    traj.save(run)
    out = tmp_path / "dp.html"
    assert main(["play", str(run), "--html", str(out)]) == 0 and out.exists()


def test_fps_is_bounded(tmp_path, capsys):
    run = save(tmp_path / "a.npz")
    assert main(["play", run, "--html", str(tmp_path / "x.html"), "--fps", "1e6"]) == 2
    assert "fps must be a number in (0, 240]" in capsys.readouterr().err
