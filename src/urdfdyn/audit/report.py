"""AuditReport: every peer × reading × quantity against Pinocchio, then the findings.

Rendered as text (``urdfdyn audit``'s output), Markdown and JSON. An UNEXPLAINED disagreement is
the first line of every rendering.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from urdfdyn.audit.compare import QUANTITIES, TOLERANCE, ReadingResult
from urdfdyn.audit.explain import Finding

__all__ = ["AuditReport", "INSTALL_HINT"]

INSTALL_HINT = "pip install urdfdyn[peers]"
"""How a user installs every peer."""

NO_PEER = "no peer compared (none installed or registered)"


def _cell(result: ReadingResult, key: str) -> str:
    """A table cell: the max relative error, ``-`` when not compared."""
    value = result.errors.get(key)
    if value is None:
        return "-"
    if math.isinf(value):
        return "inf !"   # the peer could not compute it (a finding says why)
    mark = "" if value <= result.tolerances.get(key, TOLERANCE) else " !"
    return f"{value:.1e}{mark}"


@dataclass
class AuditReport:
    """The import audit of one URDF.

    Attributes:
        source: what was audited (a path or a robot name).
        floating: whether the base was floating.
        samples: number of random states.
        seed: their seed.
        results: one per peer and reading (absent peers included, status ``"absent"``).
        findings: the explanations of every disagreement (and the UNEXPLAINED ones).
        notes: extra lines (e.g. mimic joints read as independent).
    """

    source: str
    floating: bool
    samples: int
    seed: int
    results: list[ReadingResult]
    findings: list[Finding]
    notes: list[str] = field(default_factory=list)

    @property
    def unexplained(self) -> list[Finding]:
        """The findings no known behaviour explains."""
        return [f for f in self.findings if not f.explained]

    @property
    def absent(self) -> list[ReadingResult]:
        """One result per peer that is not installed."""
        seen: dict[str, ReadingResult] = {}
        for r in self.results:
            if r.status == "absent":
                seen.setdefault(r.peer, r)
        return list(seen.values())

    @property
    def passed(self) -> bool:
        """Every installed peer's as-intended reading agrees and nothing is unexplained."""
        intended = [r for r in self.results if r.reading == "as-intended" and r.status != "absent"]
        return all(r.status == "agree" for r in intended) and not self.unexplained

    def exit_code(self) -> int:
        """``0`` passed, ``1`` an as-intended disagreement or an UNEXPLAINED one."""
        return 0 if self.passed else 1

    def _rows(self) -> list[list[str]]:
        rows = []
        for r in self.results:
            if r.status == "absent":
                continue
            rows.append([r.peer, r.reading] + [_cell(r, k) for k in QUANTITIES] + [r.status])
        return rows

    def _headline(self) -> str:
        if self.unexplained:
            peers = sorted({f"{f.peer} ({f.reading})" for f in self.unexplained})
            return f"UNEXPLAINED disagreement(s) with Pinocchio: {', '.join(peers)}"
        if self.passed:
            return "PASS: every installed peer read as intended agrees with Pinocchio"
        return "FAIL: an as-intended reading disagrees with Pinocchio (explained below)"

    def _summary(self) -> str:
        base = "floating" if self.floating else "fixed"
        return (f"import audit of {self.source} ({base} base), {self.samples} states, seed "
                f"{self.seed}; max relative error vs Pinocchio (tolerance {TOLERANCE:g}; "
                "'!' above it)")

    def _finding_lines(self) -> list[str]:
        lines = []
        for f in self.findings:
            where = ", ".join(x for x in (f"link {f.link!r}" if f.link else "",
                                          f"joint {f.joint!r}" if f.joint else "",
                                          f"line {f.line}" if f.line else "") if x)
            head = f"[{f.peer} {f.reading}] {f.code} ({', '.join(f.quantities)})"
            lines.append(f"{head}{': ' + where if where else ''}")
            lines.append(f"    {f.message}")
            if f.remedy:
                lines.append(f"    remedy: {f.remedy}")
        return lines

    def _other_lines(self) -> list[str]:
        lines = [r.error or f"{r.peer} not installed: {INSTALL_HINT}" for r in self.absent]
        for r in self.results:
            if r.status == "failed":
                lines.append(f"{r.peer} ({r.reading}): {r.error}")
            if r.status == "joints":
                lines.append(f"{r.peer} ({r.reading}): joints missing {list(r.missing_joints)}, "
                             f"extra {list(r.extra_joints)}")
        lines += self.notes
        return lines

    def to_text(self) -> str:
        """The report as plain text: headline, table, findings, absent peers."""
        from urdfdyn._util.tables import text_table

        header = ["peer", "reading", *QUANTITIES, "status"]
        lines = [self._headline(), self._summary(), ""]
        rows = self._rows()
        if rows:
            lines += text_table(header, rows)
        else:
            lines.append(NO_PEER)
        findings = self._finding_lines()
        if findings:
            lines += ["", "findings:"] + ["  " + line for line in findings]
        other = self._other_lines()
        if other:
            lines += [""] + other
        return "\n".join(lines) + "\n"

    def to_markdown(self) -> str:
        """The report as GitHub-flavoured Markdown."""
        from urdfdyn._util.tables import markdown_table

        header = ["peer", "reading", *QUANTITIES, "status"]
        lines = [f"**{self._headline()}**", "", self._summary(), ""]
        rows = self._rows()
        lines += markdown_table(header, rows) if rows else [NO_PEER]
        if self.findings:
            lines += ["", "### Findings", ""]
            for f in self.findings:
                where = ", ".join(x for x in (f"link `{f.link}`" if f.link else "",
                                              f"joint `{f.joint}`" if f.joint else "",
                                              f"line {f.line}" if f.line else "") if x)
                lines.append(f"- **{f.peer} {f.reading}** `{f.code}` ({', '.join(f.quantities)})"
                             f"{' — ' + where if where else ''}: {f.message}"
                             f"{'. Remedy: ' + f.remedy if f.remedy else ''}")
        other = self._other_lines()
        if other:
            lines += [""] + [f"- {line}" for line in other]
        return "\n".join(lines) + "\n"

    def as_dict(self) -> dict[str, object]:
        """The report as JSON-ready values."""
        return {
            "source": self.source, "floating": self.floating, "samples": self.samples,
            "seed": self.seed, "tolerance": TOLERANCE, "passed": self.passed,
            "unexplained": len(self.unexplained),
            "results": [{"peer": r.peer, "reading": r.reading, "status": r.status,
                         "errors": dict(r.errors), "tolerances": dict(r.tolerances),
                         "missing_joints": list(r.missing_joints),
                         "extra_joints": list(r.extra_joints), "warnings": list(r.warnings),
                         "error": r.error,
                         "total_mass": None if r.total_mass is None else list(r.total_mass)}
                        for r in self.results],
            "findings": [f.as_dict() for f in self.findings],
            "absent": [{"peer": r.peer, "hint": r.error or INSTALL_HINT} for r in self.absent],
            "notes": list(self.notes),
        }

    def to_json(self) -> str:
        """The report as JSON (NaN/inf as the strings "nan", "inf")."""
        from urdfdyn._util.jsonio import dumps

        return dumps(self.as_dict())

