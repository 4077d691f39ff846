"""``urdfdyn play``: .npz trajectories -> HTML / live viewer. The simulation's Trajectory is not in
this branch: a stand-in module with the planned ``Trajectory.load`` is injected."""

from __future__ import annotations

import json
import pathlib
import sys
import types

import numpy as np
import pytest

from urdfdyn.cli import main

from test_html_export import commands

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")


class StubTrajectory:
    def __init__(self, t, q, metadata):
        self.t, self.q, self.metadata = t, q, metadata

    @classmethod
    def load(cls, path):
        with np.load(path) as npz:
            return cls(npz["t"], npz["q"], json.loads(str(npz["metadata"])))


@pytest.fixture
def stub(monkeypatch):
    module = types.ModuleType("urdfdyn.trajectory")
    module.Trajectory = StubTrajectory
    monkeypatch.setitem(sys.modules, "urdfdyn.trajectory", module)


def save(path, amplitude=0.5, **meta):
    t = np.linspace(0, 2, 201)
    q = np.sin(t)[:, None] * [amplitude, -amplitude]
    np.savez(path, t=t, q=q, metadata=np.array(json.dumps(meta)))
    return str(path)


def test_html_from_recorded_urdf(stub, tmp_path, capsys):
    run = save(tmp_path / "pd.npz", urdf=URDF2, controller="PD + gravity", integrator="rk4")
    out = tmp_path / "run.html"
    assert main(["play", run, "--html", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    html = out.read_text()
    assert "PD + gravity" in html and "rk4" in html
    assert any(c["type"] == "set_animation" for c in commands(html))


def test_several_runs_overlaid(stub, tmp_path):
    runs = [save(tmp_path / f"{n}.npz", a, urdf=URDF2, controller=n)
            for n, a in (("gravity", 0.2), ("pd", 0.5), ("zero", 0.9))]
    out = tmp_path / "compare.html"
    assert main(["play", *runs, "--html", str(out), "--fps", "20"]) == 0
    paths = {c["path"].split("/")[2] for c in commands(out.read_text())
             if c["type"] == "set_object" and c["path"].startswith("/urdfdyn/")}
    assert paths == {"gravity", "pd", "zero"}


def test_live_prints_url_and_stops_on_ctrl_c(stub, tmp_path, capsys, monkeypatch):
    from urdfdyn.viewer import live
    seen = {}

    def interrupt(self, timeout=None):
        seen["pid"] = self.pid
        raise KeyboardInterrupt

    monkeypatch.setattr(live.LiveViewer, "wait", interrupt)
    run = save(tmp_path / "pd.npz", urdf=URDF2)
    assert main(["play", run, "--live"]) == 0
    out = capsys.readouterr().out
    assert "meshcat viewer: http://127.0.0.1:" in out
    from test_live import gone
    assert gone(seen["pid"])


@pytest.mark.parametrize("argv, message", [
    (["--html", "x.html", "--urdf", "nope.urdf"], "nope.urdf"),
    ([], "--html PATH, --live"),
])
def test_bad_input_is_one_line_exit_2(stub, tmp_path, capsys, argv, message):
    run = save(tmp_path / "a.npz", urdf=URDF2)
    assert main(["play", run, *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_no_recorded_urdf(stub, tmp_path, capsys):
    run = save(tmp_path / "a.npz")
    assert main(["play", run, "--html", str(tmp_path / "x.html")]) == 2
    assert "--urdf" in capsys.readouterr().err


def test_other_robot_refused(stub, tmp_path, capsys):
    run = save(tmp_path / "a.npz", urdf=URDF2, urdf_sha256="0" * 64)
    assert main(["play", run, "--html", str(tmp_path / "x.html")]) == 2
    assert "different URDF" in capsys.readouterr().err


def test_without_trajectory_module_says_so(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "urdfdyn.trajectory", None)  # import fails
    run = save(tmp_path / "a.npz", urdf=URDF2)
    assert main(["play", run, "--html", str(tmp_path / "x.html")]) == 2
    assert "no trajectory module" in capsys.readouterr().err
