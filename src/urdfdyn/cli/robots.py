"""``urdfdyn robots``: the example-robot-data robots urdfdyn can load by name."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("robots", help="list the example-robot-data robots loadable by name",
                       description="List every example-robot-data robot with its base (fixed or "
                                   "floating) and size (nq, nv), read through urdfdyn's own "
                                   "loader (each URDF is screened and built by Pinocchio; no "
                                   "meshes are loaded, nothing is cached). Robots that cannot "
                                   "be loaded are listed with the reason.")
    p.add_argument("--json", metavar="PATH", help="also write the list as JSON")
    p.set_defaults(run=run)


def robot_table():
    """Rows ``{name, base, nq, nv, urdf, note, error}`` for every example-robot-data robot."""
    from ..errors import UrdfDynError
    from ..model.robot import load
    from ..model.robot_data import robot_entries

    rows = []
    for entry in robot_entries():
        row = {"name": entry.name, "base": "floating" if entry.floating else "fixed",
               "nq": None, "nv": None, "urdf": entry.urdf, "note": entry.note, "error": None}
        if entry.urdf is None:
            row["error"] = entry.note
            row["note"] = ""
        else:
            try:
                robot = load(entry.name, geometry=False)
                row["nq"], row["nv"] = robot.nq, robot.nv
            except UrdfDynError as exc:
                row["error"] = str(exc)
        rows.append(row)
    return rows


def run(args) -> int:
    import json

    from .._util.files import atomic_write_text

    rows = robot_table()
    ok = [r for r in rows if r["error"] is None]
    bad = [r for r in rows if r["error"] is not None]
    width = max(len(r["name"]) for r in rows)
    print(f"{'name':<{width}}  base      nq   nv  note")
    for r in ok:
        print(f"{r['name']:<{width}}  {r['base']:<8}  {r['nq']:>3}  {r['nv']:>3}  {r['note']}")
    if bad:
        print(f"\nnot loadable ({len(bad)}):")
        for r in bad:
            print(f"  {r['name']}: {r['error']}")
    print(f"\n{len(ok)} robots loadable by name, e.g. `urdfdyn inspect {ok[0]['name']}`"
          if ok else "\nno robot loadable")
    if args.json:
        atomic_write_text(args.json, json.dumps(rows, indent=2) + "\n")
    return 0
