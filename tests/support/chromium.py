"""Headless Chromium for the browser tests and the README screenshot (needs Playwright).

The launch helpers live in the package (:mod:`urdfdyn.viz._chromium`, which the video recorder
uses too): Debian's ``/usr/bin/chromium`` (no browser download) with SwiftShader WebGL.
"""

from __future__ import annotations

import os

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
           "wait_for_meshes", "hide_controls", "missing", "browser_session"]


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


def browser_session():
    """A headless Chromium for a module's tests (the generator behind the ``browser`` fixture of
    tests/conftest.py): skips without Playwright or Chromium, fails instead when
    ``URDFDYN_REQUIRE_BROWSER=1`` (``.ci/run`` sets it)."""
    import pytest

    reason = missing()
    if reason:
        if os.environ.get("URDFDYN_REQUIRE_BROWSER") == "1":
            pytest.fail(f"URDFDYN_REQUIRE_BROWSER=1 but {reason}")
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        browser = launch(p)
        try:
            yield browser
        finally:
            browser.close()
