"""Headless Chromium for the browser tests and the README screenshot (private; needs Playwright).

Uses Debian's ``/usr/bin/chromium`` (no browser download) with SwiftShader WebGL.
"""

from __future__ import annotations

import os
import shutil

__all__ = ["CHROMIUM", "LAUNCH_ARGS", "chromium_path", "launch", "open_playback", "seek"]

CHROMIUM = "/usr/bin/chromium"
LAUNCH_ARGS = [
    "--no-sandbox",                      # CI runs as root
    "--enable-unsafe-swiftshader",       # software WebGL
    "--use-angle=swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-default-apps",
]


def chromium_path() -> str | None:
    """The Chromium executable: $URDFDYN_CHROMIUM if set (only that), else /usr/bin/chromium or
    ``chromium`` on PATH; ``None`` if there is none."""
    override = os.environ.get("URDFDYN_CHROMIUM")
    candidates = [override] if override else [CHROMIUM, shutil.which("chromium")]
    for candidate in candidates:
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


def launch(playwright, executable: str | None = None):
    """A headless Chromium browser through Playwright's ``sync_api`` object."""
    return playwright.chromium.launch(executable_path=executable or chromium_path(),
                                      headless=True, args=LAUNCH_ARGS)


def open_playback(browser, html_path: str, *, width: int = 900, height: int = 600):
    """Open an exported playback with the network cut off; return (page, errors).

    ``errors`` (still filling while the page lives) collects console errors, uncaught page
    errors and every request that would have left the file (``network request: URL``), which is
    refused.
    """
    page = browser.new_page(viewport={"width": width, "height": height})
    errors: list[str] = []
    page.on("console", lambda msg: errors.append(msg.text) if msg.type == "error" else None)
    page.on("pageerror", lambda exc: errors.append(f"page error: {exc}"))

    def offline(route):
        url = route.request.url
        if url.startswith(("file://", "data:", "blob:")):
            route.continue_()
        else:
            errors.append(f"network request: {url}")
            route.abort()

    page.route("**/*", offline)
    page.goto("file://" + os.path.abspath(html_path))
    page.wait_for_function("() => window.viewer && viewer.animator && "
                           "viewer.animator.actions.length > 0", timeout=20000)
    return page, errors


def seek(page, seconds: float) -> None:
    """Pause meshcat's animation at ``seconds`` and wait until that frame is drawn."""
    page.evaluate("t => { viewer.animator.pause(); viewer.animator.seek(t); }", seconds)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => "
                  "requestAnimationFrame(() => r())))")
