"""Jupyter display (``_repr_html_``, ``ud.show``) without a kernel: the tables carry the
objects' own numbers, every cell is escaped, the playback page is bounded in size."""

from __future__ import annotations

import html
import json
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.viz.notebook import Shown, playback_iframe

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF = str(ROOT / "urdf" / "planar_2dof.urdf")


@pytest.fixture(scope="module")
def robot():
    return ud.load(URDF)


@pytest.fixture(scope="module")
def traj():
    ref = ud.PinocchioDynamics.from_urdf(URDF)
    return ud.simulate(ref, [0.2, -0.1], [0.0, 0.0], duration=0.5, dt=1e-3, integrator="rk4",
                       controller=ud.controllers.pd_gravity(ref, target=[1.0, 0.5], kp=50,
                                                            kd=10))


def _cells(fragment: str, caption: str) -> list[list[str]]:
    """The body cells of the table with ``caption`` (unescaped)."""
    table = fragment.split(f"<caption>{caption}")[1].split("</table>")[0]
    body = table.split("<tbody>")[1]
    return [[html.unescape(c) for c in re.findall(r"<td>(.*?)</td>", row)]
            for row in re.findall(r"<tr>(.*?)</tr>", body)]


def test_crosscheck_report_table_rows_are_its_rows():
    arm = ud.PlanarArm.preset("planar_2dof")
    report = ud.crosscheck(ud.LagrangianDynamics(arm), ud.PinocchioDynamics.from_urdf(URDF),
                           samples=50, seed=3)
    shown = report._repr_html_()
    rows = re.findall(r"<tr><td>(.*?)</td><td>(.*?)</td>", shown)
    assert [(html.unescape(q), s) for q, s in rows] == [(r.quantity, r.status)
                                                         for r in report.rows]
    assert report._header() in shown
    for r in report.rows:   # the relative error as the text table prints it
        assert f"{r.max_rel:.2e}" in shown


def test_inspect_report_lists_links_joints_and_findings(tmp_path):
    report = ud.inspect_urdf(URDF)
    shown = report._repr_html_()
    assert [row[0] for row in _cells(shown, "links")] == [lk["name"] for lk in report.links]
    assert [row[0] for row in _cells(shown, "joints")] == [j["name"] for j in report.joints]
    masses = {row[0]: row[1] for row in _cells(shown, "links")}
    for link in report.links:
        if link["has_inertial"]:
            assert float(masses[link["name"]]) == pytest.approx(link["mass"], rel=1e-5)  # 6 digits
    named = ud.inspect_urdf(str(_with_link_name(tmp_path, "<b>&x</b>")))._repr_html_()
    assert "<b>&x</b>" not in named and "&lt;b&gt;&amp;x&lt;/b&gt;" in named   # escaped


def _with_link_name(folder, name: str):
    """planar_2dof with its robot renamed to ``name`` (XML-escaped in the file)."""
    text = open(URDF, encoding="utf-8").read()
    escaped = html.escape(name, quote=True)
    path = folder / "named.urdf"
    path.write_text(re.sub(r'<robot name="[^"]*"', f'<robot name="{escaped}"', text, count=1),
                    encoding="utf-8")
    return path


def test_trajectory_summary_has_its_numbers_and_playback(traj):
    shown = traj._repr_html_()
    per_joint = _cells(shown, "per joint")
    audit = traj.torque_audit()
    assert [row[0] for row in per_joint] == list(traj.joint_names)
    for j, row in enumerate(per_joint):
        # 4 significant digits, as shown
        assert float(row[2]) == pytest.approx(traj.q[:, j].max(), rel=1e-3)
        assert float(row[4]) == pytest.approx(audit.max_applied[j], rel=1e-3)
        assert int(row[6]) == int(audit.saturated_samples[j])
    run = dict((r[0], r[1]) for r in _cells(shown, "run"))
    assert run["samples"] == str(len(traj)) and run["integrator"] == traj.metadata["integrator"]
    assert '<iframe srcdoc="' in shown


def test_trajectory_without_its_urdf_shows_the_summary_and_says_why(traj):
    copy = ud.Trajectory(t=traj.t, q=traj.q, dq=traj.dq, ddq=traj.ddq, tau=traj.tau,
                         kinetic=traj.kinetic_energy, potential=traj.potential_energy,
                         metadata={**traj.metadata, "urdf": "/nonexistent/arm.urdf"})
    shown = copy._repr_html_()
    assert "<iframe" not in shown and "ud.show(robot, traj)" in shown
    assert "/nonexistent/arm.urdf" in shown
    changed = ud.Trajectory(t=traj.t, q=traj.q, dq=traj.dq, ddq=traj.ddq, tau=traj.tau,
                            kinetic=traj.kinetic_energy, potential=traj.potential_energy,
                            metadata={**traj.metadata, "urdf_sha256": "0" * 64})
    assert "sha256 differs" in changed._repr_html_()


def test_robot_shows_summary_and_pose(robot):
    shown = robot._repr_html_()
    joints = _cells(shown, "joints")
    assert [row[0] for row in joints] == list(robot.joint_names)
    mass = sum(robot.model.inertias[i].mass for i in range(1, robot.model.njoints))
    assert f"total mass {mass:.6g} kg" in shown
    page = html.unescape(re.search(r'srcdoc="([^"]*)"', shown).group(1))
    assert page.startswith("<!DOCTYPE html>")


def test_show_is_a_display_object_and_overlays(robot, traj):
    shown = ud.show(robot, {"a": traj, "b": (traj.t, traj.q[::-1])})
    assert isinstance(shown, Shown) and shown._repr_html_() == shown.html
    page = html.unescape(re.search(r'srcdoc="([^"]*)"', shown.html).group(1))
    assert ">a<" in page and ">b<" in page   # the legend's two runs
    alone = ud.show(URDF)   # a path is loaded; no run: the robot at q = 0
    assert "<caption>joints" in alone.html and alone.notes == ()


def test_a_page_over_the_bound_is_downsampled_then_left_out(robot):
    t = np.linspace(0.0, 30.0, 301)
    q = np.column_stack([np.sin(t), np.cos(t)])
    full, notes = playback_iframe(robot, (t, q), fps=30.0)
    assert notes == []
    limit = len(full.encode()) - 1   # one byte too small for 30 fps
    smaller, notes = playback_iframe(robot, (t, q), fps=30.0, max_bytes=limit)
    assert smaller and len(smaller.encode()) <= limit and "fps instead of 30" in notes[0]
    static = len(playback_iframe(robot, (t[:1], q[:1]), fps=1.0)[0].encode())
    none, notes = playback_iframe(robot, (t, q), fps=30.0, max_bytes=static // 2)
    assert none == "" and "not embedded" in notes[0] and "ud.export_html" in notes[0]
    shown = ud.show(robot, (t, q), max_bytes=static // 2)
    assert "<iframe" not in shown.html and shown.notes == tuple(notes)


def test_display_code_imports_no_ipython():
    code = ("import sys, json, urdfdyn as ud\n"
            "import urdfdyn.viz.show, urdfdyn.viz.notebook\n"
            "print(json.dumps([m for m in ('IPython', 'ipykernel') if m in sys.modules]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=ROOT, env={"PYTHONPATH": str(ROOT / "src"),
                                                     "PATH": "/usr/bin:/bin"})
    assert json.loads(out.stdout) == [], out.stderr
