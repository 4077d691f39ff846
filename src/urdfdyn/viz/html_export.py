"""One self-contained HTML file of a playback: :func:`export_html` and :func:`build_html`."""

from __future__ import annotations

import os

from .frames import MAX_FRAMES, Frames, build_frames
from .page import RecordingWindow, static_page
from .scene import legend_html, send_animation, send_scene

__all__ = ["export_html", "build_html"]


def build_html(robot, frames: Frames, *, title: str | None = None, play: bool = True,
               loop: bool = True, robot_visible: bool = True, traces: bool = True,
               legend: bool = True, share_meshes: bool = True) -> str:
    """The HTML document of ``frames`` (see :func:`export_html` for the options).

    ``share_meshes=False`` inlines each mesh file once per run that draws it (meshcat's own
    format, for comparison; by default each distinct file is stored once in the page).
    """
    import meshcat

    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    send_scene(vis, robot, frames, robot_visible=robot_visible, traces=traces)
    send_animation(vis, frames, play=play, loop=loop)
    overlay = legend_html(robot.name, frames, title) if legend else ""
    heading = title or f"{robot.name} playback"
    return static_page(window.commands, title=heading, overlay=overlay,
                       share_meshes=share_meshes)


def export_html(robot, trajectories, path, fps: float = 30.0, title: str | None = None, *,
                ee_frame: str | None = None, play: bool = True, loop: bool = True,
                robot_visible: bool = True, traces: bool = True, legend: bool = True,
                max_frames: int = MAX_FRAMES) -> str:
    """Write a playback as one HTML file that needs no network to view.

    The page is meshcat's viewer with its JavaScript inlined; the animation plays on open, in real
    time, looping, with meshcat's play/pause/scrub controls (the "Animations" folder of the
    controls panel). A legend names the robot, each run (controller, integrator, duration) and
    its colour; each run's end-effector path is drawn as a line.

    Args:
        robot: a :class:`urdfdyn.Robot`.
        trajectories: a trajectory (``.t`` (T,) [s], ``.q`` (T, nv), optional ``.metadata``), a
            ``(t, q)`` tuple, or a ``{name: trajectory}`` dict to overlay several runs.
        path: output file; written atomically.
        fps: frame rate of the playback [1/s].
        title: heading of the legend and the page title (default: robot and run names).
        ee_frame: Pinocchio frame whose path is traced (default ``tip`` or the end of the chain).
        play: start playing on open.
        loop: repeat forever (else play once and hold the last frame).
        robot_visible: draw the robot (``False`` gives the same scene without it: a reference
            image for tests).
        traces: draw the end-effector paths.
        legend: draw the legend overlay.
        max_frames: most frames (default :data:`~urdfdyn.viz.frames.MAX_FRAMES`); the page's
            animation is also bounded by :data:`~urdfdyn.viz.frames.MAX_PAGE_BYTES`. Both are
            checked before any frame is computed.

    Returns:
        ``path`` as a string.

    Raises:
        InvalidInput: bad trajectories or options, too many frames or too large a page (with the
            ``fps`` that fits), a pose or size beyond the float32 numbers meshcat carries (naming
            the geometry and link). InvalidUrdf: a mesh file is missing.
    """
    from .._util.files import atomic_write_text

    frames = build_frames(robot, trajectories, fps, ee_frame=ee_frame, max_frames=max_frames)
    text = build_html(robot, frames, title=title, play=play, loop=loop,
                      robot_visible=robot_visible, traces=traces, legend=legend)
    path = os.fspath(path)
    atomic_write_text(path, text)
    return path
