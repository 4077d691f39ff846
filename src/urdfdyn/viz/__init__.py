"""Meshcat playback: trajectory -> frames (pure data) -> static HTML or a live viewer.

- :func:`build_frames` (:mod:`.frames`): times, node paths, 4×4 transforms, end-effector traces.
- :func:`export_html` (:mod:`.html_export`): one self-contained, offline HTML file.
- :func:`play` (:mod:`.live`): a meshcat server on 127.0.0.1 streaming the frames in real time.
- :func:`export_view` (:mod:`.view_page`): a robot with joint sliders and its inertia, offline.
"""

from __future__ import annotations

from .frames import Frames, Run, build_frames
from .html_export import build_html, export_html
from .live import LiveViewer, play
from .view_page import export_view

__all__ = ["Frames", "Run", "build_frames", "export_html", "build_html", "play", "LiveViewer",
           "export_view"]
