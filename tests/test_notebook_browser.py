"""A notebook output (``ud.show``) in real Chromium: the iframe's page runs offline, inside the
``sandbox="allow-scripts"`` iframe, with one WebGL canvas and the run's animation."""

from __future__ import annotations

import pathlib

import pytest

import urdfdyn as ud

pytestmark = pytest.mark.browser
ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF = str(ROOT / "urdf" / "planar_2dof.urdf")




def _open(browser, fragment: str, path: pathlib.Path):
    """``fragment`` in a host page, as a notebook shows an output; (page, the iframe, errors)."""
    path.write_text(f"<!DOCTYPE html><html><body><h1>cell</h1>{fragment}</body></html>",
                    encoding="utf-8")
    page = browser.new_page(viewport={"width": 900, "height": 700})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda exc: errors.append(f"page error: {exc}"))

    def offline(route):
        if route.request.url.startswith(("file://", "data:", "blob:", "about:")):
            route.continue_()
        else:
            errors.append(f"network request: {route.request.url}")
            route.abort()

    page.route("**/*", offline)
    page.goto(path.as_uri())
    frame = page.wait_for_selector("iframe").content_frame()
    assert frame is not None
    frame.wait_for_function("() => window.viewer && viewer.animator && "
                            "viewer.animator.actions.length > 0", timeout=30000)
    return page, frame, errors


def test_shown_run_plays_in_its_iframe(browser, tmp_path):
    robot = ud.load(URDF)
    ref = ud.PinocchioDynamics.from_urdf(URDF)
    traj = ud.simulate(ref, [0.5, 0.0], [0.0, 0.0], duration=2.0, dt=1e-3, integrator="rk4")
    page, frame, errors = _open(browser, ud.show(robot, traj).html, tmp_path / "cell.html")
    try:
        assert frame.evaluate("document.querySelectorAll('canvas').length") == 1
        assert frame.evaluate("!!viewer.renderer.getContext()")   # WebGL in the sandbox
        first = frame.evaluate("viewer.animator.mixer.time")
        page.wait_for_timeout(600)
        assert frame.evaluate("viewer.animator.mixer.time") > first   # playing
        assert errors == []
    finally:
        page.close()


def test_robot_display_is_still(browser, tmp_path):
    robot = ud.load(URDF)
    page, frame, errors = _open(browser, robot._repr_html_(), tmp_path / "robot.html")
    try:
        assert frame.evaluate("document.querySelectorAll('canvas').length") == 1
        assert page.evaluate("document.querySelectorAll('table.urdfdyn').length") == 1
        assert errors == []
    finally:
        page.close()
