"""Tree engine vs Pinocchio on every example-robot-data robot: the table of max relative errors.

(Fixed and floating bases; ``scripts/check_all_robots.py`` prints the verdicts and times of
``urdfdyn check NAME --engine tree``.)

Usage: python scripts/tree_sweep.py [--samples N] [--markdown]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def sweep(samples: int = 200, seed: int = 0):
    """Rows (name, nv, base, errors by quantity or None, skip reason or None, seconds)."""
    import urdfdyn as ud
    from urdfdyn.errors import UrdfDynError
    from urdfdyn.model.robot_names import robot_entries

    rows = []
    for entry in robot_entries():
        start = time.perf_counter()
        row = {"name": entry.name, "nv": None, "base": "floating" if entry.floating else "fixed",
               "errors": None, "skip": None, "mimic": False}
        if entry.urdf is None:
            row["skip"] = entry.note
            rows.append(row)
            continue
        try:
            robot = ud.load(entry.name, geometry=False)
            row["nv"] = robot.nv
            engine = ud.build_engine("tree", robot)   # mimic joints coupled, as loaded
            row["mimic"] = bool(robot.mimic_joints)
            reference = ud.PinocchioDynamics(robot)
            report = ud.crosscheck(engine, reference, samples=samples, seed=seed)
        except UrdfDynError as exc:   # e.g. M singular (links without <inertial>)
            row["skip"] = str(exc)
            rows.append(row)
            continue
        M = reference.mass_matrix(np.full(robot.nv, 0.1))
        row["singular"] = bool(np.linalg.matrix_rank(M) < robot.nv)
        row["errors"] = {r.quantity: r.max_rel for r in report.rows}
        row["passed"] = {r.quantity: r.passed for r in report.rows}
        row["seconds"] = time.perf_counter() - start
        rows.append(row)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--samples", type=int, default=200)
    args = parser.parse_args(argv)
    rows = sweep(args.samples)
    q = ("M", "tau", "g", "ddq", "C·dq")
    print("| robot | DOF | base | " + " | ".join(f"{x} rel err" for x in q) + " | note |")
    print("|---|---|---|" + "---|" * len(q) + "---|")
    for r in rows:
        if r["errors"] is None:
            print(f"| {r['name']} | {r['nv'] or '-'} | {r['base']} | "
                  + " | ".join("-" for _ in q) + f" | skipped: {r['skip']} |")
        else:
            cells = [f"{r['errors'].get(x, float('nan')):.1e}" for x in q]
            note = "mimic joints coupled" if r["mimic"] else ""
            bad = [x for x in q if x in r["passed"] and not r["passed"][x]]
            if r.get("singular") and bad == ["ddq"]:
                note = (note + "; " if note else "") + ("M singular (links without <inertial>, "
                                                         "see `urdfdyn inspect`): ddq undefined")
            elif bad:
                note = (note + "; " if note else "") + "FAIL " + ",".join(bad)
            print(f"| {r['name']} | {r['nv']} | {r['base']} | " + " | ".join(cells)
                  + f" | {note} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
