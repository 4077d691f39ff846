"""`urdfdyn check NAME --engine tree` on every example-robot-data robot: a Markdown table.

For every robot urdfdyn can load by name (fixed and floating base), urdfdyn's tree engine is
cross-checked against Pinocchio (:func:`urdfdyn.check.crosscheck.crosscheck`, as ``urdfdyn check``
does) and one row printed: robot, base, nv, verdict, the largest relative error over the quantities
compared with Pinocchio (M, C·dq, g, tau, ddq, KE, PE), the largest of the terms not solved through
M (all but ddq: rounding only), the time of the check, and a note (the failed rows, or why a robot
cannot be checked).

Usage: python scripts/check_all_robots.py [--samples N] [--seed S] [--only NAME,NAME]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

QUANTITIES = ("M", "C·dq", "g", "tau", "ddq", "KE", "PE")


def check_robot(name: str, samples: int, seed: int) -> dict:
    """One robot's row: base, nv, verdict, max relative error, seconds, note."""
    import urdfdyn as ud
    from urdfdyn.check.crosscheck import crosscheck
    from urdfdyn.engines.base import massless_joints
    from urdfdyn.engines.registry import build_engine
    from urdfdyn.errors import UrdfDynError

    row: dict = {"name": name, "nv": None, "verdict": "-", "error": None, "direct": None,
                 "seconds": None, "note": ""}
    start = time.perf_counter()
    freed = False
    try:
        try:
            robot = ud.load(name, geometry=False)
        except UrdfDynError as exc:
            if "bad-mimic" not in str(exc):
                raise
            # mimic joints Pinocchio cannot couple: `urdfdyn check NAME --mimic independent`
            robot, freed = ud.load(name, geometry=False, mimic="independent"), True
        row["base"] = "floating" if robot.floating_base else "fixed"
        row["nv"] = robot.nv
        engine = build_engine("tree", robot)     # as `urdfdyn check NAME --engine tree`
        reference = ud.PinocchioDynamics(robot)
        report = crosscheck(engine, reference, samples=samples, seed=seed)
    except UrdfDynError as exc:   # e.g. M singular: the check refuses the model (exit 2)
        text = " ".join(str(exc).split()).removeprefix(f"{name}: ")
        row["verdict"], row["note"] = "not checked", text.split(" (their diagonal")[0]
        row["seconds"] = time.perf_counter() - start
        return row
    row["seconds"] = time.perf_counter() - start
    compared = [r for r in report.rows if r.kind == "reference" and r.quantity in QUANTITIES
                and not r.error]
    row["error"] = max((r.max_rel for r in compared), default=None)
    row["direct"] = max((r.max_rel for r in compared if r.quantity != "ddq"), default=None)
    row["verdict"] = "PASS" if report.passed else "FAIL"
    notes = []
    for r in report.failures():
        why = f"; {r.diagnosis[0]}" if r.diagnosis else ""
        notes.append(f"{r.quantity} fails{why}")
    for r in report.rows:   # states with κ(M) > 1e8: held to the κ-scaled tolerance, shown apart
        if r.quantity == "ddq (ill-conditioned)":
            notes.append(f"ddq at ill-conditioned states (κ(M) up to {r.kappa:.0e}): "
                         f"{r.max_rel:.1e} relative (tolerance {r.tolerance:.0e})")
    if not report.passed:
        M = reference.mass_matrix(np.full(robot.nv, 0.1))
        massless = massless_joints(M, reference.joint_names)
        if massless:
            notes.append(f"M singular: {', '.join(massless[:4])} move no mass")
    if report.warnings:
        notes.append(report.warnings[0].split(".")[0])
    if freed:
        notes.append("--mimic independent (Pinocchio cannot couple its mimic joints)")
    elif robot.mimic_joints:
        k = len(robot.mimic_joints)
        notes.append(f"{k} mimic joint{'' if k == 1 else 's'} coupled")
    row["note"] = " ".join("; ".join(notes).split())
    return row


def main(argv=None) -> int:
    from urdfdyn.model.robot_names import robot_entries

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100, help="random states per robot")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", default="", help="comma-separated robot names")
    args = parser.parse_args(argv)
    only = {x.strip() for x in args.only.split(",") if x.strip()}
    print(f"`urdfdyn check NAME --engine tree`: {args.samples} random states per robot "
          f"(seed {args.seed}); max rel error over {', '.join(QUANTITIES)} (ddq through a solve "
          "with M), and over all but ddq\n")
    print("| robot | base | nv | verdict | max rel error | without ddq | time [s] | note |")
    print("|---|---|---:|---|---:|---:|---:|---|")
    counts: dict[str, int] = {}
    for entry in robot_entries():
        if only and entry.name not in only:
            continue
        base = "floating" if entry.floating else "fixed"
        if entry.urdf is None:
            row = {"name": entry.name, "base": base, "nv": None, "verdict": "not checked",
                   "error": None, "direct": None, "seconds": None,
                   "note": " ".join(entry.note.split())}
        else:
            row = check_robot(entry.name, args.samples, args.seed)
            row.setdefault("base", base)
        counts[row["verdict"]] = counts.get(row["verdict"], 0) + 1
        error, direct = ("-" if row[k] is None else f"{row[k]:.1e}" for k in ("error", "direct"))
        seconds = "-" if row["seconds"] is None else f"{row['seconds']:.2f}"
        print(f"| {row['name']} | {row['base']} | {row['nv'] or '-'} | {row['verdict']} | "
              f"{error} | {direct} | {seconds} | {row['note'].replace('|', '/')} |", flush=True)
    print("\n" + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
