"""The README's front picture, docs/report.png: `urdfdyn report` of the demo's runs in Chromium.

Runs `urdfdyn demo` (the main job) into a temporary folder, writes `urdfdyn report` of its four
controllers' runs with the Lagrangian engine's cross-check (`--check`), opens the report in
headless Chromium, seeks the playback to a chosen time (the plots' cursor follows) and saves
docs/report.png. With --playback it photographs the demo's playback.html instead (the former
front picture, docs/playback.png).

Usage: python scripts/screenshot.py [--out docs/report.png] [--time 1.0] [--playback]
                                    [--keep-html PATH]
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
from urdfdyn.cli.main import main as urdfdyn  # noqa: E402
from urdfdyn.demo import run_demo  # noqa: E402

RUNS = ("gravity_only", "pd_gravity", "zero_torque", "computed_torque")
"""The demo's controller runs, in its own order (so each has the colour it has in the demo's
PNGs and playback.html: colours follow the order of the runs)."""


def _report(folder: pathlib.Path, demo) -> str:
    """`urdfdyn report` of the demo's runs with its Lagrangian cross-check; the HTML path."""
    check = folder / "check.json"
    check.write_text(demo.crosschecks["lagrangian"].to_json() + "\n", encoding="utf-8")
    out = folder / "report.html"
    runs = [str(folder / "demo" / f"{name}.npz") for name in RUNS]
    if urdfdyn(["report", *runs, "--check", str(check), "-o", str(out)]) != 0:
        raise SystemExit("urdfdyn report failed")
    return str(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="the PNG (default docs/report.png, or docs/playback.png "
                                      "with --playback)")
    parser.add_argument("--time", type=float, default=1.0, help="playback time shown [s]")
    parser.add_argument("--playback", action="store_true",
                        help="photograph the demo's playback.html instead of the report")
    parser.add_argument("--keep-html", help="also keep the HTML photographed here")
    args = parser.parse_args()
    out = args.out or str(ROOT / "docs" / ("playback.png" if args.playback else "report.png"))
    width, height = (960, 600) if args.playback else (1400, 900)
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        demo = run_demo(folder / "demo")
        html = demo.playback if args.playback else _report(folder, demo)
        if args.keep_html:
            shutil.copyfile(html, args.keep_html)
        with sync_playwright() as p:
            browser = launch(p)
            page, errors = open_playback(browser, html, width=width, height=height)
            seek(page, args.time)
            page.wait_for_timeout(300)      # the plots' cursor is redrawn on the next frame
            pathlib.Path(out).parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=out)
            browser.close()
    if errors:
        print("console errors:", *errors, sep="\n  ", file=sys.stderr)
        return 1
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
