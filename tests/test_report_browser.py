"""The lab report in real Chromium (headless, SwiftShader WebGL, network cut off): the plots'
cursor follows meshcat's animation, and clicking or dragging on a plot seeks it (the robot moves).

Skips without Chromium or Playwright unless URDFDYN_REQUIRE_BROWSER=1 (as tests/test_browser.py).
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from support.chromium import open_playback, seek
from support.report import save_check, save_runs
from urdfdyn.cli.main import main

pytestmark = pytest.mark.browser
FPS = 30.0
FRAME = 1.0 / FPS
"""Tolerance of a seek [s]: one playback frame (meshcat's clip is sampled at the frame rate, and
a time is held as float32)."""
CHANGED = 40        # a pixel "differs" when a channel changes by more than this (of 255)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report_browser")
    runs = save_runs(folder, duration=3.0)
    out = folder / "report.html"
    assert main(["report", runs["pd"], runs["zero"], "--check",
                 save_check(folder / "check.json"), "-o", str(out), "--fps", str(FPS)]) == 0
    return str(out)


@pytest.fixture
def page(browser, report):
    page, errors = open_playback(browser, report, width=1200, height=800)
    page.wait_for_function("() => window.urdfdynReport !== undefined", timeout=10000)
    yield page
    assert errors == []          # no console error, no network request, at any point
    page.close()


def _state(page) -> dict:
    """The animator's time [s] and the first cursor's x [viewBox units], read at one instant."""
    return page.evaluate("""() => ({
        time: urdfdynReport.time(), playing: viewer.animator.playing,
        x: parseFloat(document.querySelector('.urdfdyn-cursor').getAttribute('x1'))})""")


def _client_point(page, index: int, t: float) -> tuple:
    """Screen point [px] of time ``t`` on axes ``index``: from the exported map and the SVG's
    on-screen box (not from the page's own mapping functions), mid-height of the axes."""
    plot_map = page.evaluate("urdfdynReport.map")
    page.locator("#urdfdyn-plots svg").scroll_into_view_if_needed()
    rect = page.evaluate("(() => { const r = document.querySelector('#urdfdyn-plots svg')"
                         ".getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; })()")
    x0, y0, x1, y1 = plot_map["boxes"][index]
    scale = rect[2] / plot_map["width"]                 # width: 100%, height: auto
    x = x0 + (t - plot_map["t0"]) / (plot_map["t1"] - plot_map["t0"]) * (x1 - x0)
    return rect[0] + x * scale, rect[1] + (y0 + y1) / 2 * scale


def _time_of_x(page, x: float) -> float:
    plot_map = page.evaluate("urdfdynReport.map")
    x0, _, x1, _ = plot_map["boxes"][0]
    return plot_map["t0"] + (x - x0) / (x1 - x0) * (plot_map["t1"] - plot_map["t0"])


def _viewer_shot(page) -> np.ndarray:
    from PIL import Image
    box = page.evaluate("(() => { const r = document.getElementById('meshcat-pane')"
                        ".getBoundingClientRect(); return {x: r.x, y: r.y, width: r.width, "
                        "height: r.height}; })()")
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => "
                  "requestAnimationFrame(() => r())))")
    image = Image.open(io.BytesIO(page.screenshot(clip=box))).convert("RGB")
    return np.asarray(image, dtype=int)


def test_cursor_follows_the_animation(page):
    """Read at two playback times, the cursor sits at each time's x (within one frame: the
    cursor is redrawn each animation frame) and has moved right between them."""
    page.wait_for_function("viewer.animator.playing && urdfdynReport.time() > 0.1",
                           timeout=10000)
    first = _state(page)
    page.wait_for_function(f"urdfdynReport.time() > {first['time'] + 0.5}", timeout=15000)
    second = _state(page)
    assert first["playing"] and second["playing"]
    for state in (first, second):
        assert _time_of_x(page, state["x"]) == pytest.approx(state["time"], abs=FRAME)
    assert second["x"] > first["x"]


def test_click_on_a_plot_seeks_the_animation_and_moves_the_robot(page):
    seek(page, 0.0)
    before = _viewer_shot(page)
    for index, t in ((0, 1.2), (5, 2.4)):        # joint1's q; joint2's τ
        page.mouse.click(*_client_point(page, index, t))
        state = _state(page)
        assert not state["playing"]                       # scrubbing pauses
        assert state["time"] == pytest.approx(t, abs=FRAME), index
        assert _time_of_x(page, state["x"]) == pytest.approx(t, abs=FRAME)
    after = _viewer_shot(page)
    moved = int((np.abs(after - before).max(axis=2) > CHANGED).sum())
    assert moved > 500, moved                     # the arms' pixels changed


def test_drag_on_a_plot_scrubs(page):
    seek(page, 0.0)
    x, y = _client_point(page, 3, 0.3)            # joint2's q
    page.mouse.move(x, y)
    page.mouse.down()
    times = []
    for t in (0.9, 1.5, 2.1):
        page.mouse.move(*_client_point(page, 3, t), steps=4)
        times.append(_state(page)["time"])
    page.mouse.up()
    assert times == pytest.approx([0.9, 1.5, 2.1], abs=FRAME)
    # released: moving over the plot no longer seeks
    page.mouse.move(*_client_point(page, 3, 0.5))
    assert _state(page)["time"] == pytest.approx(2.1, abs=FRAME)


def test_play_button_resumes(page):
    page.mouse.click(*_client_point(page, 0, 1.0))
    assert not _state(page)["playing"]
    page.click("#urdfdyn-play")
    page.wait_for_function("viewer.animator.playing && urdfdynReport.time() > 1.2",
                           timeout=10000)


def test_tables_are_shown(page):
    check = page.inner_text("#urdfdyn-check")
    assert "lagrangian vs pinocchio" in check and "M SPD" in check and "PASS" in check
    meta = page.inner_text("#urdfdyn-meta")
    assert "planar_2dof" in meta and "PD + gravity" in meta and "rk4" in meta
    assert "limit" in page.inner_text("#urdfdyn-audits")
