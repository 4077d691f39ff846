"""What lint finds: :class:`Finding`, the :class:`InspectReport`, severities and tolerances.

Every finding is data (severity, code, message, link/joint, line); the report holds the tree
(links, joints), per-link mass properties and the findings, and renders itself as text
(:meth:`InspectReport.to_text`) and JSON (:meth:`InspectReport.to_json`).

Inertia consistency (for a link with ``<inertial>``): mass > 0 and the rotational inertia about
the COM positive definite with principal moments satisfying the triangle inequality
``I₁ + I₂ ≥ I₃``, which together are equivalent to a positive-definite pseudo-inertia matrix
(Wensing et al., 2017). Violations beyond :data:`INERTIA_RTOL` (relative) and
:data:`INERTIA_ATOL` (absolute) are errors; a point mass or thin
rod (a zero principal moment, or equality in the triangle inequality) is a warning.

The codes and what each means are listed in :mod:`urdfdyn.lint.inspect` (and the schema codes
in :mod:`urdfdyn.lint.rules_schema`): one list, not two.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from .._util.jsonio import dumps, to_jsonable
from .._util.tables import escape, html_table, text_table
from ..model.urdf_tree import UrdfTree

__all__ = ["Finding", "InspectReport", "INERTIA_RTOL", "INERTIA_ATOL", "SEVERITIES"]

INERTIA_RTOL = 1e-6
"""Relative slack (to the largest principal moment) before an inertia violation is an error:
URDF numbers are printed with 6-8 digits, so an exact limit case (a thin rod, a point mass)
rounds to either side of it."""

INERTIA_ATOL = 1e-12
"""Absolute slack [kg·m²]: moments below it are zero (a point mass written as 1e-20-ish noise,
as real models do), far below any physical part (a 1 g, 1 mm bead has ~1e-10 kg·m²)."""

SEVERITIES = ("error", "warning", "info")
"""Finding severities: an ``error`` makes ``urdfdyn inspect`` exit 1."""


@dataclass
class Finding:
    """One problem found. ``severity`` is ``error`` (exit 1), ``warning`` or ``info``."""

    severity: str
    code: str
    message: str
    link: str | None = None
    joint: str | None = None
    line: int | None = None

    def where(self) -> str:
        """Where it is, e.g. ``"link l1, line 8"`` (``""`` when unknown)."""
        parts = []
        if self.link is not None:
            parts.append(f"link {self.link}")
        if self.joint is not None:
            parts.append(f"joint {self.joint}")
        if self.line is not None:
            parts.append(f"line {self.line}")
        return ", ".join(parts)


@dataclass
class InspectReport:
    """The result of :func:`inspect_urdf`.

    Attributes:
        source: what was inspected (path or robot name); ``path`` the URDF file.
        robot: the ``<robot name>``.
        root: the root link, or ``None``.
        links: per link: name, mass [kg], com [m] (link frame), inertia (3×3 about the COM in
            link-frame axes) [kg·m²], principal moments, line.
        joints: per joint: name, type, parent, child, origin xyz [m] / rpy [rad], axis, limits,
            mimic, line, depth in the tree.
        total_mass: sum of link masses [kg].
        findings: the :class:`Finding` list.
        floating_base: whether the robot is loaded with a free-flyer root (names only).
        mimic: how mimic joints were read, ``"coupled"`` (no DOF of their own) or
            ``"independent"``.
        cut: joints whose subtrees were left out of the file (an example-robot-data variant
            such as ``talos_legs``, :func:`urdfdyn.model.robot_names.read_entry_urdf`), or ``()``.
    """

    source: str
    path: str | None
    robot: str
    root: str | None = None
    links: list[dict] = field(default_factory=list)
    joints: list[dict] = field(default_factory=list)
    total_mass: float = 0.0
    findings: list[Finding] = field(default_factory=list)
    floating_base: bool = False
    mimic: str = "coupled"
    cut: tuple[str, ...] = ()

    @property
    def dof(self) -> int:
        """Velocity coordinates (nv) of the model :func:`urdfdyn.load` builds.

        Read from the joint table: 1 per revolute, continuous or prismatic joint (none for a
        coupled mimic joint), 6 per floating joint and for the free-flyer root, 3 per planar.
        When the mimic joints cannot be coupled (:attr:`coupling_refused`), they count as free:
        ``--mimic independent`` is the only way to load the robot.
        """
        from ..model.limits import JOINT_DOF
        total = 6 if self.floating_base else 0
        coupled = self.mimic == "coupled" and not self.coupling_refused
        for j in self.joints:
            if coupled and j.get("mimic") and j["type"] != "fixed":
                continue
            total += JOINT_DOF.get(j["type"] or "", 0)
        return total

    @property
    def coupling_refused(self) -> bool:
        """Read coupled, but Pinocchio cannot couple the mimic joints (a ``bad-mimic`` error).

        :func:`urdfdyn.load` then refuses the robot unless ``mimic="independent"``.
        """
        return self.mimic == "coupled" and any(
            f.code == "bad-mimic" and f.severity == "error" for f in self.findings)

    @property
    def errors(self) -> list[Finding]:
        """The findings of severity ``error``."""
        return [f for f in self.findings if f.severity == "error"]

    @property
    def warnings(self) -> list[Finding]:
        """The findings of severity ``warning``."""
        return [f for f in self.findings if f.severity == "warning"]

    @property
    def passed(self) -> bool:
        """True when there is no error (warnings allowed)."""
        return not self.errors

    def codes(self, severity: str | None = None) -> list[str]:
        """The codes of the findings (of one ``severity``, or all), in order."""
        return [f.code for f in self.findings if severity is None or f.severity == severity]

    def to_dict(self) -> dict:
        """Plain data (non-finite numbers as the strings ``"nan"``, ``"inf"``, ``"-inf"``)."""
        data = asdict(self)
        data["n_errors"], data["n_warnings"] = len(self.errors), len(self.warnings)
        data["passed"] = self.passed
        return to_jsonable(data)

    def to_json(self, indent: int = 2) -> str:
        """:meth:`to_dict` as JSON text."""
        return dumps(self.to_dict(), indent=indent)

    def to_text(self, *, quiet: bool = False) -> str:
        """The report as text: summary, tree and link table (unless ``quiet``), findings."""
        moving = [j for j in self.joints if j["type"] not in ("fixed", None)]
        base = "floating base" if self.floating_base else "fixed base"
        mimics = sum(1 for j in moving if j.get("mimic"))
        mimic = (f" ({mimics} mimic joint{'s' * (mimics != 1)} {self.mimic})" if mimics else "")
        if mimics and self.coupling_refused:   # the DOF are --mimic independent's (see dof)
            mimic = (f" ({mimics} mimic joint{'s' * (mimics != 1)} not coupled: Pinocchio "
                     "cannot couple them (bad-mimic); counted free, as --mimic independent "
                     "loads them)")
        cut = (f" without the subtree{'s' * (len(self.cut) > 1)} of {', '.join(self.cut)}"
               if self.cut else "")
        lines = [f"{self.robot or '(unnamed)'} ({self.path or self.source}{cut}): {base}, "
                 f"{len(self.links)} links, {len(self.joints)} joints ({len(moving)} moving), "
                 f"{self.dof} DOF{mimic}, total mass {self.total_mass:.6g} kg"]
        if not quiet:
            lines += ["", "tree:", f"  {self.root or '(no root)'}", *self._tree_lines(),
                      "", "links:"]
            rows = [[link["name"], f"{link['mass']:.6g}" if link["has_inertial"] else "(none)",
                     _fmt(link["com"]), _fmt(link["principal_moments"])] for link in self.links]
            lines += text_table(["name", "mass [kg]", "com [m]",
                                 "principal moments about the COM [kg·m²]"], rows,
                                align="<><<", indent="  ")
        errors, warnings = len(self.errors), len(self.warnings)
        lines += ["", f"findings: {errors} error{'s' * (errors != 1)}, {warnings} "
                      f"warning{'s' * (warnings != 1)}"]
        order = {"error": 0, "warning": 1, "info": 2}
        for f in sorted(self.findings, key=lambda f: order.get(f.severity, 3)):
            where = f.where()
            lines.append(f"  {_MARK.get(f.severity, f.severity)} {f.code}"
                         f"{' (' + where + ')' if where else ''}: {f.message}")
        lines.append("PASS: no errors" if self.passed else "FAIL: errors found")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        """Jupyter: the summary line, the link and joint tables and the findings, as HTML."""
        summary = self.to_text(quiet=True).splitlines()[0]
        links = html_table(["link", "mass [kg]", "com [m]", "principal moments [kg·m²]"],
                           ([link["name"], f"{link['mass']:.6g}" if link["has_inertial"]
                             else "(none)", _fmt(link["com"]), _fmt(link["principal_moments"])]
                            for link in self.links), caption="links")
        joints = html_table(["joint", "type", "parent", "child", "axis", "mimics"],
                            ([j["name"], j["type"] or "?", j["parent"] or "-", j["child"] or "-",
                              _fmt(j.get("axis"), 3), j.get("mimic") or "-"]
                             for j in self.joints), caption="joints")
        findings = html_table(["severity", "code", "where", "message"],
                              ([f.severity, f.code, f.where() or "-", f.message]
                               for f in self.findings),
                              caption=f"findings: {len(self.errors)} errors, "
                                      f"{len(self.warnings)} warnings")
        verdict = "PASS: no errors" if self.passed else "FAIL: errors found"
        return (f"<p><b>{escape(summary)}</b></p>{links}{joints}{findings}"
                f"<p><b>{verdict}</b></p>")

    def _tree_lines(self) -> list[str]:
        """One line per joint below the root, indented by depth (children by joint name)."""
        kept = [j for j in self.joints if j["parent"] is not None and j["child"] is not None]
        tree = UrdfTree.build([link["name"] for link in self.links],
                              [(j["name"], j["parent"], j["child"]) for j in kept])
        lines = []
        for edge, depth in tree.walk(self.root) if self.root else ():
            j = kept[edge.index]
            extra = []
            if j.get("axis") is not None:
                extra.append(f"axis {_fmt(j['axis'], 3)}")
            lim = j.get("limit")
            if lim and j["type"] in ("revolute", "prismatic"):
                extra.append(f"limits [{lim.get('lower')}, {lim.get('upper')}]")
            if j.get("mimic"):
                extra.append(f"mimics {j['mimic']}")
            detail = ", ".join([j["type"] or "?"] + extra)
            lines.append(f"{'  ' * (depth + 2)}{j['name']} ({detail}) -> {j['child']}")
        return lines


_MARK = {"error": "ERROR", "warning": "warn ", "info": "info "}


def _fmt(values, digits: int = 4) -> str:
    if values is None:
        return "-"
    return "[" + ", ".join(f"{v:.{digits}g}" for v in values) + "]"
