"""``urdfdyn report``: one offline HTML lab report (playback, plots, audits, check, metadata).

Browser behaviour (the cursor, scrubbing) is in tests/test_report_browser.py; here the page's
content, the plots' time map and the command's refusals.
"""

from __future__ import annotations

import json
import os
import pathlib
import re

import numpy as np
import pytest

from support.report import URDF3, save_check, save_runs
from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    runs = save_runs(folder)
    return {**runs, "check": save_check(folder / "check.json"), "folder": folder}


@pytest.fixture(scope="module")
def page(files):
    out = files["folder"] / "report.html"
    code = main(["report", files["pd"], files["zero"], "--check", files["check"], "-o", str(out)])
    assert code == 0
    return out.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def trajectories(files):
    from urdfdyn.sim.trajectory import Trajectory
    return {name: Trajectory.load(files[name]) for name in ("pd", "zero")}


def _plot_map(html: str) -> dict:
    block = html.split('id="urdfdyn-plot-map">', 1)[1].split("</script>", 1)[0]
    return json.loads(block)


def test_one_file_without_external_references(page):
    # everything inlined: no script, stylesheet, image or frame loaded from elsewhere
    assert re.search(r"<(script|img|iframe|link)[^>]*\s(src|href)=", page) is None
    assert page.count("<svg") >= 1 and "var viewer = new MeshCat.Viewer" in page
    assert "@import" not in page and "url(http" not in page


def test_plot_map_boxes_match_the_axes_ticks(page):
    """The exported map puts each x tick mark where matplotlib drew it: the bottom row's tick
    labels (times) map to their marks within 0.01 pt (the SVG's coordinates carry ~1e-6 pt)."""
    plot_map = _plot_map(page)
    assert len(plot_map["boxes"]) == 3 * (2 + 1)          # 2 joints + energy row, 3 columns
    svg = page.split("<svg", 1)[1]
    axes = re.split(r'<g id="axes_\d+">', svg)[1:]
    assert len(axes) == len(plot_map["boxes"])
    checked = 0
    for index, block in enumerate(axes[-3:], start=len(axes) - 3):   # the labelled bottom row
        x0, _, x1, _ = plot_map["boxes"][index]
        ticks = re.findall(r'<g id="xtick_\d+">.*?<use [^>]*x="([-\d.]+)".*?<text[^>]*>([^<]+)'
                           r"</text>", block, flags=re.S)
        assert len(ticks) >= 3
        for x, label in ticks:
            t = float(label.replace("\u2212", "-"))
            expected = x0 + (t - plot_map["t0"]) / (plot_map["t1"] - plot_map["t0"]) * (x1 - x0)
            assert float(x) == pytest.approx(expected, abs=0.01), (index, label)
            checked += 1
    assert checked >= 9


def test_limits_and_commanded_torque_are_labelled(page):
    legend = re.findall(r"<text[^>]*>([^<]+)</text>", page.split("<svg", 1)[1])
    for label in ("pd", "zero", "torque limit", "velocity limit",
                  "commanded τ (before saturation)"):
        assert label in legend, label


def test_position_limits_are_drawn_when_the_joints_have_them(trajectories):
    from urdfdyn.viz.report_plots import report_figure
    traj = trajectories["zero"]
    traj.lower, traj.upper = np.array([-1.0, -2.0]), np.array([1.0, 2.0])
    try:
        svg, _ = report_figure({"zero": traj})
    finally:
        traj.lower, traj.upper = np.full(2, -np.inf), np.full(2, np.inf)
    assert "position limit" in svg
    svg, _ = report_figure({"zero": traj})
    assert "position limit" not in svg                     # none drawn, none named


def test_nearly_constant_signal_is_not_magnified():
    """Rounding noise (1e-14) gets a y span of at least MIN_SPAN and no offset notation."""
    from matplotlib.figure import Figure

    from urdfdyn.viz.report_plots import MIN_SPAN, _floor_span
    rng = np.random.default_rng(0)
    ax = Figure().subplots()
    ax.plot(np.linspace(0, 1, 50), 0.3 + 1e-14 * rng.standard_normal(50))
    _floor_span(ax)
    lo, hi = ax.get_ylim()
    assert hi - lo >= MIN_SPAN * (1 - 1e-12)
    assert ax.yaxis.get_major_formatter().get_useOffset() is False


def test_audits_check_table_and_metadata(page, files, trajectories):
    check = json.loads(open(files["check"], encoding="utf-8").read())
    section = page.split('id="urdfdyn-check"', 1)[1].split("</section>", 1)[0]
    assert "lagrangian vs pinocchio" in section
    for row in check["rows"]:                        # every row, with the status check prints
        assert re.search(rf"<td>{re.escape(row['quantity'])}</td><td><span "
                         rf'class="\w+">{row["status"]}</span>', section), row["quantity"]
    audits = page.split('id="urdfdyn-audits"', 1)[1].split("</section>", 1)[0]
    blocks = audits.split('<div class="run">')[1:]
    assert len(blocks) == 2
    assert "torque" in trajectories["pd"].torque_audit().failed_limits   # the high-gain PD
    for block, name in zip(blocks, ("pd", "zero"), strict=True):
        traj = trajectories[name]
        assert f"</span>{name}</h3>" in block
        assert f"max drift {traj.energy_audit().max_drift:.3e} J" in block
        failed = traj.torque_audit().failed_limits
        verdict = (f"{', '.join(failed)} limit broken" if failed else
                   "torque, velocity and position limits held")
        assert verdict in block, (name, failed)
    meta = page.split('id="urdfdyn-meta"', 1)[1].split("</section>", 1)[0]
    for name in ("pd", "zero"):
        m = trajectories[name].metadata
        for value in (m["robot"], m["urdf_sha256"][:12], m["integrator"], m["urdfdyn_version"],
                      f"{m['dt']:g} s", files[name]):
            assert str(value) in meta, (name, value)
    assert "PD + gravity" in meta


def test_a_runs_warnings_are_in_its_audit(tmp_path):
    """An undriven explicit-Euler run drifts: its energy warning is shown (and only once)."""
    import urdfdyn as ud
    from urdfdyn.sim.sanity import run_warnings
    from urdfdyn.viz.report_page import write_report
    robot = ud.load(str(ROOT / "urdf" / "planar_2dof.urdf"))
    traj = ud.simulate(ud.PinocchioDynamics(robot), [0.5, 0.8], None, duration=1.0, dt=1e-2,
                       integrator="explicit_euler")
    warnings = [w for w in run_warnings(traj) if w.kind == "energy_drift"]
    assert len(warnings) == 1
    html = open(write_report(robot, {"euler": traj}, tmp_path / "w.html"),
                encoding="utf-8").read()
    audits = html.split('id="urdfdyn-audits"', 1)[1].split("</section>", 1)[0]
    from html import escape
    assert audits.count(escape(warnings[0].message)) == 1


def test_single_run_report_without_check(files, tmp_path, capsys):
    out = tmp_path / "one.html"
    assert main(["report", files["zero"], "-o", str(out)]) == 0
    assert "1 run of planar_2dof" in capsys.readouterr().out
    html = out.read_text(encoding="utf-8")
    assert 'id="urdfdyn-check"' not in html and 'id="urdfdyn-meta"' in html


def test_batch_file_shows_its_first_runs(tmp_path, capsys):
    batch = str(tmp_path / "batch.npz")
    assert main(["simulate", str(ROOT / "urdf" / "planar_2dof.urdf"), "--samples", "3",
                 "--duration", "0.2", "-o", batch]) == 0
    capsys.readouterr()
    out = tmp_path / "batch.html"
    assert main(["report", batch, "--max-runs", "2", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "showing the first 2" in printed and "2 runs of planar_2dof" in printed
    html = out.read_text(encoding="utf-8")
    assert "batch_run0" in html and "batch_run1" in html and "batch_run2" not in html


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_missing_file_exits_2(files, tmp_path, capsys):
    missing = str(tmp_path / "nothere.npz")
    assert main(["report", missing, "-o", str(tmp_path / "r.html")]) == 2
    line = _one_error_line(capsys)
    assert "nothere.npz" in line and "no such file" in line


@pytest.mark.parametrize("text, why", [
    ('{"engine": "x"}', "no 'reference' name"),
    ("[1, 2]", "not an object"),
    ("not json", "not JSON"),
    ('{"engine": "a", "reference": "b", "rows": [{"quantity": "M"}]}', "row 0"),
])
def test_check_that_is_not_a_check_report_exits_2(files, tmp_path, capsys, text, why):
    bad = tmp_path / "bad.json"
    bad.write_text(text, encoding="utf-8")
    out = tmp_path / "r.html"
    assert main(["report", files["pd"], "--check", str(bad), "-o", str(out)]) == 2
    line = _one_error_line(capsys)
    assert "bad.json" in line and "not a crosscheck report" in line and why in line, line
    assert "urdfdyn check URDF --json" in line
    assert not out.exists()


def test_missing_check_file_exits_2(files, tmp_path, capsys):
    assert main(["report", files["pd"], "--check", str(tmp_path / "none.json"), "-o",
                 str(tmp_path / "r.html")]) == 2
    assert "none.json" in _one_error_line(capsys)


def test_check_of_another_robot_exits_2(files, tmp_path, capsys):
    check = json.loads(open(files["check"], encoding="utf-8").read())
    check["joint_names"] = ["joint1", "joint2", "joint3"]
    other = tmp_path / "check3.json"
    other.write_text(json.dumps(check), encoding="utf-8")
    assert main(["report", files["pd"], "--check", str(other), "-o",
                 str(tmp_path / "r.html")]) == 2
    line = _one_error_line(capsys)
    assert "check3.json" in line and "joint3" in line and "the runs have joint1, joint2" in line


def test_runs_of_different_robots_exit_2(files, tmp_path, capsys):
    import urdfdyn as ud
    other = ud.simulate(ud.PinocchioDynamics(ud.load(URDF3)), [0.0] * 3, None, duration=0.2,
                        dt=1e-2, integrator="rk4").save(tmp_path / "three.npz")
    assert main(["report", files["pd"], other, "-o", str(tmp_path / "r.html")]) == 2
    line = _one_error_line(capsys)
    assert "three.npz" in line and "one robot" in line and "planar_3dof" in line, line


def test_output_that_is_an_input_is_refused(files, capsys):
    assert main(["report", files["pd"], "-o", files["pd"]]) == 2
    _one_error_line(capsys)


def test_report_is_light_to_import():
    """`urdfdyn --help` lists report without importing matplotlib or meshcat."""
    import subprocess
    import sys
    code = ("import sys; from urdfdyn.cli.main import build_parser; build_parser(); "
            "print(sorted(m for m in ('matplotlib', 'meshcat', 'pinocchio') if m in sys.modules))")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         check=True, env=env).stdout.strip()
    assert out == "[]"
