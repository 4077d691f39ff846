"""Lint every example-robot-data robot: a per-robot summary of the findings (errors, warnings).

Usage: python scripts/lint_stock.py [-v]   (-v lists every error)
"""

from __future__ import annotations

import collections
import sys


def main(argv=None) -> int:
    from urdfdyn.errors import UrdfDynError
    from urdfdyn.lint.inspect import inspect_urdf
    from urdfdyn.model.robot_names import robot_entries

    verbose = "-v" in (argv if argv is not None else sys.argv[1:])
    for entry in robot_entries():
        if entry.urdf is None:
            print(f"{entry.name}: not loadable: {entry.note}")
            continue
        try:
            report = inspect_urdf(entry.name)
        except UrdfDynError as exc:
            print(f"{entry.name}: cannot be read: {exc}")
            continue
        counts = collections.Counter((f.severity, f.code) for f in report.findings
                                     if f.severity != "info")
        summary = "; ".join(f"{s} {c} x{n}" for (s, c), n in sorted(counts.items()))
        print(f"{entry.name}: {len(report.errors)} errors, {len(report.warnings)} warnings"
              + (f": {summary}" if summary else ""))
        if verbose:
            for f in report.errors:
                print(f"    {f.code} ({f.where()}): {f.message}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
