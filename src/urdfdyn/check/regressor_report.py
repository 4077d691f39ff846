"""The report of a regressor check: one row per column, the torque identities, base parameters."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["ColumnRow", "TorqueRow", "RegressorReport"]


@dataclass(frozen=True)
class ColumnRow:
    """One of the user's columns against the reference's.

    Attributes:
        name: the parameter's name (``mcx_link2``); label: its textbook label (``m2·c2x``).
        verdict: ``"ok"``, ``"zero in both"``, ``"wrong sign"``, ``"scaled by S"``,
            ``"missing"`` (all zero where the reference is not), ``"swapped with column L
            (N)"``, ``"equals column L (N)"`` / ``"equals minus column L (N)"`` (another
            parameter's column: misnamed), ``"extra"`` (nonzero where the reference is zero),
            ``"wrong"``.
        max_error: largest |user − reference| over the samples [column units].
        scale: largest |reference| of the column over the samples (the relative error's
            denominator; see :func:`~urdfdyn.check.regressor.check_regressor`).
        passed: within the tolerance.
        worst_state: ``{"q", "dq", "ddq"}`` where the error is largest (lists), or ``None``.
    """

    name: str
    label: str
    verdict: str
    max_error: float
    scale: float
    passed: bool
    worst_state: dict[str, list[float]] | None = None

    def text(self) -> str:
        """``column m2·c2x (mcx_link2): wrong sign``."""
        return f"column {self.label} ({self.name}): {self.verdict}"


@dataclass(frozen=True)
class TorqueRow:
    """τ = Y·π against the reference torques (RNEA).

    Attributes:
        quantity: what is compared (``"user Y·π (URDF's π) vs RNEA"``, ...).
        max_error: largest |Y·π − τ| [N·m]; relative: divided by the largest |τ|.
        tol: the relative tolerance; passed: within it; note: a line of explanation.
    """

    quantity: str
    max_error: float
    relative: float
    tol: float
    passed: bool
    note: str = ""


@dataclass
class RegressorReport:
    """What :func:`~urdfdyn.check.regressor.check_regressor` found.

    Attributes:
        robot, regressor: names of the model and of the user's regressor.
        samples, seed: the random states; tol: the relative tolerance of every row.
        columns: one row per user column, in the user's order.
        absent: reference columns that are nonzero on the samples but not in the user's
            regressor (empty for the full layout).
        torques: the τ = Y·π rows.
        base: the planar base parameters as data (``PlanarBaseParameters.to_json_data()``
            plus ``values``), or ``None`` for a robot that is not a planar chain.
        base_text: their text form, or ``""``.
        missing: the omitted reference columns outside the span of the user's columns
            (identifiable parameters the regressor cannot express), each ``{"name", "label",
            "urdf_value"}``; any makes the check fail.
        lost: how many independent identifiable directions those are (a rank difference).
        causes: exceptions behind failed calls of the user's code (for ``--debug``).
    """

    robot: str
    regressor: str
    samples: int
    seed: int
    tol: float
    columns: list[ColumnRow]
    absent: list[str]
    torques: list[TorqueRow]
    base: dict[str, Any] | None = None
    base_text: str = ""
    missing: list[dict[str, Any]] = field(default_factory=list)
    lost: int = 0
    causes: list[BaseException] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Every column and every torque row passed, and no identifiable direction is missing."""
        return (all(c.passed for c in self.columns) and all(t.passed for t in self.torques)
                and not self.missing)

    @property
    def failures(self) -> list[str]:
        """One line per failed column and per missing identifiable parameter.

        A column's line is ``column m2·c2x (mcx_link2): wrong sign``; a missing one's
        ``missing identifiable parameter m1·c1z (mcz_link1): ...``.
        """
        out = [c.text() for c in self.columns if not c.passed]
        for m in self.missing:
            hidden = (" (its URDF value is 0, so the fit at the URDF's π cannot see it)"
                      if m["urdf_value"] == 0.0 else "")
            out.append(f"missing identifiable parameter {m['label']} ({m['name']}): its column "
                       f"is not a combination of yours{hidden}")
        return out

    def to_text(self) -> str:
        """The report as plain text: verdict, failed columns, the column table, torques."""
        from .._util.tables import text_table
        head = "PASS" if self.passed else "FAIL"
        lines = [f"{head}: regressor {self.regressor} vs Pinocchio's computeJointTorqueRegressor"
                 f" on {self.robot} ({len(self.columns)} columns, {self.samples} random states,"
                 f" seed {self.seed}, relative tolerance {self.tol:g})"]
        lines += [f"  {line}" for line in self.failures]
        if self.absent:
            lines.append(f"  not in the regressor (nonzero in the reference): "
                         f"{', '.join(self.absent)}")
        if self.missing:
            lines.append(f"  your columns span {self.lost} identifiable direction(s) fewer than "
                         "the reference's: a regressor must express every identifiable "
                         "combination (the base parameters), whatever the URDF's values")
        zero = sum(c.verdict == "zero in both" for c in self.columns)
        good = sum(c.passed for c in self.columns) - zero
        lines.append(f"  columns: agree {good}, zero in both {zero}, differ "
                     f"{len(self.columns) - good - zero}")
        failed = [c for c in self.columns if not c.passed]
        if failed:
            lines.append("")
            lines += text_table(("column", "name", "verdict", "max |error|", "max |ref|"),
                                [(c.label, c.name, c.verdict, f"{c.max_error:.3g}",
                                  f"{c.scale:.3g}") for c in failed], align="<<<>>")
        lines.append("")
        lines += text_table(("torques", "max |error| [N·m]", "relative", "verdict"),
                            [(t.quantity, f"{t.max_error:.3g}", f"{t.relative:.3g}",
                              "ok" if t.passed else "FAIL") for t in self.torques],
                            align="<>><")
        lines += [f"  {t.quantity}: {t.note}" for t in self.torques if t.note]
        if self.base_text:
            lines += ["", self.base_text]
        return "\n".join(lines)

    def to_markdown(self) -> str:
        """The report as Markdown (the text form in a code block under a heading)."""
        return f"# Regressor check: {self.regressor} on {self.robot}\n\n```\n{self.to_text()}\n```"

    def to_json_data(self) -> dict[str, Any]:
        """The report as JSON-ready data."""
        return {"robot": self.robot, "regressor": self.regressor, "passed": self.passed,
                "samples": self.samples, "seed": self.seed, "tolerance": self.tol,
                "failures": self.failures, "absent": self.absent,
                "missing_identifiable": self.missing, "lost_directions": self.lost,
                "columns": [vars(c) for c in self.columns],
                "torques": [vars(t) for t in self.torques], "base_parameters": self.base}

    def to_json(self) -> str:
        """The report as a JSON document (non-finite numbers as the project's strings)."""
        from .._util.jsonio import dumps
        return dumps(self.to_json_data())
