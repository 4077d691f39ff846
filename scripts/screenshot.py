"""Take the README's screenshot: export a planar_3dof playback, open it in headless Chromium,
pause at a chosen time and save docs/playback.png.

Usage: python scripts/screenshot.py [--out docs/playback.png] [--time 2.2] [--keep-html PATH]
Needs Playwright's Python package and Debian's /usr/bin/chromium.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

import urdfdyn as ud  # noqa: E402
from urdfdyn.viewer import export_html  # noqa: E402
from urdfdyn.viewer._chromium import launch, open_playback, seek  # noqa: E402


class Swing:
    """A smooth swing: each joint a sine, the outer ones lagging (t [s], q [rad])."""

    def __init__(self, duration: float = 6.0, rate: float = 200.0):
        self.t = np.arange(int(duration * rate) + 1) / rate
        w = 2 * np.pi / duration
        self.q = np.column_stack([0.6 + 0.7 * np.sin(w * self.t),
                                  -0.9 + 0.8 * np.sin(w * self.t - 0.9),
                                  -0.6 + 0.9 * np.sin(w * self.t - 1.8)])
        self.metadata = {"controller": "scripted swing", "integrator": "analytic"}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "playback.png"))
    parser.add_argument("--time", type=float, default=2.2, help="playback time shown [s]")
    parser.add_argument("--keep-html", help="also keep the exported HTML here")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    robot = ud.load(ROOT / "urdf" / "planar_3dof.urdf")
    with tempfile.TemporaryDirectory() as folder:
        html = args.keep_html or str(pathlib.Path(folder) / "playback.html")
        export_html(robot, Swing(), html, fps=30, title="planar_3dof: scripted swing")
        with sync_playwright() as p:
            browser = launch(p)
            page, errors = open_playback(browser, html, width=960, height=600)
            seek(page, args.time)
            pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=args.out)
            browser.close()
    if errors:
        print("console errors:", *errors, sep="\n  ", file=sys.stderr)
        return 1
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
