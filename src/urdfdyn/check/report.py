"""The cross-check report: one :class:`Row` per quantity, rendered as text, Markdown or JSON."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from .._util.jsonio import dumps, to_jsonable
from .._util.tables import escape, html_table, markdown_table, text_table

__all__ = ["Row", "CrosscheckReport"]


@dataclass
class Row:
    """One compared quantity.

    Attributes:
        quantity: short name ("M", "C·dq", "g", "tau", "ddq", "KE", "PE", or a structure check).
        kind: ``"reference"`` (engine vs reference), ``"structure"`` (the engine's own identities)
            or ``"property"`` (reported, not required: e.g. skew-symmetry of Ṁ − 2C, since C is not
            unique).
        max_abs: largest absolute error over all sampled states and entries [unit].
        max_rel: ``max_abs`` divided by the largest magnitude of the reference quantity over the
            sampled states (for C·dq and g at least the largest |tau|, for KE and PE at least the
            largest energy, since those parts can vanish identically).
        tolerance: the relative tolerance the row is held to.
        passed: ``max_rel <= tolerance`` and ``max_rel < 1`` (and, for "M SPD", every M
            positive definite).
        unit: unit of ``max_abs``.
        worst: index of the sampled state with the largest error, or ``None``.
        worst_state: that state (``q``, ``dq``, ``ddq`` lists), to reproduce it; for a
            floating-base robot also ``q_configuration``, Pinocchio's configuration of ``q``.
        detail: what was compared, in words.
        diagnosis: findings when the row fails (which part, which joint, which pattern), and
            for a row of ill-conditioned states their count and κ.
        kappa: for rows through a solve with M (``ddq``, ``FD(ID)``): the largest κ(M) of the
            states the row judges, else ``None``.
        error: the engine raised or returned something unusable (no values to compare); such a
            row is required even for a property.
    """

    quantity: str
    kind: str
    max_abs: float
    max_rel: float
    tolerance: float
    passed: bool
    unit: str = ""
    worst: int | None = None
    worst_state: dict | None = None
    detail: str = ""
    diagnosis: list[str] = field(default_factory=list)
    kappa: float | None = None
    error: bool = False

    @property
    def required(self) -> bool:
        """Whether the row counts towards :attr:`CrosscheckReport.passed`.

        Every row but a property, and a property whose computation failed (an engine that raises
        or returns complex values at a later call fails the check wherever that call is).
        """
        return self.kind != "property" or self.error

    @property
    def status(self) -> str:
        """``PASS``/``FAIL``; for a property ``yes``/``no``, or ``ERROR`` when not computed."""
        if self.kind == "property" and self.error:
            return "ERROR"
        if self.kind == "property":
            return "yes" if self.passed else "no"
        return "PASS" if self.passed else "FAIL"


def _bullet(line: str) -> str:
    """Top-level findings get a dash; indented ones (sub-findings) keep their indent."""
    return f"      {line.strip()}" if line.startswith(" ") else f"  - {line}"


def _base_note(joint_names: tuple[str, ...]) -> str | None:
    """The note under a floating-base report: what its six base rows are."""
    base = next((n[:-3] for n in joint_names if n.endswith(".vx")), None)
    if base is None:
        return None
    return (f"{base}.vx ... {base}.wz are the floating base's velocities in Pinocchio's "
            "convention: the root link's spatial velocity in its own frame, linear first (forces "
            "alike); an engine derived in another convention is wrapped with "
            "ud.in_base_convention.")


def _num(x: float) -> str:
    return "nan" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2e}"


@dataclass
class CrosscheckReport:
    """Result of :func:`urdfdyn.check.crosscheck`.

    Attributes:
        engine: the checked engine's name.
        reference: the reference engine's name.
        n_dof: number of joints compared.
        samples: number of random states.
        seed: seed of the ``np.random.Generator`` that drew them.
        rows: the compared quantities.
        skipped: protocol methods the engine does not provide, with the reason.
        joint_names: joint names in reference order (diagnoses use them).
        warnings: what the reader must know before trusting the verdict (e.g. every sampled
            state is ill-conditioned); printed under the header.
        causes: the exceptions the user's code raised behind failed rows (with their
            tracebacks; ``urdfdyn --debug check`` prints them); not part of the text or JSON.
    """

    engine: str
    reference: str
    n_dof: int
    samples: int
    seed: int | None
    rows: list[Row]
    skipped: dict[str, str] = field(default_factory=dict)
    joint_names: tuple[str, ...] = ()
    warnings: list[str] = field(default_factory=list)
    causes: list[BaseException] = field(default_factory=list, repr=False, compare=False)

    @property
    def passed(self) -> bool:
        """True when every required row passed and at least one required row exists.

        A report without required rows (nothing compared, or properties only) never passes.
        """
        required = [row for row in self.rows if row.required]
        return bool(required) and all(row.passed for row in required)

    def failures(self) -> list[Row]:
        """The required rows that failed."""
        return [row for row in self.rows if row.required and not row.passed]

    def row(self, quantity: str) -> Row:
        """The row named ``quantity`` (KeyError if absent)."""
        for row in self.rows:
            if row.quantity == quantity:
                return row
        raise KeyError(f"no row {quantity!r}; rows: {', '.join(r.quantity for r in self.rows)}")

    def _header(self) -> str:
        verdict = "PASS" if self.passed else "FAIL"
        return (f"{verdict}: {self.engine} vs {self.reference}, {self.n_dof} DOF, "
                f"{self.samples} random states (seed {self.seed})")

    def to_text(self) -> str:
        """A plain-text table with diagnoses and skipped methods."""
        cols = ("quantity", "status", "max abs err", "max rel err", "tolerance", "worst")
        body = [(r.quantity, r.status, _num(r.max_abs) + (f" {r.unit}" if r.unit else ""),
                 _num(r.max_rel), _num(r.tolerance), "-" if r.worst is None else str(r.worst))
                for r in self.rows]
        out = [self._header(), *(f"WARNING: {w}" for w in self.warnings), "",
               *text_table(cols, body)]
        for r in self.rows:
            if r.diagnosis:
                out += ["", f"{r.quantity} ({r.detail}):"] + [_bullet(d) for d in r.diagnosis]
        if self.skipped:
            out += ["", "skipped: " + "; ".join(f"{k} ({v})" for k, v in self.skipped.items())]
        notes = [r for r in self.rows if r.kind == "property"]
        if notes:
            out += ["", "rows marked yes/no are properties, reported but not required "
                        "(C is not unique; only C·dq is)."]
        base = _base_note(self.joint_names)
        if base:
            out += ["", base]
        return "\n".join(out)

    def to_markdown(self) -> str:
        """A Markdown table with diagnoses and skipped methods."""
        header = ("quantity", "status", "max abs err", "max rel err", "tolerance", "worst state")
        out = [f"**{self._header()}**", *(f"\n> **Warning:** {w}" for w in self.warnings), "",
               *markdown_table(header, (
            (r.quantity, r.status, _num(r.max_abs) + (f" {r.unit}" if r.unit else ""),
             _num(r.max_rel), _num(r.tolerance), "-" if r.worst is None else r.worst)
            for r in self.rows))]
        for r in self.rows:
            if r.diagnosis:
                out += ["", f"*{r.quantity}* ({r.detail}):"] + [f"- {d}" for d in r.diagnosis]
        if self.skipped:
            out += ["", "Skipped: " + "; ".join(f"`{k}` ({v})" for k, v in self.skipped.items())]
        base = _base_note(self.joint_names)
        if base:
            out += ["", base]
        return "\n".join(out)

    def _repr_html_(self) -> str:
        """Jupyter: the verdict, the table of rows, the diagnoses, as HTML."""
        header = ("quantity", "status", "max abs err", "max rel err", "tolerance", "worst state")
        out = [f"<p><b>{escape(self._header())}</b></p>",
               *(f"<p><b>Warning:</b> {escape(w)}</p>" for w in self.warnings),
               html_table(header, ((r.quantity, r.status, _num(r.max_abs)
                                    + (f" {r.unit}" if r.unit else ""), _num(r.max_rel),
                                    _num(r.tolerance), "-" if r.worst is None else r.worst)
                                   for r in self.rows))]
        for r in self.rows:
            if r.diagnosis:
                out += [f"<p><i>{escape(r.quantity)}</i> ({escape(r.detail)}):</p><ul>",
                        *(f"<li>{escape(d.strip())}</li>" for d in r.diagnosis), "</ul>"]
        if self.skipped:
            out.append("<p>Skipped: " + escape("; ".join(f"{k} ({v})"
                                                         for k, v in self.skipped.items()))
                       + "</p>")
        base = _base_note(self.joint_names)
        return "".join(out + ([f"<p>{escape(base)}</p>"] if base else []))

    def to_dict(self) -> dict:
        """Plain data, JSON-compatible.

        Non-finite numbers become ``"nan"``/``"inf"`` (the one rule of
        :mod:`urdfdyn._util.jsonio`).
        """
        rows = []
        for r in self.rows:
            d = asdict(r)
            d["status"], d["required"] = r.status, r.required
            rows.append(d)
        return to_jsonable({"engine": self.engine, "reference": self.reference, "n_dof": self.n_dof,
                      "samples": self.samples, "seed": self.seed, "passed": self.passed,
                      "joint_names": list(self.joint_names), "rows": rows,
                      "skipped": dict(self.skipped), "warnings": list(self.warnings)})

    def to_json(self, indent: int = 2) -> str:
        """:meth:`to_dict` as JSON text."""
        return dumps(self.to_dict(), indent=indent)

    def __str__(self) -> str:
        return self.to_text()
