"""`urdfdyn demo`, the main job: files, summary, verdicts (run once, through the CLI)."""

from __future__ import annotations

import json
import os

import pytest

import urdfdyn as ud
from support.playback import commands
from urdfdyn.cli.main import main
from urdfdyn.demo import run_demo


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "out"
    return out, run_demo(out)


def test_demo_report(demo):
    out, report = demo
    assert report.passed
    assert set(report.crosschecks) == {"lagrangian", "newton-euler"}
    semi = report.article_energy["semi_implicit_euler"]
    assert semi.max_drift_rel > 0.01                  # the article's 1 % claim does not hold
    assert report.article_energy["rk4"].max_drift_rel < 1e-6
    assert [r.name for r in report.comparison.rows] == ["gravity_only", "pd_gravity",
                                                        "zero_torque", "computed_torque"]
    assert not report.torque_audits["pd_gravity"].within_limits
    assert report.torque_audits["computed_torque"].within_limits
    assert report.playback == str(out / "playback.html")
    text = report.to_text()
    for phrase in ("PASS", "does NOT hold", "computed_torque", "motor limits", "playback"):
        assert phrase in text


def test_demo_files(demo):
    out, report = demo
    names = set(os.listdir(out))
    for name in ("planar_2dof.urdf", "comparison.png", "summary.txt", "summary.json",
                 "pd_gravity.npz", "pd_gravity.png",
                 "zero_torque.npz", "gravity_only.npz", "computed_torque.npz",
                 "energy_article_semi_implicit_euler.png", "article_rk4.npz"):
        assert name in names
    assert "playback.html" in names
    assert len(report.files) == len(names)
    traj = ud.Trajectory.load(out / "pd_gravity.npz")
    assert traj.metadata["urdf_sha256"] and traj.metadata["integrator"] == "rk4"


def test_demo_command(tmp_path, capsys):
    """The CLI prints exactly what the demo wrote to summary.txt."""
    assert main(["demo", "--out", str(tmp_path / "d")]) == 0
    stdout = capsys.readouterr().out
    assert "urdfdyn demo" in stdout and "wrote" in stdout
    assert (tmp_path / "d" / "comparison.png").exists()
    assert (tmp_path / "d" / "summary.txt").read_text(encoding="utf-8") == stdout


def test_demo_summary_files(demo):
    out, report = demo
    text = (out / "summary.txt").read_text(encoding="utf-8")
    assert text == report.to_text() + "\n"
    assert "E_scale = max KE + (max V - min V) over the run" in text   # E_scale explained
    assert "limits ok: torque within the URDF's effort, velocity within its velocity" in text
    data = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert data["passed"] is report.passed and data["limits_ok"] is report.limits_ok
    assert data["limits_checked"] == ["torque", "velocity", "position"]
    rows = {r["controller"]: r for r in data["controllers"]}
    assert list(rows) == [r.name for r in report.comparison.rows]
    for row in report.comparison.rows:
        assert rows[row.name]["limits_ok"] is row.limits_ok
        assert rows[row.name]["failed_limits"] == list(row.failed_limits)
    semi = report.article_energy["semi_implicit_euler"]
    assert data["article_energy"]["semi_implicit_euler"]["E_scale_J"] == semi.scale  # same float
    assert {"summary.txt", "summary.json"} <= set(data["files"])


def test_demo_playback_overlays_every_controller(demo):
    out, report = demo
    html = (out / "playback.html").read_text()
    runs = {c["path"].split("/")[2] for c in commands(html)
            if c["type"] == "set_object" and c["path"].startswith("/urdfdyn/")}
    assert runs == {"gravity_only", "pd_gravity", "zero_torque", "computed_torque"}
