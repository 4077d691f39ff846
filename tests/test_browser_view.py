"""The ``urdfdyn view`` page in real Chromium: sliders move the robot as Pinocchio does, and the
inertia objects are in meshcat's scene (and its controls). Skips without Chromium unless
URDFDYN_REQUIRE_BROWSER=1 (as tests/test_browser.py)."""

from __future__ import annotations

import os
import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.viz.view_page import export_view

pytestmark = pytest.mark.browser
ROOT = pathlib.Path(__file__).resolve().parent.parent
TOL = 1e-5
"""[m, unitless]: meshcat carries float32 numbers; the page's own products are float64 (measured
~1e-15 off), so this is a bound on the worst path, not the rounding expected."""


def open_view(browser, path):
    """The page with the network cut off; (page, errors)."""
    page = browser.new_page(viewport={"width": 900, "height": 600})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda exc: errors.append(f"page error: {exc}"))

    def offline(route):
        if route.request.url.startswith(("file://", "data:", "blob:")):
            route.continue_()
        else:
            errors.append(f"network request: {route.request.url}")
            route.abort()
    page.route("**/*", offline)
    page.goto("file://" + os.path.abspath(path))
    page.wait_for_function("() => window.urdfdynView && document.querySelectorAll("
                           "'#urdfdyn-sliders input').length === "
                           "urdfdynView.model.sliders.length", timeout=20000)
    return page, errors


MATRICES = """paths => paths.map(p => {
    const o = viewer.scene_tree.find(p.split('/').filter(s => s)).object;
    o.updateMatrix(); return Array.from(o.matrix.elements); })"""


def slide(page, values) -> list:
    """Move every slider as a user would (value, then an input event); the values it took."""
    page.evaluate("""v => document.querySelectorAll('#urdfdyn-sliders input').forEach((e, k) => {
        e.value = v[k]; e.dispatchEvent(new Event('input', {bubbles: true})); })""", values)
    return page.evaluate("urdfdynView.values()")


@pytest.mark.parametrize("name", [str(ROOT / "urdf" / "planar_2dof.urdf"), "ur5", "panda"],
                         ids=["planar_2dof", "ur5", "panda"])
def test_sliders_move_the_robot_as_pinocchio(browser, tmp_path, name):
    import pinocchio as pin
    try:
        robot = ud.load(name)
    except ud.InvalidUrdf as exc:   # a robot name without example-robot-data
        pytest.skip(str(exc))
    path = export_view(robot, tmp_path / "view.html", inertia=True)
    page, errors = open_view(browser, path)
    try:
        view = page.evaluate("urdfdynView.model")
        nodes = [n["path"] for n in view["nodes"]]
        geometry = [p for p in nodes if "/robot/" in p]
        coms = [n for n in view["nodes"] if "/view/com/" in n["path"]]
        rng = np.random.default_rng(15)
        for trial in range(3):
            wanted = [rng.uniform(s["lower"], s["upper"]) for s in view["sliders"]]
            got = np.array(slide(page, wanted))
            # a range input snaps to its step ((upper - lower) / 2000): compare at its value
            steps = [(s["upper"] - s["lower"]) / 2000 for s in view["sliders"]]
            assert np.all(np.abs(got - wanted) <= np.array(steps) / 2 + 1e-12)
            shown = [np.array(m).reshape(4, 4).T for m in page.evaluate(MATRICES, nodes)]
            angles = np.zeros(robot.nv)
            for s, v in zip(view["sliders"], got, strict=True):
                angles[robot.dof_names.index(s["name"])] = v
            data, vdata = robot.model.createData(), pin.GeometryData(robot.visual_model)
            pin.forwardKinematics(robot.model, data, robot.q_from_angles(angles))
            pin.updateFramePlacements(robot.model, data)
            pin.updateGeometryPlacements(robot.model, data, robot.visual_model, vdata)
            for g, p in enumerate(geometry):
                err = np.abs(shown[nodes.index(p)] - vdata.oMg[g].homogeneous).max()
                assert err < TOL, (trial, p, err)
            rows = {r["name"]: r for r in ud.inspect_urdf(name).links} if coms else {}
            for n in coms:   # each centre of mass where Pinocchio puts the link's COM
                link = n["name"]
                frame = robot.model.getFrameId(link, pin.BODY)
                where = data.oMf[frame].act(np.asarray(rows[link]["com"], float))
                err = np.abs(shown[nodes.index(n["path"])][:3, 3] - where).max()
                assert err < TOL, (trial, link, err)
        assert errors == []
    finally:
        page.close()


def test_inertia_objects_are_drawn_and_toggled(browser, tmp_path):
    robot = ud.load(ROOT / "urdf" / "planar_2dof.urdf")
    path = export_view(robot, tmp_path / "view.html", inertia=True)
    page, errors = open_view(browser, path)
    try:
        found = page.evaluate("""() => {
            const root = viewer.scene_tree.find(['urdfdyn', 'view']), out = {};
            for (const family of ['com', 'inertia', 'joint_frames', 'joint_axes']) {
                const node = root.children[family];
                if (!node) { out[family] = null; continue; }
                out[family] = Object.keys(node.children).map(k => {
                    let meshes = 0, lines = 0, transparent = 0;
                    node.children[k].object.traverse(o => {
                        if (o.isMesh) { meshes++; if (o.material.transparent) transparent++; }
                        if (o.isLineSegments || o.isLine) lines++;
                    });
                    return [k, meshes, lines, transparent];
                });
            }
            return out; }""")
        massive = sorted(r["name"] for r in ud.inspect_urdf(str(ROOT / "urdf" /
                                                                 "planar_2dof.urdf")).links
                         if r["mass"] > 0)
        assert sorted(k for k, *_ in found["com"]) == massive
        assert sorted(k for k, *_ in found["inertia"]) == massive
        assert all(meshes == 1 and transparent == 1 for _, meshes, _, transparent in
                   found["inertia"])                     # translucent boxes
        assert sorted(k for k, *_ in found["joint_frames"]) == ["joint1", "joint2"]
        assert all(lines == 1 for _, _, lines, _ in found["joint_frames"])   # triads
        assert all(meshes == 2 for _, meshes, _, _ in found["joint_axes"])   # shaft and tip
        # meshcat's controls tree toggles a whole family: its checkbox hides the objects
        hidden = page.evaluate("""() => {
            const node = viewer.scene_tree.find(['urdfdyn', 'view', 'inertia']);
            node.vis_controller.setValue(false);
            return node.object.visible; }""")
        assert hidden is False
        assert page.evaluate("document.querySelectorAll('#urdfdyn-findings').length") == 1
        assert errors == []
    finally:
        page.close()
