"""``urdfdyn audit --fix-for PEER``: write the peer's copy, then prove what it is: :func:`fix_copy`.

Two checks of the copy, each by a machinery the project already has:

1. **Is it the same robot?** :func:`urdfdyn.diff.diff_urdfs` between the original and the copy,
   both read by urdfdyn (the audit's mimic reading): the largest relative change of M, g, C·dq,
   the total mass and the centre of mass over seeded states. At most the audit's tolerance
   (:data:`~urdfdyn.audit.compare.TOLERANCE`) the copy *reads as the original*; above it the copy
   is *a different robot*, and every link whose mass properties changed is named with the fix
   that changed it.
2. **Does the peer read it as urdfdyn does?** The import audit of the copy with that peer, both
   readings (as-loaded: the peer's defaults, which is what a copy is for; as-intended). Every
   finding left is either a behaviour no file change can remove
   (:func:`~urdfdyn.audit.unfixable.why_unfixable`, with the reason) or a failure: an
   UNEXPLAINED disagreement, or a behaviour the copy should have removed.

Exit code (:attr:`FixReport.exit_code`): 0 when nothing is left or everything left cannot be
fixed in the file (also when the peer is not installed: the copy is written, not audited), 1
when a failure is left, or when the copy's M is singular (a fix left a joint that moves no mass,
e.g. Drake's zeroed tensor of a mass-0 link that was its joint's only inertia): the copy is
written and reported as *a different robot whose M is singular: not audited* (not exit 2: the
input was read; it is the copy that no audit can read).
"""

from __future__ import annotations

import inspect
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from urdfdyn.audit.compare import TOLERANCE
from urdfdyn.audit.explain import Finding
from urdfdyn.audit.report import AuditReport
from urdfdyn.errors import InvalidModel

__all__ = ["FixReport", "Left", "classify", "fix_copy", "DIFF_SAMPLES"]

DIFF_SAMPLES = 50
"""Random states of the original-vs-copy comparison (every change a fix makes to a link's mass
properties moves M or g at almost every state)."""


@dataclass(frozen=True)
class Left:
    """A finding left on the audit of the copy.

    Attributes:
        finding: the audit's finding.
        kind: ``"cannot"`` (no file change removes it: :attr:`reason` says why) or
            ``"failure"`` (UNEXPLAINED, or a behaviour the copy should have removed: the audit
            lists a behaviour only when its measured effect needs it, so none is excused by
            another).
        reason: why no file change removes it (``"cannot"`` only).
    """

    finding: Finding
    kind: str
    reason: str = ""

    def as_dict(self) -> dict[str, object]:
        """JSON-ready values."""
        return {**self.finding.as_dict(), "kind": self.kind, "reason": self.reason or None}


def classify(findings: list[Finding], *, floating: bool, root: str | None) -> list[Left]:
    """Each finding left on a copy's audit as ``"cannot"`` or ``"failure"``.

    Args:
        findings: the copy's findings.
        floating: whether the base is floating.
        root: the copy's root link.
    """
    from urdfdyn.audit.unfixable import why_unfixable

    reasons = [why_unfixable(f, floating=floating, root=root) for f in findings]
    out = []
    for f, why in zip(findings, reasons, strict=True):
        if why:
            out.append(Left(f, "cannot", why))
        else:
            out.append(Left(f, "failure"))
    return out


@dataclass
class FixReport:
    """What ``--fix-for PEER`` wrote and what the copy is.

    Attributes:
        source: the original (path or robot name).
        peer: the peer the copy is for.
        output: the copy's path.
        floating: whether the base is floating.
        changes: the fix's changes, one line each (link or joint and line).
        largest_change: the largest relative change of M, g, C·dq, total mass, COM from the
            original to the copy, as urdfdyn reads both.
        rows: per quantity ``{"quantity", "relative", "absolute", "unit"}`` of that comparison.
        reasons: when the copy is a different robot: per changed link, what changed and the
            fix's line that changed it.
        diff_notes: the comparison's notes (e.g. different degrees of freedom).
        other: what the copy changes outside M, g, C·dq (a joint's damping, friction, limits
            or mimic; links and joints added or removed), one line each.
        audit: the copy's audit, ``None`` when the peer is not installed.
        absent: the install hint of an absent peer (else ``""``).
        left: the findings left on the copy's audit.
        singular: when the copy's M is singular: urdfdyn's message naming the joints that move
            no mass (the copy is then not audited); else ``""``.
    """

    source: str
    peer: str
    output: str
    floating: bool
    changes: list[str]
    largest_change: float
    rows: list[dict[str, Any]]
    reasons: list[str]
    diff_notes: list[str] = field(default_factory=list)
    other: list[str] = field(default_factory=list)
    audit: AuditReport | None = None
    absent: str = ""
    left: list[Left] = field(default_factory=list)
    singular: str = ""

    @property
    def same_robot(self) -> bool:
        """The copy reads, in urdfdyn, as the original (within the audit's tolerance)."""
        return self.largest_change <= TOLERANCE and not self.diff_notes

    def reading_verdict(self, reading: str) -> str:
        """The verdict of one reading of the copy.

        Returns:
            ``"pass"``, ``"cannot"`` (only what no file change removes is left), ``"FAIL"``, or
            ``"-"`` (not audited).
        """
        if self.audit is None:
            return "-"
        results = [r for r in self.audit.results if r.reading == reading]
        if not results:
            return "-"
        mine = [x for x in self.left if x.finding.reading == reading]
        if all(r.status == "agree" for r in results) and not mine:
            return "pass"
        if mine and all(x.kind != "failure" for x in mine):
            return "cannot"
        return "FAIL"

    @property
    def failures(self) -> list[Left]:
        """What is left that no known reason excuses."""
        return [x for x in self.left if x.kind == "failure"]

    @property
    def exit_code(self) -> int:
        """0: the copy passes, or only what no file change can remove is left; else 1.

        1: a failure, or the copy's M is singular (not audited).
        """
        return 1 if self.failures or self.singular else 0

    def _robot_lines(self) -> list[str]:
        worst = max(self.rows, key=lambda r: r["relative"], default=None)
        where = "" if worst is None or worst["relative"] == 0 else f" ({worst['quantity']})"
        if self.same_robot:
            return [f"the copy reads as the original: max change {self.largest_change:.1e}"
                    f"{where} relative (urdfdyn's M, g, C·dq, total mass, COM; tolerance "
                    f"{TOLERANCE:g})"]
        lines = [f"the copy is a different robot: max change {self.largest_change:.1e}{where} "
                 "relative (urdfdyn's reading of the original and of the copy):"]
        lines += [f"  {r['quantity']}: {r['relative']:.1e} relative ({r['absolute']:.3g} "
                  f"{r['unit']})" for r in self.rows if r["relative"] > TOLERANCE]
        lines += [f"  {n}" for n in self.diff_notes]
        lines += [f"  {reason}" for reason in self.reasons]
        return lines

    def _other_lines(self) -> list[str]:
        if not self.other:
            return []
        return ["outside M, g and C·dq the copy changes:"] + [f"  {x}" for x in self.other]

    def _left_lines(self) -> list[str]:
        lines = []
        for x in self.left:
            f = x.finding
            where = f" link {f.link!r}" if f.link else (f" joint {f.joint!r}" if f.joint else "")
            head = f"[{f.reading}] {f.code} ({', '.join(f.quantities)}){where}"
            if x.kind == "cannot":
                lines.append(f"  {head}: cannot be fixed in the file: {x.reason}")
            else:
                lines.append(f"  {head}: NOT FIXED: {' '.join(f.message.split())}")
        return lines

    def to_text(self) -> str:
        """The summary ``--fix-for`` prints after the copy's audit."""
        lines = self._robot_lines() + self._other_lines()
        if self.singular:
            what = ("the copy reads as the original, whose M is singular too" if self.same_robot
                    else "the copy is a different robot whose M is singular")
            lines.append(f"FAIL: {what}: not audited ({self.singular})")
            return "\n".join(lines) + "\n"
        if self.audit is None:
            lines.append(f"the copy was not audited: {self.absent}")
            return "\n".join(lines) + "\n"
        verdicts = {r: self.reading_verdict(r) for r in ("as-loaded", "as-intended")}
        words = {"pass": "PASS", "cannot": "explained, cannot be fixed in the file",
                 "FAIL": "FAIL", "-": "not compared"}
        lines.append(f"{self.peer} reading {self.output}: as-loaded (its defaults) "
                     f"{words[verdicts['as-loaded']]}; as-intended "
                     f"{words[verdicts['as-intended']]}")
        if self.left:
            lines.append("left on the copy:")
            lines += self._left_lines()
        if self.failures:
            lines.append(f"FAIL: {len(self.failures)} finding(s) left that the copy should not "
                         "have (UNEXPLAINED, or a behaviour a file change removes)")
        return "\n".join(lines) + "\n"

    def as_dict(self) -> dict[str, object]:
        """The result as JSON-ready values (the copy's audit included)."""
        return {"source": self.source, "peer": self.peer, "output": self.output,
                "floating": self.floating, "changes": list(self.changes),
                "same_robot": self.same_robot, "largest_change": self.largest_change,
                "tolerance": TOLERANCE, "rows": list(self.rows), "reasons": list(self.reasons),
                "diff_notes": list(self.diff_notes), "other": list(self.other),
                "readings": {r: self.reading_verdict(r) for r in ("as-loaded", "as-intended")},
                "left": [x.as_dict() for x in self.left], "absent": self.absent or None,
                "singular": self.singular or None, "exit_code": self.exit_code,
                "audit": None if self.audit is None else self.audit.as_dict()}

    def to_json(self) -> str:
        """:meth:`as_dict` as JSON."""
        from urdfdyn._util.jsonio import dumps

        return dumps(self.as_dict())


class _PackagedPeer:
    """A peer that reads the copy with the original's package folders.

    A copy written elsewhere then still finds its ``package://`` meshes; picklable, for the
    audit's spawned children.
    """

    def __init__(self, peer: Any, package_dirs: tuple[str, ...]):
        self.peer, self.package_dirs = peer, package_dirs
        self.name: str = str(peer.name)

    def available(self) -> str | None:
        return self.peer.available()

    def load(self, urdf_path: str, reading: str, *, floating: bool) -> Any:
        if "package_dirs" in inspect.signature(self.peer.load).parameters:
            return self.peer.load(urdf_path, reading, floating=floating,
                                  package_dirs=self.package_dirs)
        return self.peer.load(urdf_path, reading, floating=floating)

    def fix(self, urdf_text: str, **options: Any) -> tuple[str, list[str]]:
        return self.peer.fix(urdf_text, **options)


_NAMED = re.compile(r"link '([^']+)'")


def _reasons(diff: Any, changes: list[str]) -> list[str]:
    """Per link whose mass properties changed: what changed, and the fix's words for it."""
    out = []
    seen: set[str] = set()
    for change in diff.changes:
        if change.element != "link" or change.field not in ("mass", "com", "inertia"):
            continue
        why = [c for c in changes if change.name in _NAMED.findall(c)]
        if not why or change.name in seen:
            continue   # a carrier link the fix moved an inertia to: the same body
        seen.add(change.name)
        unit = {"mass": "kg", "com": "m", "inertia": "kg·m² (largest entry)"}[change.field]
        size = "" if change.size is None else f" changes by {change.size:.3g} {unit}"
        out.append(f"link {change.name!r}: {change.field}{size}: {why[0]}")
    return out


_JOINT_WHY = {"dynamics.damping": "urdfdyn simulate --damping applies it",
              "dynamics.friction": "urdfdyn simulate --damping applies it",
              "mimic": "urdfdyn --mimic coupled reads it"}


def _other(diff: Any, changes: list[str]) -> list[str]:
    """What the copy changes outside M, g, C·dq (see :attr:`FixReport.other`)."""
    out = []
    added = [f"{c.element} {c.name!r}" for c in diff.changes if c.field in ("added", "removed")]
    if added:
        out.append(f"{len(added)} link(s)/joint(s) added or removed ({', '.join(added[:4])}"
                   f"{', ...' if len(added) > 4 else ''}): links on fixed joints, which urdfdyn "
                   "merges into their body: the comparison above includes them")
    for c in diff.changes:
        if c.element != "joint" or c.field in ("added", "removed"):
            continue
        why = _JOINT_WHY.get(c.field, "")
        out.append(c.describe("original", "copy") + (f" ({why})" if why else ""))
    return out


def _compare(original: Any, output: str, options: Mapping[str, Any], samples: int,
             seed: int) -> tuple[float, list[dict[str, Any]], Any]:
    from urdfdyn.diff import diff_urdfs

    diff = diff_urdfs(original, output, samples=samples, seed=seed,
                      package_dirs=options.get("package_dirs"),
                      floating_base=bool(original.floating_base),
                      mimic=original.mimic)
    rows: list[dict[str, Any]] = [{"quantity": r.quantity, "relative": r.relative,
                                   "absolute": r.absolute, "unit": r.unit} for r in diff.rows]
    return float(diff.largest_relative), rows, diff   # diff --fail-above's quantities (GATED)


def fix_copy(source: str, peer_name: str, output: str, *, samples: int, seed: int = 0,
             load_options: Mapping[str, Any] | None = None,
             diff_samples: int = DIFF_SAMPLES) -> FixReport:
    """Write ``peer_name``'s copy of ``source`` to ``output``, compare it, audit it.

    Args:
        source: a URDF path or robot name (as :func:`urdfdyn.load`).
        peer_name: the peer the copy is for.
        output: where the copy goes (written atomically).
        samples: random states of the copy's audit.
        seed: the seed of both checks.
        load_options: keyword arguments of :func:`urdfdyn.load` (``floating_base``,
            ``package_dirs``, ``xacro``, ``mimic``...).
        diff_samples: random states of the original-vs-copy comparison.

    Returns:
        The report (see :class:`FixReport`).

    Raises:
        InvalidInput: an unknown peer.
        InvalidUrdf: the file cannot be read.
    """
    from urdfdyn._util.files import atomic_write_text
    from urdfdyn.audit.peers import get_peers
    from urdfdyn.audit.peers._drake_fix import root_link
    from urdfdyn.audit.run import audit_urdf
    from urdfdyn.model.robot import load
    from urdfdyn.model.urdf_text import parse_urdf_text

    options = dict(load_options or {})
    peer = get_peers([peer_name])[0]
    robot = load(source, geometry=False, **{"mimic": "independent", **options})
    floating = bool(robot.floating_base)
    # a fix that depends on the base (Drake's world link, PyBullet's free root) is told it
    accepts = inspect.signature(peer.fix).parameters
    text, changes = peer.fix(robot.urdf.text, **({"floating": floating} if "floating" in accepts
                                                 else {}))
    atomic_write_text(output, text)
    folder = os.path.dirname(robot.urdf.path) if robot.urdf.path else None
    fixed = {k: v for k, v in options.items() if k not in ("xacro", "xacro_args")}
    fixed["package_dirs"] = list(options.get("package_dirs") or []) + \
        ([folder] if folder else []) + list(robot.package_dirs)
    fixed["floating_base"] = floating
    largest, rows, diff = _compare(robot, output, fixed, diff_samples, seed)
    report = FixReport(source=os.fspath(source), peer=peer.name, output=output,
                       floating=floating, changes=list(changes), largest_change=largest,
                       rows=rows, reasons=[], diff_notes=list(diff.notes))
    if not report.same_robot:
        report.reasons = _reasons(diff, report.changes)
    report.other = _other(diff, report.changes)
    hint = peer.available()
    if hint is not None:
        report.absent = hint
        return report
    packaged = _PackagedPeer(peer, tuple(fixed["package_dirs"]))
    try:
        report.audit = audit_urdf(output, [packaged], samples=samples, seed=seed,
                                  load_options=fixed)
    except InvalidModel as exc:   # the original was read: a fix left a joint moving no mass
        if "singular" not in str(exc):
            raise
        report.singular = str(exc)
        return report
    root = root_link(parse_urdf_text(text).root)
    report.left = classify(list(report.audit.findings), floating=floating, root=root)
    return report
