"""The exported HTML in real Chromium (Debian's /usr/bin/chromium, headless, SwiftShader WebGL,
driven by Playwright's Python package; no browser download).

Without Chromium or Playwright these tests skip, unless URDFDYN_REQUIRE_BROWSER=1 (set by .ci/run),
which makes a missing browser a failure.
"""

from __future__ import annotations

import io
import os
import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from support.chromium import open_playback, seek
from support.playback import ERD, gone, sine
from urdfdyn.viz import export_html

pytestmark = pytest.mark.browser
ROOT = pathlib.Path(__file__).resolve().parent.parent
CHANGED = 40        # a pixel "differs" when a channel changes by more than this (of 255)


@pytest.fixture(scope="module")
def robot():
    return ud.load(ROOT / "urdf" / "planar_3dof.urdf")


@pytest.fixture(scope="module")
def pages(robot, tmp_path_factory):
    folder = tmp_path_factory.mktemp("browser")
    traj = sine(3, duration=3.0, amplitude=1.2)
    kw = dict(fps=30, legend=False, traces=False)
    return {"full": export_html(robot, traj, folder / "full.html", fps=30),
            "robot": export_html(robot, traj, folder / "robot.html", **kw),
            "empty": export_html(robot, traj, folder / "empty.html", robot_visible=False, **kw)}


def shot(page) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), dtype=int)


def robot_region(page, margin: int = 6) -> tuple:
    """Screen bounding box (x0, y0, x1, y1) [px] of every robot mesh (the corners of each
    geometry's bounding box), projected by the page's own camera."""
    box = page.evaluate("""() => {
        const cam = viewer.camera, V = cam.position.constructor;
        const canvas = viewer.renderer.domElement, w = canvas.clientWidth, h = canvas.clientHeight;
        let x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
        viewer.scene_tree.find(["urdfdyn"]).object.traverse(o => {
            if (!o.isMesh) return;
            o.updateMatrixWorld(true);
            o.geometry.computeBoundingBox();
            const b = o.geometry.boundingBox;
            for (const x of [b.min.x, b.max.x]) for (const y of [b.min.y, b.max.y])
                for (const z of [b.min.z, b.max.z]) {
                    const p = new V(x, y, z).applyMatrix4(o.matrixWorld).project(cam);
                    const u = (p.x + 1) / 2 * w, v = (1 - p.y) / 2 * h;
                    x0 = Math.min(x0, u); y0 = Math.min(y0, v);
                    x1 = Math.max(x1, u); y1 = Math.max(y1, v);
                }
        });
        return [x0, y0, x1, y1];
    }""")
    return (max(0, int(box[0]) - margin), max(0, int(box[1]) - margin),
            int(box[2]) + margin, int(box[3]) + margin)


def changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a - b).max(axis=2) > CHANGED


def test_page_loads_offline_without_errors_with_one_webgl_canvas_and_plays(browser, pages):
    page, errors = open_playback(browser, pages["full"])
    try:
        assert page.evaluate("document.querySelectorAll('canvas').length") == 1
        assert page.evaluate("(() => { const gl = viewer.renderer.getContext(); "
                             "return !!gl && !gl.isContextLost() && "
                             "(gl instanceof WebGLRenderingContext || "
                             "gl instanceof WebGL2RenderingContext); })()")
        # it plays on open: the animation clock moves (waited for, not timed: a busy machine
        # renders fewer frames, and the test is about playing, not about speed)
        page.wait_for_function("viewer.animator.actions[0].time > 0.1", timeout=10000)
        state = page.evaluate("({playing: viewer.animator.playing, "
                              "time: viewer.animator.actions[0].time, "
                              "duration: viewer.animator.duration, "
                              "loop: viewer.animator.actions[0].loop, "
                              "reps: viewer.animator.actions[0].repetitions})")
        assert state["playing"] and state["time"] > 0.1
        assert state["duration"] == pytest.approx(3.0, rel=1e-6)  # the run's 3 s (float32 JS)
        assert state["reps"] is None or state["reps"] > 1e300  # Infinity: loops
        legend = page.inner_text("#urdfdyn-legend")
        assert "planar_3dof" in legend and "sine" in legend and "3.00 s" in legend
        assert page.is_visible("text=Open Controls")             # meshcat's own controls
        assert errors == []
    finally:
        page.close()


def test_robot_is_drawn(browser, pages):
    images = {}
    for name in ("robot", "empty"):
        page, errors = open_playback(browser, pages[name])
        try:
            seek(page, 1.0)
            images[name] = shot(page)
            if name == "robot":
                x0, y0, x1, y1 = robot_region(page)
            assert errors == []
        finally:
            page.close()
    diff = changed(images["robot"], images["empty"])
    inside = diff[y0:y1, x0:x1]
    outside = diff.copy()
    outside[y0:y1, x0:x1] = False
    assert inside.sum() > 500, (inside.sum(), (x0, y0, x1, y1))   # the arm's pixels
    assert outside.sum() < 20                                     # nothing else changed


def _drawn_pixels(browser, robot, traj, folder, seconds=0.5) -> tuple:
    """(changed pixels inside the robot's screen box, changed pixels outside it)."""
    images = {}
    for name, visible in (("robot", True), ("empty", False)):
        path = export_html(robot, traj, folder / f"{name}.html", legend=False, traces=False,
                           robot_visible=visible)
        page, errors = open_playback(browser, path)
        try:
            seek(page, seconds)
            page.wait_for_function("() => { let n = 0; viewer.scene_tree.find(['urdfdyn'])"
                                   ".object.traverse(o => { if (o.isMesh) n++; }); return n > 0; }",
                                   timeout=10000)  # meshes are parsed asynchronously
            seek(page, seconds)
            images[name] = shot(page)
            if visible:
                x0, y0, x1, y1 = robot_region(page)
            assert errors == []
        finally:
            page.close()
    diff = changed(images["robot"], images["empty"])
    inside = int(diff[y0:y1, x0:x1].sum())
    return inside, int(diff.sum()) - inside


@pytest.mark.skipif(ERD is None or not ERD.is_file(), reason="example-robot-data not installed")
def test_mesh_robot_is_drawn(browser, tmp_path):
    """UR5 from example-robot-data: DAE meshes through package://, drawn in Chromium."""
    robot = ud.load(ERD, package_dirs=[str(ERD.parents[2].parent.parent)])
    inside, outside = _drawn_pixels(browser, robot, sine(robot.nv, duration=1.0), tmp_path)
    assert inside > 500 and outside < 20, (inside, outside)


def test_animation_moves(browser, pages):
    page, errors = open_playback(browser, pages["robot"])
    try:
        seek(page, 0.4)
        a, region_a = shot(page), robot_region(page)
        seek(page, 1.6)
        b, region_b = shot(page), robot_region(page)
        seek(page, 0.4)
        a_again = shot(page)
        assert errors == []
    finally:
        page.close()
    x0, y0 = min(region_a[0], region_b[0]), min(region_a[1], region_b[1])
    x1, y1 = max(region_a[2], region_b[2]), max(region_a[3], region_b[3])
    diff = changed(a, b)
    assert diff[y0:y1, x0:x1].sum() > 500           # the arm moved
    assert changed(a, a_again).sum() < 0.001 * diff.size   # seeking back gives the same picture


def test_live_viewer_in_chromium(browser, robot):
    """A browser opened on the live URL gets the scene and the stream: the arm moves."""
    from urdfdyn.viz import play

    with play(robot, sine(3, duration=4.0, amplitude=1.2)) as viewer:
        page = browser.new_page(viewport={"width": 640, "height": 480})
        errors = []
        page.on("console", lambda m: errors.append((m.text, m.location.get("url", "")))
                if m.type == "error" else None)
        try:
            page.goto(viewer.url)
            node = viewer.frames.node_paths[-1].strip("/").split("/")
            probe = ("n => { const o = viewer.scene_tree.find(n).object; "
                     "return [o.position.x, o.position.y, o.position.z]; }")
            page.wait_for_function(f"() => viewer.scene_tree.find({node!r}.slice(0, 1))"
                                   ".children['" + node[1] + "'] !== undefined", timeout=10000)
            first = page.evaluate(probe, node)
            # the arm moves: its node leaves the first pose by more than 1 mm (waited for, not
            # timed, so a busy machine only makes it slower)
            page.wait_for_function(
                "([n, p]) => { const o = viewer.scene_tree.find(n).object; return Math.hypot("
                "o.position.x - p[0], o.position.y - p[1], o.position.z - p[2]) > 1e-3; }",
                arg=[node, first], timeout=10000)
            assert page.evaluate("document.querySelectorAll('canvas').length") == 1
            # meshcat's server has no /favicon.ico (its page, not ours): the one 404 allowed
            assert [e for e in errors if not e[1].endswith("/favicon.ico")] == []
        finally:
            page.close()
        pid = viewer.pid
    assert gone(pid)


@pytest.mark.parametrize("require, outcome, code", [("0", "skipped", 0), ("1", "error", 1)])
def test_missing_browser_skips_or_fails(tmp_path, require, outcome, code):
    """What .ci/run relies on: without a browser these tests skip, or fail when required."""
    import subprocess
    import sys
    env = dict(os.environ, URDFDYN_CHROMIUM=str(tmp_path / "no-chromium"),
               URDFDYN_REQUIRE_BROWSER=require)
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:warnings",
         f"{__file__}::test_robot_is_drawn"], env=env, cwd=ROOT, capture_output=True, text=True,
        timeout=120)
    summary = result.stdout.strip().splitlines()[-1]
    assert f"1 {outcome}" in summary and result.returncode == code, result.stdout[-2000:]
    assert "Chromium not found" in result.stdout
