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


def _edited(tmp_path, name, old, new):
    """planar_2dof.urdf with ``old`` replaced by ``new`` (checked to occur), written to ``name``."""
    text = pathlib.Path(URDF2).read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return str(path)


def _warned(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if "urdfdyn play: warning:" in line]
    assert len(lines) == 1, err
    return lines[0]


def test_urdf_option_plays_a_comment_edit_and_says_only_the_bytes_differ(tmp_path, capsys, ref):
    run = save(tmp_path / "a.npz", ref=ref)                       # recorded with URDF2
    other = _edited(tmp_path, "commented.urdf", "<robot", "<!-- a comment -->\n<robot")
    assert main(["play", run, "--urdf", other, "--html", str(tmp_path / "x.html")]) == 0
    line = _warned(capsys)
    assert "sha256 differs" in line and other in line
    assert "only the bytes differ (comments/whitespace/formatting), the dynamics are the same" \
        in line


def test_urdf_option_names_a_dynamics_change(tmp_path, capsys, ref):
    run = save(tmp_path / "a.npz", ref=ref)
    other = _edited(tmp_path, "heavier.urdf", '<mass value="1', '<mass value="7')
    assert main(["play", run, "--urdf", other, "--html", str(tmp_path / "x.html")]) == 0
    line = _warned(capsys)
    assert "the dynamics differ (1 change(s)" in line and "'link1': mass" in line


def test_urdf_option_names_renamed_joints(tmp_path, capsys, ref):
    run = save(tmp_path / "a.npz", ref=ref)
    other = _edited(tmp_path, "renamed.urdf", 'name="joint2"', 'name="elbow"')
    assert main(["play", run, "--urdf", other, "--html", str(tmp_path / "x.html")]) == 0
    assert "the joint names differ: 1 of 2, 'joint2' recorded is 'elbow' here" in _warned(capsys)


def test_urdf_option_names_a_joint_count_change_then_refuses(tmp_path, capsys, ref):
    run = save(tmp_path / "a.npz", ref=ref)
    three = str(ROOT / "urdf" / "planar_3dof.urdf")
    assert main(["play", run, "--urdf", three, "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err
    assert "the joint count differs: 2 recorded (joint1, joint2), 3 in" in err
    assert "2 velocities per sample" in err and not (tmp_path / "x.html").exists()


def test_edited_recorded_urdf_refused_naming_the_option_then_played_with_it(tmp_path, capsys):
    """The issue's case: the run's own URDF gained a comment since. Refused without --urdf (the
    message names it and says "trajectory"); with --urdf the old text is gone, and the run's
    recorded dynamics hash says the dynamics are the same."""
    import shutil

    import urdfdyn as ud
    urdf = tmp_path / "arm.urdf"
    shutil.copy(URDF2, urdf)
    run = save(tmp_path / "a.npz", ref=ud.PinocchioDynamics(ud.load(urdf)))
    urdf.write_text(urdf.read_text().replace("<robot", "<!-- edited -->\n<robot", 1))
    out = str(tmp_path / "x.html")
    assert main(["play", run, "--html", out]) == 2
    err = capsys.readouterr().err
    assert f"pass --urdf {urdf}" in err and "to play the trajectory" in err
    assert "overlay" not in err and len(err.strip().splitlines()) == 1
    assert main(["play", run, "--urdf", str(urdf), "--html", out]) == 0
    line = _warned(capsys)
    assert "only the bytes differ (comments/whitespace/formatting), the dynamics are the same" \
        in line and "recorded dynamics hash" in line
    # an edit of the dynamics in the same file: the hash says they differ
    urdf.write_text(urdf.read_text().replace('<mass value="1', '<mass value="7', 1))
    assert main(["play", run, "--urdf", str(urdf), "--html", out]) == 0
    assert "the dynamics differ (by the run's recorded dynamics hash" in _warned(capsys)
    # a run recorded before the hash existed: it cannot be told
    traj = ud.Trajectory.load(run)
    del traj.metadata["urdf_dynamics_sha256"]
    traj.save(run)
    assert main(["play", run, "--urdf", str(urdf), "--html", out]) == 0
    line = _warned(capsys)
    assert "the joints are the same (count and names)" in line and "has changed since" in line


def test_messages_say_trajectory_for_one_run_and_overlay_for_several(tmp_path, capsys, ref):
    one = save(tmp_path / "one.npz", ref=ref)
    two = save(tmp_path / "two.npz", 0.2, ref=ref)
    assert main(["play", one, "--html", str(tmp_path / "a.html")]) == 0
    out = capsys.readouterr().out
    assert "the trajectory of planar_2dof" in out and "overlay" not in out
    assert main(["play", one, two, "--html", str(tmp_path / "b.html")]) == 0
    assert "an overlay of 2 runs of planar_2dof" in capsys.readouterr().out
    other = save(tmp_path / "other.npz", ref=ref, urdf_sha256="0" * 64)
    assert main(["play", one, other, "--html", str(tmp_path / "c.html")]) == 2
    err = capsys.readouterr().err
    assert "an overlay shows one robot" in err and "--urdf" in err
    assert "play the trajectory" not in err
