"""Headless Chromium driven by Playwright (private): launch, open a playback offline, seek it.

Uses the system Chromium (Debian's ``/usr/bin/chromium``, or ``$URDFDYN_CHROMIUM``), never a
browser download, with SwiftShader's software WebGL so that it renders without a GPU. Used by
:mod:`urdfdyn.viz.video` to record frames and by the browser tests (``tests/support/chromium.py``).
Playwright is imported only by the caller (``playwright.sync_api.sync_playwright``).
"""

from __future__ import annotations

import os
import shutil

from ..errors import MissingDependency

__all__ = ["CHROMIUM", "LAUNCH_ARGS", "chromium_path", "require_browser", "launch",
           "open_playback", "seek", "wait_for_meshes", "hide_controls", "prime"]

CHROMIUM = "/usr/bin/chromium"
LAUNCH_ARGS = [
    "--no-sandbox",                      # CI runs as root
    "--enable-unsafe-swiftshader",       # software WebGL
    "--use-angle=swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-default-apps",
]

INSTALL_VIDEO = 'pip install "urdfdyn[video]"'
"""What installs the video extra (Playwright, imageio, imageio-ffmpeg)."""


def chromium_path() -> str | None:
    """The Chromium executable, or ``None`` if there is none.

    ``$URDFDYN_CHROMIUM`` if set (only that), else ``/usr/bin/chromium`` or ``chromium`` on PATH.
    """
    override = os.environ.get("URDFDYN_CHROMIUM")
    candidates = [override] if override else [CHROMIUM, shutil.which("chromium")]
    for candidate in candidates:
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


def require_browser() -> str:
    """The Chromium executable, after checking that Playwright's Python package imports.

    Raises:
        MissingDependency: no Playwright (says ``pip install "urdfdyn[video]"``) or no Chromium
            executable (says ``apt-get install chromium`` or ``URDFDYN_CHROMIUM=path``).
    """
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        raise MissingDependency("Playwright's Python package is not installed; install the "
                                f"video extra: {INSTALL_VIDEO}") from None
    path = chromium_path()
    if path is None:
        override = os.environ.get("URDFDYN_CHROMIUM")
        where = (f"URDFDYN_CHROMIUM={override} is not an executable file" if override
                 else f"no Chromium at {CHROMIUM} nor on PATH")
        raise MissingDependency(f"{where}; install it (apt-get install chromium) or point "
                                "URDFDYN_CHROMIUM=path at a Chromium executable")
    return path


def launch(playwright, executable: str | None = None):
    """A headless Chromium browser through Playwright's ``sync_api`` object."""
    return playwright.chromium.launch(executable_path=executable or chromium_path(),
                                      headless=True, args=LAUNCH_ARGS)


def open_playback(browser, html_path: str, *, width: int = 900, height: int = 600,
                  timeout_ms: float = 20000):
    """Open an exported playback with the network cut off; return (page, errors).

    ``errors`` (still filling while the page lives) collects console errors, uncaught page
    errors and every request that would have left the file (``network request: URL``), which is
    refused.

    Args:
        browser: a Playwright browser (:func:`launch`).
        html_path: the page written by :func:`urdfdyn.viz.export_html`.
        width: the viewport's width [px].
        height: the viewport's height [px].
        timeout_ms: how long to wait for meshcat's animation to be loaded [ms].
    """
    page = browser.new_page(viewport={"width": int(width), "height": int(height)})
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
                           "viewer.animator.actions.length > 0", timeout=timeout_ms)
    return page, errors


def seek(page, seconds: float) -> None:
    """Pause meshcat's animation at ``seconds`` and wait until that frame is drawn."""
    page.evaluate("t => { viewer.animator.pause(); viewer.animator.seek(t); }", seconds)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => "
                  "requestAnimationFrame(() => r())))")


def wait_for_meshes(page, node_paths, timeout_ms: float = 60000) -> None:
    """Wait until every node of ``node_paths`` (meshcat paths) holds a drawn mesh.

    Mesh files (STL, DAE, OBJ) are parsed asynchronously after the page loads; a frame captured
    before would miss those links.
    """
    paths = [p.strip("/").split("/") for p in node_paths]
    page.wait_for_function("""paths => paths.every(p => {
        let node = viewer.scene_tree;
        for (const k of p) { node = node.children[k]; if (node === undefined) return false; }
        let found = false;
        node.object.traverse(o => { if (o.isMesh || o.isLine || o.isPoints) found = true; });
        return found; })""", arg=paths, timeout=timeout_ms)


def hide_controls(page) -> None:
    """Hide meshcat's controls panel (dat.GUI's "Open Controls"), e.g. for video frames."""
    page.add_style_tag(content=".dg.main { display: none !important; }")


def prime(page) -> None:
    """Make a page exported with ``play=False`` seekable: start its animation and pause it.

    meshcat applies a clip only once its action has been played; :func:`seek` then moves it.
    """
    page.evaluate("() => { viewer.animator.play(); viewer.animator.pause(); }")
