"""A playback recorded as a video: :func:`record_video` (MP4 or GIF).

Each frame is the exported page (:func:`~urdfdyn.viz.html_export.build_html`) drawn by headless
Chromium (:mod:`urdfdyn.viz._chromium`): frame ``k`` is meshcat's animation paused at ``k / fps``
seconds, captured once it is drawn. MP4 is encoded by ffmpeg (H.264, yuv420p) through
``imageio-ffmpeg``'s bundled binary, frame by frame; GIF by Pillow through ``imageio``. These are
the optional ``video`` extra (``pip install "urdfdyn[video]"``: playwright, imageio,
imageio-ffmpeg) plus a Chromium executable; each is imported only here, inside the functions.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable

import numpy as np

from ..errors import InvalidInput, MissingDependency, ViewerError
from ._chromium import INSTALL_VIDEO
from .frames import MAX_FRAMES

__all__ = ["record_video", "VIDEO_FORMATS", "DEFAULT_SIZE", "MAX_SIDE", "MAX_GIF_BYTES"]

VIDEO_FORMATS = ("mp4", "gif")
"""The formats :func:`record_video` writes, chosen by the file's extension."""

DEFAULT_SIZE = (960, 540)
"""Default frame size (width, height) [px]."""

MIN_SIDE, MAX_SIDE = 16, 4096
"""Smallest and largest frame width or height [px]."""

MAX_GIF_BYTES = 1024 * 2**20
"""Most bytes of raw RGB frames a GIF may hold (Pillow keeps every frame in memory before it
encodes): 1 GiB is ~690 frames of 960×540. Longer clips: MP4, or smaller frames or fps."""

MP4_QUALITY = 8
"""imageio-ffmpeg's quality (1-10) for H.264: ffmpeg's ``-crf 10``, visually lossless."""


def video_format(path: str, format: str | None = None) -> str:
    """``"mp4"`` or ``"gif"``: ``format`` if given, else from the extension of ``path``.

    Raises:
        InvalidInput: an unknown format or extension (the message lists the choices).
    """
    chosen = format if format is not None else os.path.splitext(path)[1].lower().lstrip(".")
    if chosen not in VIDEO_FORMATS:
        raise InvalidInput(f"{path}: a video is written as one of "
                           f"{', '.join('.' + f for f in VIDEO_FORMATS)}; got "
                           f"{'format ' + repr(format) if format is not None else 'that name'}",
                           path=path)
    return chosen


def check_size(size, kind: str) -> tuple[int, int]:
    """``size`` as (width, height) [px] in [MIN_SIDE, MAX_SIDE]; even for MP4 (yuv420p).

    Raises:
        InvalidInput: not two whole numbers in range, or odd for MP4.
    """
    try:
        width, height = size
    except (TypeError, ValueError):
        raise InvalidInput(f"size must be (width, height) in pixels, got {size!r}") from None
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or \
                not MIN_SIDE <= value <= MAX_SIDE:
            raise InvalidInput(f"the video {name} must be a whole number of pixels in "
                               f"[{MIN_SIDE}, {MAX_SIDE}], got {value!r}")
        if kind == "mp4" and value % 2:
            raise InvalidInput(f"an MP4's {name} must be even (H.264 in yuv420p halves the "
                               f"colour resolution), got {value}; use {value + 1} or "
                               f"{value - 1}")
    return int(width), int(height)


def require_encoder(kind: str) -> None:
    """Check that the encoder of ``kind`` imports (imageio, and imageio-ffmpeg for MP4).

    Raises:
        MissingDependency: naming the missing package and ``pip install "urdfdyn[video]"``.
    """
    needed = ["imageio", "imageio_ffmpeg"] if kind == "mp4" else ["imageio", "PIL"]
    for module in needed:
        try:
            __import__(module)
        except ImportError:
            package = {"imageio_ffmpeg": "imageio-ffmpeg", "PIL": "Pillow"}.get(module, module)
            raise MissingDependency(f"writing a{'n MP4' if kind == 'mp4' else ' GIF'} needs "
                                    f"{package}, which is not installed; install the video "
                                    f"extra: {INSTALL_VIDEO}") from None
    if kind == "mp4":
        import imageio_ffmpeg
        try:
            imageio_ffmpeg.get_ffmpeg_exe()
        except RuntimeError as exc:   # a platform without the bundled binary and no ffmpeg
            raise MissingDependency(f"imageio-ffmpeg finds no ffmpeg binary ({exc}); "
                                    f"reinstall it ({INSTALL_VIDEO}) or set IMAGEIO_FFMPEG_EXE"
                                    ) from None


class _Mp4:
    """Frames streamed to ffmpeg (H.264) as they come: memory stays one frame."""

    def __init__(self, path: str, size: tuple[int, int], fps: float):
        import imageio_ffmpeg
        self.writer = imageio_ffmpeg.write_frames(
            path, size, fps=fps, codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
            quality=MP4_QUALITY, macro_block_size=1, ffmpeg_log_level="error")
        self.writer.send(None)   # start ffmpeg

    def add(self, image: np.ndarray) -> None:
        self.writer.send(np.ascontiguousarray(image))

    def finish(self) -> None:
        self.writer.close()


class _Gif:
    """Frames kept, then written by Pillow, looping forever.

    Frame k lasts until ``(k + 1) / fps`` s, in GIF's 10 ms steps (:func:`gif_durations`).
    Pillow merges a frame identical to the one before into it (their durations add up), so a
    still stretch is one GIF frame.
    """

    def __init__(self, path: str, size: tuple[int, int], fps: float):
        self.path, self.fps = path, fps
        self.images: list[np.ndarray] = []

    def add(self, image: np.ndarray) -> None:
        self.images.append(image)

    def finish(self) -> None:
        import imageio.v3 as iio
        iio.imwrite(self.path, np.stack(self.images), plugin="pillow", extension=".gif",
                    duration=gif_durations(len(self.images), self.fps), loop=0)


def gif_durations(count: int, fps: float) -> list[int]:
    """Each GIF frame's duration [ms], multiples of 10 (GIF's unit), summing to real time.

    Frame k starts at ``k / fps`` s rounded to 10 ms, so the rounding never accumulates: 15 fps
    gives 70, 70, 60, 70, 70, 60, ... ms (a whole run lasts ``count / fps`` s to within 5 ms),
    where one rounded duration for every frame would play 60 ms frames, 10 % fast.
    """
    starts = [10 * round(100.0 * k / fps) for k in range(count + 1)]
    return [max(10, b - a) for a, b in zip(starts, starts[1:], strict=False)]


def _capture(page) -> np.ndarray:
    """The page's viewport as an RGB image (height, width, 3) uint8."""
    import io

    from PIL import Image
    with Image.open(io.BytesIO(page.screenshot(type="png"))) as image:
        return np.asarray(image.convert("RGB"))


def record_video(robot, trajectories, path, fps: float = 30.0,
                 size: tuple[int, int] = DEFAULT_SIZE, *, format: str | None = None,
                 title: str | None = None, ee_frame: str | None = None, legend: bool = True,
                 traces: bool = True, max_frames: int = MAX_FRAMES,
                 progress: Callable[[int, int], None] | None = None,
                 timeout: float = 120.0) -> str:
    """Record a playback as an MP4 or GIF, one frame per ``1 / fps`` s of the trajectory.

    The scene, camera, colours, end-effector traces and legend are those of
    :func:`~urdfdyn.viz.export_html` (meshcat's controls panel is hidden). Frame ``k`` shows the
    robot at playback time ``k / fps`` [s]; there are ``floor(D·fps) + 1`` frames for the
    longest run's duration ``D``, so the video lasts ``D + 1/fps`` seconds.

    Args:
        robot: a :class:`urdfdyn.Robot`.
        trajectories: a trajectory, a ``(t, q)`` tuple, or a ``{name: trajectory}`` dict.
        path: output file, ``.mp4`` or ``.gif`` (or see ``format``); written atomically.
        fps: frames per second of the video [1/s], in (0, 240].
        size: (width, height) of each frame [px], each in [16, 4096]; even for MP4.
        format: ``"mp4"`` or ``"gif"`` (default: from the extension of ``path``).
        title: the legend's heading.
        ee_frame: frame whose path is traced (default ``tip`` or the end of the chain).
        legend: draw the legend (robot, runs, colours).
        traces: draw the end-effector paths.
        max_frames: most frames (default :data:`~urdfdyn.viz.frames.MAX_FRAMES`).
        progress: called as ``progress(done, total)`` after each frame.
        timeout: seconds to wait for the page (and its meshes) to load.

    Returns:
        ``path`` as a string.

    Raises:
        MissingDependency: Playwright, imageio or imageio-ffmpeg not installed (install
            ``"urdfdyn[video]"``), or no Chromium executable.
        InvalidInput: bad trajectories, fps, size or format; a GIF over :data:`MAX_GIF_BYTES`.
        ViewerError: the page failed in Chromium (its first error quoted).
        OutputError: ``path`` cannot be written.
    """
    from .._util.files import atomic_open, output_target
    from ._chromium import require_browser

    path = os.fspath(path)
    kind = video_format(path, format)
    width, height = check_size(size, kind)
    output_target(path)                      # before any work
    require_encoder(kind)
    executable = require_browser()
    from .frames import build_frames
    from .html_export import build_html
    frames = build_frames(robot, trajectories, fps, ee_frame=ee_frame, max_frames=max_frames)
    count = len(frames.times)
    if kind == "gif" and count * width * height * 3 > MAX_GIF_BYTES:
        most = MAX_GIF_BYTES // (width * height * 3)
        raise InvalidInput(f"a GIF of {count} frames of {width}×{height} px would hold "
                           f"{count * width * height * 3 / 2**20:.0f} MiB of frames, more "
                           f"than the {MAX_GIF_BYTES / 2**20:g} MiB allowed (at most {most} "
                           "frames at this size); write an MP4, or lower the fps or the size")
    page_text = video_page(build_html(robot, frames, title=title, play=False, loop=False,
                                      traces=traces, legend=legend))
    with tempfile.TemporaryDirectory(prefix="urdfdyn-video-") as folder:
        page_path = os.path.join(folder, "playback.html")
        with open(page_path, "w", encoding="utf-8") as handle:
            handle.write(page_text)
        encoded = os.path.join(folder, f"video.{kind}")
        _outside_event_loop(_render, page_path, frames, encoded, kind, (width, height),
                            executable, progress, timeout)
        with open(encoded, "rb") as source, atomic_open(path, "wb") as target:
            shutil.copyfileobj(source, target)
    return path


VIDEO_LAYOUT = """<style>
body {display: flex; flex-direction: column; height: 100vh; margin: 0;}
#urdfdyn-legend {position: static !important; max-width: none !important;
  border-radius: 0 !important; font-size: clamp(9px, 3.2vh, 13px) !important;
  padding: 2px 8px !important; flex: 0 0 auto;}
#meshcat-pane {flex: 1 1 auto; height: auto !important; min-height: 0;}
</style>"""
"""A video frame's layout: the legend a band above the scene, never over the robot (the camera
fits the robot in the pane below it; the band's font shrinks with the frame height)."""


def video_page(page_text: str) -> str:
    """The playback page laid out for video frames (:data:`VIDEO_LAYOUT`)."""
    return page_text.replace("</head>", VIDEO_LAYOUT + "\n</head>", 1)


def _outside_event_loop(function, *args) -> None:
    """``function(*args)``, in a worker thread when this thread runs an asyncio event loop.

    Playwright's synchronous API refuses to run inside an event loop (a Jupyter kernel runs
    one); a thread of its own has none. Its exception is raised here.
    """
    import asyncio
    try:
        asyncio.get_running_loop()
    except RuntimeError:   # no loop: the common case
        function(*args)
        return
    import threading
    failure: list[BaseException] = []

    def target() -> None:
        try:
            function(*args)
        except BaseException as exc:   # re-raised in the caller's thread
            failure.append(exc)

    worker = threading.Thread(target=target, name="urdfdyn-video", daemon=True)
    worker.start()
    worker.join()
    if failure:
        raise failure[0]


def _render(page_path: str, frames, encoded: str, kind: str, size: tuple[int, int],
            executable: str, progress, timeout: float) -> None:
    """Open ``page_path`` in Chromium, capture every frame, and encode them to ``encoded``."""
    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import sync_playwright

    from ._chromium import hide_controls, launch, open_playback, prime, seek, wait_for_meshes

    count = len(frames.times)
    writer = (_Mp4 if kind == "mp4" else _Gif)(encoded, size, frames.fps)
    try:
        with sync_playwright() as playwright:
            browser = launch(playwright, executable)
            try:
                page, errors = open_playback(browser, page_path, width=size[0],
                                             height=size[1], timeout_ms=1000 * timeout)
                hide_controls(page)
                prime(page)
                wait_for_meshes(page, frames.node_paths, timeout_ms=1000 * timeout)
                for k in range(count):
                    seek(page, k / frames.fps)
                    writer.add(_capture(page))
                    if progress is not None:
                        progress(k + 1, count)
                if errors:
                    raise ViewerError(f"the playback page failed in Chromium: {errors[0]}")
            finally:
                browser.close()
    except PlaywrightError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ViewerError(f"Chromium could not record the playback: {first}") from None
    finally:
        if kind == "mp4":
            writer.finish()
    if kind == "gif":
        writer.finish()

