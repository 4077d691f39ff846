"""The result of checking a user's formulas: :class:`FormulaReport`.

The verdict is numeric (each quantity against the reference on random states, so an equivalent
form passes); the symbolic findings say, term by term in the user's symbols, what differs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .._util.jsonio import dumps, to_jsonable
from .._util.tables import markdown_table, text_table
from .formula_diff import Finding
from .formula_general import Generality
from .formula_numeric import REL_TOL, NumericRow

__all__ = ["FormulaReport"]


def _num(x: float) -> str:
    return f"{x:.2e}"


@dataclass
class FormulaReport:
    """A user's formulas checked against the reference, symbolically and numerically.

    Attributes:
        source: where the formulas came from (a file, or ``"Python objects"``).
        n: number of joints.
        reference: what the numbers were compared with (``pinocchio on urdf/planar_2dof.urdf``).
        samples, seed: the random states of the numeric rows.
        rows: numeric rows, one per quantity (C as C·dq) plus the skew property of C.
        findings: symbolic differences, entry by entry, in the user's symbols.
        notes: how the comparison was set up (substitutions, entries filled by symmetry).
        convention: set when every difference comes from absolute link angles (said once).
        generality: the comparison at random parameter values, made when the formulas differ
            term by term but agree at the URDF's values (an identity, or a coincidence: FAIL).
    """

    source: str
    n: int
    reference: str
    samples: int
    seed: int
    rows: list[NumericRow] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    convention: str | None = None
    generality: Generality | None = None

    @property
    def passed(self) -> bool:
        """True when every required numeric row passed (and there is at least one)."""
        required = [row for row in self.rows if row.required]
        return bool(required) and all(row.passed for row in required)

    def findings_for(self, quantity: str) -> list[Finding]:
        """The symbolic findings of one quantity (``M``, ``C``, ``Cdq``, ``g``, ``T``, ``V``)."""
        return [f for f in self.findings if f.quantity == quantity]

    def _status(self, row: NumericRow) -> str:
        if not row.required:
            return "yes" if row.passed else "no"
        return "PASS" if row.passed else "FAIL"

    def to_text(self) -> str:
        """The verdict, the numeric table, then the symbolic findings entry by entry."""
        verdict = "PASS" if self.passed else "FAIL"
        out = [f"{verdict}: formulas in {self.source} vs {self.reference}, {self.n} DOF, "
               f"{self.samples} random states (seed {self.seed})", ""]
        body = [(r.quantity, self._status(r), _num(r.max_abs), _num(r.max_rel), _num(REL_TOL),
                 ", ".join(r.wrong) or "-") for r in self.rows]
        if self.convention:
            out += [f"angles: {self.convention}", ""]
        out += text_table(("quantity", "status", "max abs err", "max rel err", "tolerance",
                           "wrong entries"), body)
        general = self.generality
        if general is not None:
            out += ["", f"parameters: {general.text}"]
        if self.findings:
            out += ["", "term by term (your symbols; entries as name_{row col} (name[row,col]), "
                        "1-based then 0-based):"]
            for finding in self.findings:
                out.append(f"  - {finding.label}: {finding.text}")
        if not self.findings and self.rows and not self.convention:
            out += ["", "term by term: every entry you gave equals the reference."]
        for note in self.notes:
            out += [f"note: {note}"]
        if any(not r.required for r in self.rows):
            out += ["rows marked yes/no are properties, reported but not required (C is not "
                    "unique; only C·dq is)."]
        return "\n".join(out)

    def to_markdown(self) -> str:
        """The same as :meth:`to_text` in Markdown: a table, then the findings as a list."""
        verdict = "PASS" if self.passed else "FAIL"
        out = [f"**{verdict}: formulas in {self.source} vs {self.reference}, {self.n} DOF, "
               f"{self.samples} random states (seed {self.seed})**", ""]
        out += markdown_table(("quantity", "status", "max abs err", "max rel err", "tolerance",
                               "wrong entries"),
                              [(r.quantity, self._status(r), _num(r.max_abs), _num(r.max_rel),
                                _num(REL_TOL), ", ".join(r.wrong) or "-") for r in self.rows])
        if self.convention:
            out += ["", f"Angles: {self.convention}"]
        if self.generality is not None:
            out += ["", f"Parameters: {self.generality.text}."]
        if self.findings:
            out += ["", "Term by term (your symbols):", ""]
            out += [f"- `{f.label}`: {f.text}" for f in self.findings]
        out += [""] + [f"Note: {note}" for note in self.notes] if self.notes else []
        return "\n".join(out)

    def to_dict(self) -> dict[str, Any]:
        """Plain data, JSON-compatible."""
        return to_jsonable({"source": self.source, "n": self.n, "reference": self.reference,
                            "samples": self.samples, "seed": self.seed, "passed": self.passed,
                            "rows": [r.to_dict() for r in self.rows],
                            "findings": [f.to_dict() for f in self.findings],
                            "notes": list(self.notes), "convention": self.convention,
                            "generality": None if self.generality is None
                            else self.generality.to_dict()})

    def to_json(self, indent: int = 2) -> str:
        """:meth:`to_dict` as JSON text."""
        return dumps(self.to_dict(), indent=indent)

    def __str__(self) -> str:
        return self.to_text()
