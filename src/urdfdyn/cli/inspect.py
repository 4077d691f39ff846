"""``urdfdyn inspect``: the kinematic tree, masses, inertias and the problems found (lint)."""

from __future__ import annotations

_MARK = {"error": "ERROR", "warning": "warn ", "info": "info "}


def register(sub) -> None:
    p = sub.add_parser("inspect", help="show a URDF's tree, masses and inertias; lint it",
                       description="Print the link/joint tree (types, axes, limits), each link's "
                                   "mass, centre of mass and inertia, the total mass, and every "
                                   "problem found (inconsistent inertias, links without "
                                   "<inertial>, zero or non-unit axes, mimic and continuous "
                                   "joints, missing meshes, duplicate names, several roots, "
                                   "dangling joints). Exit 0 without errors (warnings allowed), "
                                   "1 when any error is found, 2 on bad input.")
    p.add_argument("source", metavar="SOURCE",
                   help="URDF file or example-robot-data robot name (see `urdfdyn robots`)")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="folder containing the packages of package:// meshes (repeatable)")
    p.add_argument("--floating-base", action="store_true",
                   help="lint a URDF file as a floating-base robot (names know their base)")
    p.add_argument("--json", metavar="PATH", help="also write the report as JSON")
    p.add_argument("--quiet", action="store_true", help="print only the findings")
    p.set_defaults(run=run)


def _fmt(values, digits: int = 4) -> str:
    if values is None:
        return "-"
    return "[" + ", ".join(f"{v:.{digits}g}" for v in values) + "]"


def format_report(report, *, quiet: bool = False) -> str:
    """The report as text: summary, tree, link table, findings."""
    moving = [j for j in report.joints if j["type"] not in ("fixed", None)]
    base = "floating base" if report.floating_base else "fixed base"
    lines = [f"{report.robot or '(unnamed)'} ({report.path or report.source}): {base}, "
             f"{len(report.links)} links, {len(report.joints)} joints ({len(moving)} moving), "
             f"total mass {report.total_mass:.6g} kg"]
    if not quiet:
        lines += ["", "tree:"]
        children: dict = {}
        for j in report.joints:
            children.setdefault(j["parent"], []).append(j)

        def walk(link, indent, seen):
            for j in children.get(link, []):
                if j["name"] in seen:
                    continue
                seen.add(j["name"])
                extra = []
                if j.get("axis") is not None:
                    extra.append(f"axis {_fmt(j['axis'], 3)}")
                lim = j.get("limit")
                if lim and j["type"] in ("revolute", "prismatic"):
                    extra.append(f"limits [{lim.get('lower')}, {lim.get('upper')}]")
                if j.get("mimic"):
                    extra.append(f"mimics {j['mimic']}")
                detail = ", ".join([j["type"] or "?"] + extra)
                lines.append(f"{indent}{j['name']} ({detail}) -> {j['child']}")
                walk(j["child"], indent + "  ", seen)

        lines.append(f"  {report.root or '(no root)'}")
        walk(report.root, "    ", set())
        lines += ["", "links:"]
        width = max([len(x["name"]) for x in report.links] + [4])
        lines.append(f"  {'name':<{width}}  {'mass [kg]':>10}  {'com [m]':<28}  "
                     "principal moments about the COM [kg·m²]")
        for link in report.links:
            mass = f"{link['mass']:.6g}" if link["has_inertial"] else "(none)"
            lines.append(f"  {link['name']:<{width}}  {mass:>10}  {_fmt(link['com']):<28}  "
                         f"{_fmt(link['principal_moments'])}")
    errors, warnings = len(report.errors), len(report.warnings)
    lines += ["", f"findings: {errors} error{'s' * (errors != 1)}, {warnings} "
                  f"warning{'s' * (warnings != 1)}"]
    order = {"error": 0, "warning": 1, "info": 2}
    for f in sorted(report.findings, key=lambda f: order.get(f.severity, 3)):
        where = f.where()
        lines.append(f"  {_MARK.get(f.severity, f.severity)} {f.code}"
                     f"{' (' + where + ')' if where else ''}: {f.message}")
    lines.append("PASS: no errors" if report.passed else "FAIL: errors found")
    return "\n".join(lines)


def run(args) -> int:
    from .._util.files import atomic_write_text
    from ..lint.inspect import inspect_urdf

    from .._util.files import check_writable
    check_writable(args.json)
    report = inspect_urdf(args.source, package_dirs=args.package_dir,
                          floating_base=True if args.floating_base else None)
    print(format_report(report, quiet=args.quiet))
    if args.json:
        atomic_write_text(args.json, report.to_json() + "\n")
    return 0 if report.passed else 1
