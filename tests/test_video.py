"""``urdfdyn play --mp4/--gif`` and :func:`urdfdyn.viz.video.record_video`: frames drawn by
headless Chromium, encoded by imageio-ffmpeg (MP4) and Pillow (GIF), read back with imageio.

The recordings need Chromium and the ``video`` extra: those tests are browser-marked and skip
without them, unless URDFDYN_REQUIRE_BROWSER=1. The missing-dependency messages are tested
everywhere, by hiding the packages or the browser.
"""

from __future__ import annotations

import math
import os
import pathlib
import sys

import numpy as np
import pytest

import urdfdyn as ud
from support.chromium import missing
from urdfdyn.cli.main import main

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
REQUIRE = os.environ.get("URDFDYN_REQUIRE_BROWSER") == "1"
CHANGED = 40
"""A pixel differs when a channel changes by more than this (of 255): far above the H.264 and
GIF palette noise between frames of a still scene (a few levels), far below the arm's contrast
with meshcat's background (> 100)."""
FPS, WIDTH, HEIGHT, DURATION = 20.0, 480, 270, 0.6


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A planar_2dof run that moves from its first sample: thrown down at 2 rad/s, it swings
    through the right half of the frame (the legend covers the top left)."""
    folder = tmp_path_factory.mktemp("video")
    robot = ud.load(URDF2)
    traj = ud.simulate(ud.PinocchioDynamics(robot), [0.3, 0.2], [-2.0, 0.0],
                       duration=DURATION, dt=1e-2, integrator="rk4")
    path = folder / "run.npz"
    traj.save(path)
    return path, traj


@pytest.fixture(scope="module")
def videos(run):
    reason = missing("imageio", "imageio_ffmpeg")
    if reason:
        if REQUIRE:
            pytest.fail(f"URDFDYN_REQUIRE_BROWSER=1 but {reason}")
        pytest.skip(reason)
    path, _ = run
    out = {"mp4": path.with_name("run.mp4"), "gif": path.with_name("run.gif")}
    assert main(["play", str(path), "--mp4", str(out["mp4"]), "--gif", str(out["gif"]),
                 "--width", str(WIDTH), "--height", str(HEIGHT), "--fps", str(FPS)]) == 0
    return out


def read(path) -> np.ndarray:
    import imageio.v3 as iio
    return iio.imread(path, index=None).astype(int)


def changed(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a - b).max(axis=2) > CHANGED).sum())


@pytest.mark.browser
@pytest.mark.parametrize("kind", ["mp4", "gif"])
def test_video_frames_count_size_and_motion(videos, run, kind):
    _, traj = run
    frames = read(videos[kind])
    expected = math.floor((traj.t[-1] - traj.t[0]) * FPS + 1e-9) + 1   # frame k at k / fps
    assert frames.shape == (expected, HEIGHT, WIDTH, 3)
    steps = [changed(frames[k], frames[k + 1]) for k in range(expected - 1)]
    # the arm moves in every frame interval: each step changes pixels (>= 30: a few pixels of
    # a moving 2-link arm at this size; a still frame changes none above CHANGED)
    assert min(steps) >= 30, steps
    # and only where it moves: the legend (top left) and the floor (bottom rows) stay
    assert changed(frames[0][-20:], frames[-1][-20:]) == 0
    assert changed(frames[0][:20, :60], frames[-1][:20, :60]) == 0


@pytest.mark.browser
def test_gif_timing_and_loop(videos):
    from PIL import Image
    with Image.open(videos["gif"]) as image:
        assert image.info["loop"] == 0                                   # loops forever
        assert image.info["duration"] == pytest.approx(1000 / FPS, abs=10)  # GIF: 10 ms steps


@pytest.mark.browser
def test_library_call_and_atomic_overwrite(videos, run, tmp_path):
    """``record_video`` writes the same frame count; an existing file is replaced whole."""
    from urdfdyn.viz.video import record_video
    _, traj = run
    out = tmp_path / "clip.mp4"
    out.write_bytes(b"old")
    calls = []
    record_video(ud.load(URDF2), traj, out, fps=FPS, size=(WIDTH, HEIGHT),
                 progress=lambda done, total: calls.append((done, total)))
    frames = read(out)
    assert frames.shape == read(videos["mp4"]).shape
    assert calls == [(k + 1, len(frames)) for k in range(len(frames))]   # one call per frame
    assert [p.name for p in tmp_path.iterdir()] == ["clip.mp4"]          # no temporary left


def _hide(monkeypatch, *modules):
    for module in modules:
        monkeypatch.setitem(sys.modules, module, None)   # `import module` raises ImportError


@pytest.mark.parametrize("hidden, flag, words", [
    (("playwright", "playwright.sync_api"), "--mp4",
     ["Playwright", 'pip install "urdfdyn[video]"']),
    (("imageio_ffmpeg",), "--mp4", ["imageio-ffmpeg", 'pip install "urdfdyn[video]"']),
    (("imageio", "imageio.v3"), "--gif", ["imageio", 'pip install "urdfdyn[video]"']),
], ids=["playwright", "imageio-ffmpeg", "imageio"])
def test_missing_package_says_what_to_install(run, tmp_path, capsys, monkeypatch, hidden, flag,
                                              words):
    _hide(monkeypatch, *hidden)
    out = tmp_path / f"x.{flag[2:]}"
    assert main(["play", str(run[0]), flag, str(out)]) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words) and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_missing_chromium_says_what_to_install(run, tmp_path, capsys, monkeypatch):
    pytest.importorskip("playwright.sync_api")
    pytest.importorskip("imageio_ffmpeg")
    monkeypatch.setenv("URDFDYN_CHROMIUM", str(tmp_path / "no-chromium"))
    out = tmp_path / "x.mp4"
    assert main(["play", str(run[0]), "--mp4", str(out)]) == 2
    err = capsys.readouterr().err
    assert "apt-get install chromium" in err and "URDFDYN_CHROMIUM" in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


@pytest.mark.parametrize("argv, message", [
    (["--mp4", "x.mp4", "--width", "321"], "width must be even"),
    (["--gif", "x.gif", "--height", "8"], "height must be a whole number of pixels in [16, 4096]"),
    (["--mp4", "x.mp4", "--gif", "x.mp4"], "name the same file"),
    (["--mp4", "x.gif"], "the name ends in .gif but --mp4 writes MP4"),
])
def test_bad_video_options_are_one_line_exit_2(run, tmp_path, capsys, monkeypatch, argv,
                                               message):
    monkeypatch.chdir(tmp_path)
    assert main(["play", str(run[0]), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err


def test_library_refuses_an_unknown_format(run, tmp_path):
    from urdfdyn.viz.video import record_video
    with pytest.raises(ud.errors.InvalidInput, match=r"\.mp4, \.gif"):
        record_video(ud.load(URDF2), run[1], tmp_path / "x.avi")


def test_play_html_imports_no_video_package(run, tmp_path):
    """The video packages are imported only when a video is recorded."""
    import json
    import subprocess
    code = ("import json, sys\n"
            "from urdfdyn.cli.main import main\n"
            f"main(['play', {str(run[0])!r}, '--html', {str(tmp_path / 'x.html')!r}])\n"
            "print('MODULES=' + json.dumps(sorted({m.split('.')[0] for m in sys.modules})))\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        p for p in (str(ROOT / "src"), os.environ.get("PYTHONPATH")) if p))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=300)
    line = [x for x in done.stdout.splitlines() if x.startswith("MODULES=")]
    assert line, done.stderr[-2000:]
    modules = set(json.loads(line[-1].removeprefix("MODULES=")))
    assert (tmp_path / "x.html").exists()
    assert modules & {"playwright", "imageio", "imageio_ffmpeg"} == set()


@pytest.mark.browser
def test_records_inside_an_asyncio_event_loop(videos, run, tmp_path):
    """As in a Jupyter kernel: Playwright's sync API refuses a running loop; the recorder then
    works from a thread of its own."""
    import asyncio

    from urdfdyn.viz.video import record_video
    out = tmp_path / "loop.gif"

    async def inside() -> None:
        record_video(ud.load(URDF2), run[1], out, fps=5, size=(64, 48))

    asyncio.run(inside())
    assert read(out).shape[1:] == (48, 64, 3)


def test_gif_durations_keep_real_time():
    """GIF stores 10 ms steps: frame k starts at k / fps rounded to 10 ms, so a run plays in
    real time (to within 5 ms over the whole run, not 10 % fast as 60 ms frames at 15 fps)."""
    from urdfdyn.viz.video import gif_durations

    for fps, count in ((15.0, 31), (30.0, 61), (20.0, 13), (7.0, 50)):
        d = gif_durations(count, fps)
        assert len(d) == count and all(x % 10 == 0 and x >= 10 for x in d)
        assert abs(sum(d) - 1000.0 * count / fps) <= 5.0, (fps, d)
    assert set(gif_durations(31, 15.0)) == {60, 70}


@pytest.mark.browser
def test_video_legend_is_a_band_above_the_scene(run, tmp_path, browser):
    """In a video frame the legend never covers the robot: it is a band above meshcat's pane,
    even at 480×270 (in the playback page it floats over the scene's top left)."""
    from support.chromium import open_playback
    from urdfdyn.viz import build_frames
    from urdfdyn.viz.html_export import build_html
    from urdfdyn.viz.video import video_page

    path, traj = run
    robot = ud.load(URDF2)
    page_path = tmp_path / "video.html"
    page_path.write_text(video_page(build_html(robot, build_frames(robot, traj, FPS))),
                         encoding="utf-8")
    page, errors = open_playback(browser, str(page_path), width=WIDTH, height=HEIGHT)
    try:
        legend = page.evaluate("() => document.getElementById('urdfdyn-legend')"
                               ".getBoundingClientRect().toJSON()")
        pane = page.evaluate("() => document.getElementById('meshcat-pane')"
                             ".getBoundingClientRect().toJSON()")
    finally:
        page.close()
    assert not errors, errors
    # 0.5 px: layout rounding of fractional CSS sizes
    assert legend["bottom"] <= pane["top"] + 0.5 and pane["height"] >= 0.6 * HEIGHT, (legend, pane)
