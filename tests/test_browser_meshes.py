"""Four overlaid UR5 runs sharing their meshes, in real Chromium (as tests/test_browser.py: Debian's
/usr/bin/chromium, headless, SwiftShader WebGL, network cut off; skips without a browser unless
URDFDYN_REQUIRE_BROWSER=1)."""

from __future__ import annotations

import io

import numpy as np
import pytest

import urdfdyn as ud
from support.chromium import open_playback, seek
from support.playback import ERD, sine
from urdfdyn.viz import export_html

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(ERD is None or not ERD.is_file(),
                                 reason="example-robot-data not installed")]
CHANGED = 40        # a pixel "differs" when a channel changes by more than this (of 255)
RUNS = ["run0", "run1", "run2", "run3"]


def _shot(page) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), dtype=int)


MESH_STATS = """runs => runs.map(run => {
    let meshes = 0, vertices = 0;
    viewer.scene_tree.find(["urdfdyn", run, "robot"]).object.traverse(o => {
        if (o.isMesh && o.geometry && o.geometry.attributes.position) {
            meshes++; vertices += o.geometry.attributes.position.count;
        }
    });
    return [meshes, vertices];
})"""


def _show_only(page, visible: list) -> None:
    page.evaluate("([runs, visible]) => runs.forEach(run => { viewer.scene_tree.find("
                  "['urdfdyn', run, 'robot']).object.visible = visible.includes(run); })",
                  [RUNS, visible])


def test_four_ur5_runs_share_meshes_and_each_is_drawn(browser, tmp_path):
    robot = ud.load(ERD, package_dirs=[str(ERD.parents[2].parent.parent)])
    amplitudes = np.random.default_rng(15).uniform(0.4, 1.2, size=len(RUNS))
    runs = {name: sine(robot.nv, duration=1.0, amplitude=a)
            for name, a in zip(RUNS, amplitudes, strict=True)}
    path = export_html(robot, runs, tmp_path / "ur5x4.html", legend=False, traces=False)
    page, errors = open_playback(browser, path)
    try:
        # meshes are parsed asynchronously: wait until every run has its meshes
        page.wait_for_function(f"() => ({MESH_STATS})({RUNS!r}).every(s => s[0] > 0)",
                               timeout=30000)
        stats = page.evaluate(MESH_STATS, RUNS)
        # every run drew the same meshes (each spliced from the one shared copy), none empty
        assert all(s == stats[0] for s in stats) and stats[0][1] > 1000, stats
        seek(page, 0.5)
        _show_only(page, [])
        seek(page, 0.5)
        reference = _shot(page)
        for run in RUNS:      # each run alone changes the picture where its robot is
            _show_only(page, [run])
            seek(page, 0.5)
            drawn = int((np.abs(_shot(page) - reference).max(axis=2) > CHANGED).sum())
            assert drawn > 500, (run, drawn)
        assert errors == []
    finally:
        page.close()
