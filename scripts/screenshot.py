"""Take the README's screenshot, docs/playback.png, of the demo's playback in headless Chromium.

Runs `urdfdyn demo` (the main job) into a temporary folder, opens its playback.html (the four
controllers overlaid) in headless Chromium, pauses at a chosen time and saves docs/playback.png.

Usage: python scripts/screenshot.py [--out docs/playback.png] [--time 0.6] [--keep-html PATH]
Needs Playwright's Python package and Debian's /usr/bin/chromium.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))  # the Chromium launcher lives with the browser tests

import shutil  # noqa: E402

from support.chromium import launch, open_playback, seek  # noqa: E402
from urdfdyn.demo import run_demo  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "playback.png"))
    parser.add_argument("--time", type=float, default=0.6, help="playback time shown [s]")
    parser.add_argument("--keep-html", help="also keep the exported HTML here")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as folder:
        report = run_demo(pathlib.Path(folder) / "demo")
        html = report.playback
        if args.keep_html:
            shutil.copyfile(html, args.keep_html)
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
