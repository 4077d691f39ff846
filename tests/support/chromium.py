"""Headless Chromium for the browser tests and the README screenshot (needs Playwright).

The launch helpers live in the package (:mod:`urdfdyn.viz._chromium`, which the video recorder
uses too): Debian's ``/usr/bin/chromium`` (no browser download) with SwiftShader WebGL.
"""

from __future__ import annotations

from urdfdyn.viz._chromium import (CHROMIUM, LAUNCH_ARGS, chromium_path, hide_controls, launch,
                                   open_playback, seek, wait_for_meshes)

__all__ = ["CHROMIUM", "LAUNCH_ARGS", "chromium_path", "launch", "open_playback", "seek",
           "wait_for_meshes", "hide_controls"]
