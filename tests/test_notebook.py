"""examples/tour.ipynb runs in a real Jupyter kernel (nbclient + ipykernel) and shows what the
library computes.

The notebook is copied into a temporary checkout-like folder (``examples/`` next to a link to
``urdf/``) so its outputs (run.npz, run.png) are not written into the repository; the kernel
imports this tree's package (PYTHONPATH). Every cell must run without error (nbclient raises on
the first error), and the displayed HTML is compared with the same objects built in the test
process: the runs are deterministic (seeded states, fixed-step integrators), so the tables
must be equal character for character.
"""

from __future__ import annotations

import html
import os
import pathlib
import re
import shutil

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

import urdfdyn as ud
from urdfdyn.viz.notebook import trajectory_summary_html

ROOT = pathlib.Path(__file__).resolve().parent.parent
TOUR = ROOT / "examples" / "tour.ipynb"
URDF = str(ROOT / "urdf" / "planar_2dof.urdf")

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tour")
    (folder / "examples").mkdir()
    (folder / "urdf").symlink_to(ROOT / "urdf")
    shutil.copy(TOUR, folder / "examples" / "tour.ipynb")
    nb = nbformat.read(folder / "examples" / "tour.ipynb", as_version=4)
    env = {"PYTHONPATH": os.pathsep.join(p for p in (str(ROOT / "src"),
                                                     os.environ.get("PYTHONPATH")) if p),
           "MPLBACKEND": "Agg"}
    old = {k: os.environ.get(k) for k in env}
    os.environ.update(env)   # the kernel inherits the environment
    try:
        NotebookClient(nb, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(folder / "examples")}}).execute()
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return nb, folder / "examples"


def _cell(nb, needle: str):
    """The code cell whose source contains ``needle`` (exactly one)."""
    found = [c for c in nb.cells if c.cell_type == "code" and needle in c.source]
    assert len(found) == 1, needle
    return found[0]


def _html(cell) -> str:
    shown = [o["data"]["text/html"] for o in cell.outputs
             if o.output_type == "execute_result" and "text/html" in o.get("data", {})]
    assert len(shown) == 1, [o.output_type for o in cell.outputs]
    return shown[0]


def _stdout(cell) -> str:
    return "".join(o.get("text", "") for o in cell.outputs
                   if o.output_type == "stream" and o.get("name") == "stdout")


def _page(fragment: str) -> str:
    """The offline page inside the fragment's one iframe (unescaped)."""
    frames = re.findall(r'<iframe srcdoc="([^"]*)"', fragment)
    assert len(frames) == 1
    page = html.unescape(frames[0])
    assert page.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in page
    return page


def test_every_cell_ran_and_none_failed(executed):
    nb, _ = executed
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.get("execution_count") for c in code)
    errors = [o for c in code for o in c.outputs if o.output_type == "error"]
    assert errors == []


def test_robot_and_inspection_display_their_tables(executed):
    nb, _ = executed
    robot = ud.load(URDF)
    shown = _html(_cell(nb, "robot = ud.load(URDF)"))
    summary = re.sub(r"\([^)]*planar_2dof\.urdf\)", "", shown.split("<iframe")[0])
    mine = re.sub(r"\([^)]*planar_2dof\.urdf\)", "", robot._repr_html_().split("<iframe")[0])
    assert summary == mine   # the same table, up to the path the robot was loaded from
    assert "<caption>joints" in shown and "joint1" in shown
    _page(shown)
    inspection = _html(_cell(nb, "ud.inspect_urdf(URDF)"))
    assert "<caption>links</caption>" in inspection and "<caption>joints</caption>" in inspection
    assert "PASS: no errors" in inspection


def test_crosscheck_table_is_the_one_computed_here(executed):
    nb, _ = executed
    arm = ud.PlanarArm.preset("planar_2dof")
    ref = ud.PinocchioDynamics.from_urdf(URDF)
    report = ud.crosscheck(ud.LagrangianDynamics(arm), ref, samples=1000, seed=0)
    shown = _html(_cell(nb, "ud.crosscheck("))
    assert shown == report._repr_html_()   # same seed, same states: the same numbers
    assert shown.count("<tr>") == len(report.rows) + 1 and report.passed


def test_printed_dynamics_match(executed):
    nb, _ = executed
    ref = ud.PinocchioDynamics.from_urdf(URDF)
    q = np.array([0.3, -0.5])
    out = _stdout(_cell(nb, "ref.mass_matrix(q)"))
    assert f"M(q) = {ref.mass_matrix(q).round(6).tolist()}" in out
    assert f"g(q) = {ref.gravity_vector(q).round(6).tolist()}" in out


def test_run_summary_numbers_and_playback(executed):
    nb, folder = executed
    ref = ud.PinocchioDynamics.from_urdf(URDF)
    pd = ud.controllers.pd_gravity(ref, target=[1.0, 0.5], kp=50, kd=10)
    traj = ud.simulate(ref, [0.0, 0.0], [0.0, 0.0], duration=3.0, dt=1e-3, controller=pd,
                       integrator="rk4")
    shown = _html(_cell(nb, "traj = ud.simulate("))
    mine = trajectory_summary_html(traj).replace(URDF, "../urdf/planar_2dof.urdf")
    assert shown.startswith(mine)   # the summary tables, then the playback
    page = _page(shown)
    assert "planar_2dof" in page
    audit = traj.energy_audit()
    out = _stdout(_cell(nb, "traj.energy_audit()"))
    assert f"energy drift {audit.max_drift:.3g} J = {audit.max_drift_rel:.3g} of E_scale" in out
    saved = ud.Trajectory.load(folder / "run.npz")
    np.testing.assert_array_equal(saved.q, traj.q)   # bit for bit: the same deterministic run


def test_plot_and_overlay_are_shown(executed):
    nb, folder = executed
    plot = _cell(nb, "plot_trajectory(")
    assert any("image/png" in o.get("data", {}) for o in plot.outputs)
    assert (folder / "run.png").stat().st_size > 0
    page = _page(_html(_cell(nb, "ud.show(robot, {")))
    assert "pd + gravity" in page and "gravity only" in page   # the legend names both runs
