"""Headless Chromium for the browser tests and the README screenshot (needs Playwright).

The launch helpers live in the package (:mod:`urdfdyn.viz._chromium`, which the video recorder
uses too): Debian's ``/usr/bin/chromium`` (no browser download) with SwiftShader WebGL.
"""

from __future__ import annotations

from urdfdyn.viz._chromium import (
    CHROMIUM,
    LAUNCH_ARGS,
    chromium_path,
    hide_controls,
    launch,
    open_playback,
    seek,
    wait_for_meshes,
)

__all__ = ["CHROMIUM", "LAUNCH_ARGS", "chromium_path", "launch", "open_playback", "seek",
           "wait_for_meshes", "hide_controls", "missing"]


def missing(*modules: str) -> str | None:
    """Why a browser test cannot run here (Playwright, ``modules`` or Chromium missing), or
    ``None``. Tests skip on it, or fail when ``URDFDYN_REQUIRE_BROWSER=1``."""
    import importlib
    for module in ("playwright.sync_api", *modules):
        try:
            importlib.import_module(module)
        except ImportError:
            return f"{module.split('.')[0]} is not installed (pip install \"urdfdyn[video]\")"
    if chromium_path() is None:
        return "Chromium not found at /usr/bin/chromium (apt-get install chromium)"
    return None
