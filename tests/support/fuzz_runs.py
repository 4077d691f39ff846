"""One fuzz case in, one record out: what urdfdyn did and which property, if any, it broke.

Shared by the fuzz tests (a sample of each class, the properties that hold) and by
``scripts/fuzz_report.py`` (every case, every property). A record is a dict: ``label``,
``outcome`` (``ok`` / ``urdfdyn-error`` / ``raised <Type>``), ``exits`` (CLI command -> exit
code) and ``violations`` (property name -> what happened).
"""

from __future__ import annotations

from pathlib import Path

from .fuzz_oracle import CLI_COMMANDS, cli, fidelity_mismatch, load_outcome

OK_EXITS = (0, 1, 2)


def _findings(text: str | bytes) -> list[tuple[str, str, int | None]]:
    from urdfdyn.lint.inspect import lint_urdf
    from urdfdyn.model.urdf_text import parse_urdf_text

    report = lint_urdf(parse_urdf_text(text), parsers=False, meshes=False)
    return [(f.severity, f.code, f.line) for f in report.findings
            if f.severity in ("error", "warning")]


def urdf_record(label: str, data: str | bytes, folder: Path | None = None, *,
                commands=CLI_COMMANDS, fidelity: bool = True,
                base_findings: list | None = None, must_refuse: str | None = None) -> dict:
    """Run one URDF (text or bytes) through ``load`` and, when ``folder`` is given, the CLI.

    Properties recorded in ``violations``:
        ``outcome``: load raised something else than a urdfdyn error.
        ``fidelity``: load accepted a file whose Pinocchio model differs from the file
            (:func:`~support.fuzz_oracle.fidelity_mismatch`).
        ``refused``: ``must_refuse`` is set (why the file must be refused) and load accepted it.
        ``finding``: ``base_findings`` is given (the unmutated file's findings) and the file
            loads with no new lint warning or error (a typo that passes unnoticed).
        ``exit``: a CLI command returned anything but 0, 1 or 2 (or raised).
    """
    record: dict = {"label": label, "violations": {}, "exits": {}}
    try:
        outcome, robot = load_outcome(data)
    except Exception as exc:   # the property: only urdfdyn errors
        outcome, robot = f"raised {type(exc).__name__}", None
        record["violations"]["outcome"] = f"{type(exc).__name__}: {exc}"[:300]
    record["outcome"] = outcome
    if outcome == "ok":
        if fidelity:
            try:
                mismatch = fidelity_mismatch(robot)
            except Exception as exc:
                mismatch = f"the comparison raised {type(exc).__name__}: {exc}"[:300]
            if mismatch:
                record["violations"]["fidelity"] = mismatch
        if must_refuse:
            record["violations"]["refused"] = f"accepted, but {must_refuse}"
        if base_findings is not None:
            found = _findings(data)
            if len(found) <= len(base_findings):
                record["violations"]["finding"] = "loads with no new lint warning or error"
    elif outcome == "urdfdyn-error":
        record["error"] = str(robot)[:300]
    if folder is not None:
        path = folder / "case.urdf"
        path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
        for command in commands:
            code, last = cli([command[0], str(path), *command[1:]])
            record["exits"][command[0]] = code
            if code not in OK_EXITS:
                record["violations"][f"exit {command[0]}"] = f"{code}: {last}"
    return record


def typo_must_warn(line: int | None) -> str:
    """The reason recorded for a typo that loads unnoticed."""
    return f"an unknown element or attribute name (line {line}) must be a lint warning"
