"""`urdfdyn audit NAME` on every fixed-base example-robot-data robot: one Markdown table.

For every fixed-base robot urdfdyn can load by name, the import audit
(:func:`urdfdyn.audit.run.audit_urdf`) compares each installed peer (MuJoCo, PyBullet, Drake) in
both readings with Pinocchio. One row per robot and peer reading: the largest relative error per
quantity (M, g, C·dq, τ, ddq, total mass; ``!`` above the audit's tolerance), the status, and
the check names of the findings that explain it. Every UNEXPLAINED disagreement is listed after
the table.

Usage: python scripts/audit_all_robots.py [--samples N] [--seed S] [--only NAME,NAME]
    [--mimic independent|coupled] [--floating] (floating-base robots instead of fixed ones)
"""

from __future__ import annotations

import argparse
import math
import sys
import time

QUANTITIES = ("M", "g", "Cdq", "tau", "ddq", "mass")


def _cell(result, key: str) -> str:
    value = result.errors.get(key)
    if value is None:
        return "-"
    if math.isinf(value):
        return "inf !"
    tol = result.tolerances.get(key)
    return f"{value:.1e}" + (" !" if tol is not None and value > tol else "")


def main(argv: list[str] | None = None) -> int:
    """Audit every robot; print the table and the unexplained findings."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", default="", help="comma-separated robot names")
    parser.add_argument("--mimic", default="independent", choices=("independent", "coupled"))
    parser.add_argument("--floating", action="store_true", help="floating-base robots instead")
    args = parser.parse_args(argv)
    from urdfdyn.audit.run import audit_urdf
    from urdfdyn.errors import UrdfDynError
    from urdfdyn.model.robot_names import robot_entries

    only = {x.strip() for x in args.only.split(",") if x.strip()}
    print(f"`urdfdyn audit NAME`: {args.samples} random states per robot (seed {args.seed}), "
          f"mimic joints {args.mimic}; max relative error vs Pinocchio ('!' above tolerance)\n")
    print("| robot | peer | reading | " + " | ".join(QUANTITIES) + " | status | explained by |")
    print("|---|---|---|" + "---:|" * len(QUANTITIES) + "---|---|")
    unexplained: list[str] = []
    skipped: list[str] = []
    start = time.perf_counter()
    for entry in robot_entries():
        if (only and entry.name not in only) or entry.floating != args.floating:
            continue
        if entry.urdf is None:
            skipped.append(f"{entry.name}: {' '.join(entry.note.split())}")
            continue
        try:
            report = audit_urdf(entry.name, samples=args.samples, seed=args.seed,
                                load_options={"mimic": args.mimic})
        except UrdfDynError as exc:
            skipped.append(f"{entry.name}: {str(exc).splitlines()[0][:160]}")
            continue
        for result in report.results:
            checks = sorted({f.code for f in report.findings
                             if f.peer == result.peer and f.reading == result.reading})
            status = result.status if result.status != "failed" else f"failed: {result.error[:60]}"
            print(f"| {entry.name} | {result.peer} | {result.reading} | "
                  + " | ".join(_cell(result, q) for q in QUANTITIES)
                  + f" | {status} | {', '.join(checks) or '-'} |")
        for finding in report.unexplained:
            unexplained.append(f"{entry.name}: {finding.peer} ({finding.reading}): "
                               f"{' '.join(finding.message.split())[:240]}")
        sys.stdout.flush()
    print(f"\n{len(unexplained)} unexplained disagreement(s)"
          + (":" if unexplained else "."))
    for line in unexplained:
        print(f"- {line}")
    if skipped:
        print(f"\nnot audited ({len(skipped)}):")
        for line in skipped:
            print(f"- {line}")
    print(f"\n({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
