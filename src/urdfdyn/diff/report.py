"""The result of ``urdfdyn diff``: :class:`DiffReport` (text, Markdown, JSON and back).

A report holds the structural changes (:class:`Change`, one per link or joint field, named with
the line in each file) and the numeric rows (:class:`NumericRow`: the largest change of M, g,
C·dq, the total mass and the centre of mass over seeded random states).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any

from .._util.jsonio import dumps
from .._util.tables import markdown_table, text_table

__all__ = ["Change", "NumericRow", "DiffReport", "GATED"]

GATED = ("M", "g", "C·dq", "total mass", "COM")
"""The quantities ``--fail-above`` gates, and ``audit --fix-for``'s "reads as the original" judges:
the largest relative change of any of them (one definition for both)."""


@dataclass(frozen=True)
class Change:
    """One structural difference between A and B.

    Attributes:
        element: ``"link"`` or ``"joint"``.
        name: the link's or joint's name (matched by name).
        field: ``"added"`` / ``"removed"`` (present only in B / only in A), or the field that
            differs: link ``mass``, ``com``, ``inertia``, ``inertial`` (present in one only);
            joint ``type``, ``parent``, ``child``, ``origin``, ``axis``, ``limit.lower``,
            ``limit.upper``, ``limit.velocity``, ``limit.effort``, ``dynamics.damping``,
            ``dynamics.friction``, ``mimic``.
        a, b: the value in A and in B (``None`` where absent); numbers in SI units, vectors and
            matrices as lists, an origin as ``{"xyz", "rpy"}``.
        line_a, line_b: the line of the element in A and in B (``None`` where absent).
        size: how large the change is in the field's unit (|Δmass| [kg], ‖Δcom‖ [m], the
            largest |ΔI| entry [kg·m²], the origin's translation [m] plus rotation [rad], the
            axis angle [rad], |Δlimit|...); ``None`` for names and types.
    """

    element: str
    name: str
    field: str
    a: Any = None
    b: Any = None
    line_a: int | None = None
    line_b: int | None = None
    size: float | None = None

    def describe(self, where_a: str = "A", where_b: str = "B") -> str:
        """One line: what changed, both values and both lines."""
        lines = f"({where_a}:{_show(self.line_a)}, {where_b}:{_show(self.line_b)})"
        head = f"{self.element} {self.name!r}"
        if self.field in ("added", "removed"):
            return f"{head}: {self.field} {lines}"
        size = "" if self.size is None else f"  [Δ {self.size:.3g}]"
        return f"{head}: {self.field} {_value(self.a)} -> {_value(self.b)}{size} {lines}"


@dataclass(frozen=True)
class NumericRow:
    """The largest change of one quantity over the sampled states.

    Attributes:
        quantity: ``"M"``, ``"g"``, ``"C·dq"``, ``"total mass"`` or ``"COM"``.
        unit: the quantity's unit.
        absolute: the largest change: max over states of max |B − A| over entries (the
            Euclidean distance for the COM) [unit].
        relative: ``absolute / scale``.
        scale: the size of the quantity in A: max over states of max |A| over entries (for
            the COM: the robot's reach, the largest distance of a joint frame or the COM from the
            root frame over the states; for g and C·dq at least 1e-3 of the larger of the two,
            as the audit floors a torque that is zero in its reference) [unit].
        state: where the change is largest: ``{"q": {joint: value}, "dq": {joint: value}}`` in
            the common joints (empty for the total mass).
    """

    quantity: str
    unit: str
    absolute: float
    relative: float
    scale: float
    state: dict[str, dict[str, float]] = field(default_factory=dict)


@dataclass
class DiffReport:
    """What changed from URDF ``a`` to URDF ``b``.

    Attributes:
        a, b: the two sources as given.
        changes: structural changes, links first, in A's file order (then B's new names).
        rows: numeric rows (see :class:`NumericRow`).
        common: the degrees of freedom compared (in both, by name, in A's order).
        only_a, only_b: degrees of freedom in one model only (held at 0).
        samples: number of random states; seed: the generator's seed.
        tolerance: the structural comparison's ``rtol`` and ``atol`` (see
            :mod:`urdfdyn.diff.structure`).
        notes: what a reader must know (joints held at 0, different DOF sets...).
    """

    a: str
    b: str
    changes: list[Change] = field(default_factory=list)
    rows: list[NumericRow] = field(default_factory=list)
    common: list[str] = field(default_factory=list)
    only_a: list[str] = field(default_factory=list)
    only_b: list[str] = field(default_factory=list)
    samples: int = 0
    seed: int = 0
    tolerance: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def largest_relative(self) -> float:
        """The largest relative change of the quantities in :data:`GATED` (all the rows)."""
        values = [row.relative for row in self.rows if row.quantity in GATED]
        return max(values, default=0.0)

    @property
    def changed(self) -> bool:
        """True when a structural change was found."""
        return bool(self.changes)

    def fails(self, threshold: float | None) -> bool:
        """True when ``threshold`` is given and :attr:`largest_relative` is above it."""
        return threshold is not None and not self.largest_relative <= threshold

    def to_dict(self) -> dict[str, Any]:
        """The report as plain data (what :meth:`to_json` writes)."""
        return asdict(self)

    def to_json(self) -> str:
        """The report as JSON (non-finite numbers as the strings "nan", "inf", "-inf")."""
        return dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> "DiffReport":
        """The report :meth:`to_json` wrote."""
        data = json.loads(text)
        data["changes"] = [Change(**c) for c in data["changes"]]
        data["rows"] = [NumericRow(r["quantity"], r["unit"], _number(r["absolute"]),
                                   _number(r["relative"]), _number(r["scale"]), r["state"])
                        for r in data["rows"]]
        return cls(**data)

    def _summary(self) -> str:
        if not self.changes:
            return "no structural change"
        links = sum(c.element == "link" for c in self.changes)
        return (f"{len(self.changes)} structural change(s): {links} in links, "
                f"{len(self.changes) - links} in joints")

    def _rows(self) -> list[list[str]]:
        out = []
        for row in self.rows:
            values = list(row.state.get("q", {}).values())
            where = "[" + " ".join(f"{v + 0.0:.3g}" for v in values) + "]" if (
                values and row.absolute > 0) else "-"
            out.append([row.quantity, f"{row.absolute:.3e} {row.unit}",
                        f"{row.relative:.3e}", f"{row.scale:.3g} {row.unit}", where])
        return out

    _HEADER = ("quantity", "largest change", "relative", "scale (A)", "at q (common joints)")

    def to_text(self) -> str:
        """The report as plain text: the structural changes, then the numeric table."""
        lines = [f"urdfdyn diff: A = {self.a}", f"              B = {self.b}",
                 self._summary()]
        lines += ["  " + c.describe() for c in self.changes]
        lines += [f"note: {n}" for n in self.notes]
        lines.append(f"largest change over {self.samples} random states (seed {self.seed}), "
                     f"{len(self.common)} common DOF(s):")
        lines += text_table(self._HEADER, self._rows(), indent="  ")
        lines.append(f"largest relative change of {', '.join(GATED)}: "
                     f"{self.largest_relative:.3e}")
        return "\n".join(lines)

    def to_markdown(self) -> str:
        """The report as GitHub-flavoured Markdown."""
        lines = [f"## urdfdyn diff: `{self.a}` → `{self.b}`", "", self._summary() + ".", ""]
        if self.changes:
            lines += markdown_table(
                ("element", "name", "field", "A", "B", "lines (A, B)"),
                [(c.element, f"`{c.name}`", c.field, _value(c.a), _value(c.b),
                  f"{_show(c.line_a)}, {_show(c.line_b)}") for c in self.changes])
            lines.append("")
        lines += [f"> note: {n}" for n in self.notes] + ([""] if self.notes else [])
        lines += [f"Largest change over {self.samples} random states (seed {self.seed}):", ""]
        lines += markdown_table(self._HEADER, self._rows())
        return "\n".join(lines)


def _show(line: int | None) -> str:
    return "-" if line is None else str(line)


def _number(value: Any) -> float:
    return float(value)   # "nan" / "inf" strings of the JSON rule read back as floats


def _scalar(value: Any) -> str:
    if value is None:
        return "none"
    if isinstance(value, float):
        return f"{value + 0.0:.6g}"   # + 0.0: no "-0"
    return str(value)


def _vector(value: Any) -> str:
    """A scalar, a vector ``[x y z]`` or a matrix ``[[..] [..]]`` (no deeper nesting)."""
    if not isinstance(value, list):
        return _scalar(value)
    rows = ["[" + " ".join(map(_scalar, v)) + "]" if isinstance(v, list) else _scalar(v)
            for v in value]
    return "[" + " ".join(rows) + "]"


def _value(value: Any) -> str:
    if isinstance(value, dict):   # an origin {xyz, rpy} or a mimic {joint, multiplier, offset}
        return "{" + ", ".join(f"{k}: {_vector(v)}" for k, v in value.items()) + "}"
    return _vector(value)
