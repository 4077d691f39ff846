#!/usr/bin/env python
"""Run ``urdfdyn bench`` from a checkout (same options), or regenerate the README's numbers.

    python scripts/bench.py --max-dof 50 --json bench.json --plot bench.png --markdown bench.md
    python scripts/bench.py --update-readme     # docs/bench.{md,json,png} and README.md

``--update-readme`` runs the default sweep (n up to 50; batch 10000 up to n = 16, 10000·(16/n)²
beyond; memory at n = 50), writes docs/bench.md,
docs/bench.json and docs/bench.png, and replaces the text between the
``<!-- bench:start -->`` / ``<!-- bench:end -->`` markers of README.md with docs/bench.md.
"""

from __future__ import annotations

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from urdfdyn.cli.main import main  # noqa: E402

START, END = "<!-- bench:start -->", "<!-- bench:end -->"


def update_readme(extra: list[str]) -> int:
    docs = ROOT / "docs"
    docs.mkdir(exist_ok=True)
    code = main(["bench", "--json", str(docs / "bench.json"), "--markdown",
                 str(docs / "bench.md"), "--plot", str(docs / "bench.png"), *extra])
    if code != 0:
        return code
    readme = ROOT / "README.md"
    text = readme.read_text(encoding="utf-8")
    if START not in text or END not in text:
        print(f"README.md has no {START} ... {END} markers", file=sys.stderr)
        return 2
    table = (docs / "bench.md").read_text(encoding="utf-8").strip()
    head, rest = text.split(START, 1)
    tail = rest.split(END, 1)[1]
    readme.write_text(f"{head}{START}\n{table}\n{END}{tail}", encoding="utf-8")
    print(f"updated {readme} and {docs}/bench.{{md,json,png}}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    argv = sys.argv[1:]
    if "--update-readme" in argv:
        argv.remove("--update-readme")
        sys.exit(update_readme(argv))
    sys.exit(main(["bench", *argv]))
