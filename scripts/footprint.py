"""The install footprint of urdfdyn: what each of its requirements brings into an environment.

Measure a fresh install (the README's "Footprint" table is this script's output):

    python -m venv /tmp/fp && /tmp/fp/bin/pip install .
    python scripts/footprint.py --venv /tmp/fp

Every installed distribution's size is the sum of the files its RECORD lists (site-packages and
the scripts it installs). Each distribution is attributed to the requirements of urdfdyn
(core, or an extra: ``[peers]``...) from which it is reachable through ``Requires-Dist``: a
package reachable from one requirement only counts towards that requirement ("brings"), one
reachable from several is "shared". "alone" is what leaving the requirement out would save
(its own size unless shared, and what it alone brings). The script uses the standard library
only (and the ``packaging`` that pip vendors), so it runs in the measured environment itself.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from importlib import metadata

try:
    from packaging.requirements import Requirement
except ImportError:   # a fresh venv has pip's vendored copy only
    from pip._vendor.packaging.requirements import Requirement


def _key(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _sizes() -> tuple[dict, dict]:
    """Size [bytes] and the Requires-Dist lines of every installed distribution, by key."""
    sizes, requires = {}, {}
    for dist in metadata.distributions():
        key = _key(dist.metadata["Name"])
        total = 0
        for file in dist.files or ():
            path = dist.locate_file(file)
            try:
                total += os.lstat(path).st_size
            except OSError:
                pass
        sizes[key] = sizes.get(key, 0) + total
        requires[key] = list(dist.requires or ())
    return sizes, requires


def _deps(line: str, extra: str = "") -> tuple[str, tuple[str, ...]] | None:
    """The (key, extras) a Requires-Dist line asks for when ``extra`` is requested, or None."""
    req = Requirement(line)
    if req.marker is not None and not req.marker.evaluate({"extra": extra}):
        return None
    return _key(req.name), tuple(sorted(req.extras))


def _closure(start: str, requires: dict, sizes: dict,
             extras: tuple[str, ...] = ()) -> set[str]:
    """The distributions reachable from ``start`` (with its ``extras``), ``start`` included."""
    seen, done, todo = set(), set(), [(start, extras)]
    while todo:
        key, wanted = todo.pop()
        if (key, wanted) in done or key not in sizes:
            continue
        done.add((key, wanted))
        seen.add(key)
        for line in requires.get(key, ()):
            for extra in ("", *wanted):
                dep = _deps(line, extra)
                if dep is not None:
                    todo.append(dep)
    return seen


def _groups(requires: dict) -> list[tuple[str, str, tuple[str, ...]]]:
    """(group, key, extras) of urdfdyn's requirements: core first, then each extra."""
    out = []
    for line in requires.get("urdfdyn", ()):
        req = Requirement(line)
        if _key(req.name) == "urdfdyn":   # an extra naming others (test = urdfdyn[...])
            continue
        found = re.search(r'extra == "([^"]+)"', str(req.marker or ""))
        out.append((found.group(1) if found else "core", _key(req.name),
                    tuple(sorted(req.extras))))
    return out


def _mb(size: int) -> str:
    return f"{size / 1e6:8.1f}"


def report() -> str:
    """The footprint table of the running environment, as text."""
    sizes, requires = _sizes()
    if "urdfdyn" not in sizes:
        return "urdfdyn is not installed in this environment"
    groups = [(g, k, e) for g, k, e in _groups(requires) if k in sizes]
    reach: dict[str, set[str]] = {}
    for _group, key, extras in groups:
        reach.setdefault(key, set()).update(_closure(key, requires, sizes, extras))
    owners: dict[str, set[str]] = {}
    for key, found in reach.items():
        for dist in found:
            owners.setdefault(dist, set()).add(key)
    lines = [f"{'requirement':<28} {'extra':<8} {'own MB':>8} {'brings MB':>9} {'alone MB':>8}  "
             "largest of what it alone brings [MB]", "-" * 100]
    listed = set()
    for group, key, _extras in groups:
        if key in listed:
            continue
        listed.add(key)
        alone = sorted((d for d in reach[key] if owners[d] == {key} and d != key),
                       key=lambda d: -sizes[d])
        brings = sum(sizes[d] for d in alone)
        top = ", ".join(f"{d} {sizes[d] / 1e6:.0f}" for d in alone[:4] if sizes[d] >= 1e6)
        saved = brings + (sizes[key] if owners[key] == {key} else 0)
        lines.append(f"{key:<28} {group:<8} {_mb(sizes[key])} {_mb(brings):>9} {_mb(saved)}  "
                     f"{top}")
    shared = sorted((d for d, o in owners.items() if len(o) > 1), key=lambda d: -sizes[d])
    lines.append(f"{'shared by several':<43} {_mb(sum(sizes[d] for d in shared))}  "
                 + ", ".join(f"{d} {sizes[d] / 1e6:.0f} ({len(owners[d])})"
                             for d in shared[:6] if sizes[d] >= 1e6))
    reached = set(owners) | {"urdfdyn"}
    rest = sorted(set(sizes) - reached, key=lambda d: -sizes[d])
    lines.append(f"{'not from urdfdyn (pip, ...)':<43} {_mb(sum(sizes[d] for d in rest))}  "
                 + ", ".join(rest[:4]))
    lines.append(f"{'urdfdyn itself':<43} {_mb(sizes['urdfdyn'])}")
    lines.append(f"{'total of installed distributions':<43} {_mb(sum(sizes.values()))}")
    lines.append(f"{'environment on disk (du)':<43} {_mb(_du(sys.prefix))}")
    return "\n".join(lines)


def _du(root: str) -> int:
    total = 0
    for folder, _dirs, files in os.walk(root):
        for name in files:
            try:
                total += os.lstat(os.path.join(folder, name)).st_size
            except OSError:
                pass
    return total


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--venv", help="measure this environment (default: the running one)")
    args = parser.parse_args(argv)
    if args.venv:
        python = os.path.join(args.venv, "bin", "python")
        return subprocess.run([python, os.path.abspath(__file__)]).returncode
    print(report())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
