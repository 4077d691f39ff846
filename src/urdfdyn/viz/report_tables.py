"""The lab report's tables as HTML: each run's audits and metadata, and a crosscheck report.

- :func:`read_check_json` reads and validates ``urdfdyn check ... --json check.json``.
- :func:`check_html`: its verdict, warnings and rows as ``urdfdyn check`` prints them.
- :func:`audits_html`: per run, the energy audit and the torque / velocity / position limits.
- :func:`metadata_html`: per run, robot, URDF hash, controller, integrator, dt, duration, version.
"""

from __future__ import annotations

import html
import json
import math
import os

import numpy as np

from ..errors import InvalidInput

__all__ = ["read_check_json", "check_html", "audits_html", "metadata_html", "MAX_CHECK_BYTES"]

MAX_CHECK_BYTES = 64 * 2**20
"""Largest check report read [bytes] (1000 states' worst-state rows are ~20 kB)."""

STATUSES = ("PASS", "FAIL", "yes", "no", "ERROR")
"""Row statuses a crosscheck report's JSON holds."""

_esc = html.escape


def _located(message: str, *, path: str | None = None) -> InvalidInput:
    return InvalidInput(f"{path}: {message}" if path else message, path=path)


def _not_a_report(path: str, why: str) -> InvalidInput:
    return InvalidInput(f"{path}: not a crosscheck report ({why}); write one with "
                        "`urdfdyn check URDF --json check.json`", path=path)


def read_check_json(path: str | os.PathLike) -> dict:
    """The crosscheck report in ``path`` (the JSON of ``urdfdyn check ... --json``), validated.

    Raises:
        InvalidInput: a missing or non-regular file, not JSON, or JSON that is not a crosscheck
            report (the message says what is missing and how to write one).
    """
    from .._util.inputs import read_regular

    shown = os.fspath(path)
    data = read_regular(shown, limit=MAX_CHECK_BYTES, what="a check report (.json)",
                        error=_located)
    try:
        report = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise _not_a_report(shown, "not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise _not_a_report(shown, f"not JSON: {exc.msg} at line {exc.lineno}") from None
    except RecursionError:
        raise _not_a_report(shown, "JSON nested too deeply") from None
    if not isinstance(report, dict):
        raise _not_a_report(shown, f"the JSON is a {type(report).__name__}, not an object")
    for key in ("engine", "reference"):
        if not isinstance(report.get(key), str):
            raise _not_a_report(shown, f"no {key!r} name")
    rows = report.get("rows")
    if not isinstance(rows, list) or not rows:
        raise _not_a_report(shown, "no 'rows' list")
    for k, row in enumerate(rows):
        if not (isinstance(row, dict) and isinstance(row.get("quantity"), str)
                and row.get("status") in STATUSES):
            raise _not_a_report(shown, f"row {k} has no 'quantity' and 'status' "
                                f"({', '.join(STATUSES)})")
    return report


def _num(x) -> str:
    """As ``urdfdyn check`` prints a number: ``1.23e-04``; JSON's "nan"/"inf" strings kept."""
    if isinstance(x, bool) or x is None:
        return "nan"
    if isinstance(x, str):
        return x
    try:
        value = float(x)
    except (TypeError, ValueError):
        return _esc(str(x))
    return "nan" if math.isnan(value) else f"{value:.2e}"


def _table(header, rows, cls: str = "") -> str:
    head = "".join(f"<th>{_esc(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def _status(status: str) -> str:
    good = status in ("PASS", "yes")
    return f'<span class="{"ok" if good else "bad"}">{_esc(status)}</span>'


def check_html(report: dict, source: str = "") -> str:
    """The crosscheck ``report`` (from :func:`read_check_json`) as an HTML section."""
    passed = report.get("passed")
    verdict = "PASS" if passed is True else "FAIL"
    header = (f"{verdict}: {report['engine']} vs {report['reference']}, "
              f"{report.get('n_dof', '?')} DOF, {report.get('samples', '?')} random states "
              f"(seed {report.get('seed')})")
    rows = []
    for r in report["rows"]:
        unit = f" {r['unit']}" if isinstance(r.get("unit"), str) and r["unit"] else ""
        worst = r.get("worst")
        rows.append((_esc(r["quantity"]), _status(r["status"]), _num(r.get("max_abs")) + _esc(unit),
                     _num(r.get("max_rel")), _num(r.get("tolerance")),
                     "-" if worst is None else _esc(str(worst))))
    out = [f'<h2>Cross-check</h2><p class="verdict">{_status(verdict)} '
           f"{_esc(header.split(': ', 1)[1])}"
           + (f' <span class="src">({_esc(source)})</span>' if source else "") + "</p>"]
    out += [f'<p class="warning">WARNING: {_esc(str(w))}</p>'
            for w in report.get("warnings") or []]
    out.append(_table(("quantity", "status", "max abs err", "max rel err", "tolerance", "worst"),
                      rows, "check"))
    for r in report["rows"]:
        if r.get("diagnosis"):
            items = "".join(f"<li>{_esc(str(d))}</li>" for d in r["diagnosis"])
            out.append(f"<p>{_esc(r['quantity'])} ({_esc(str(r.get('detail', '')))}):</p>"
                       f"<ul>{items}</ul>")
    if any(r["status"] in ("yes", "no") for r in report["rows"]):
        out.append('<p class="note">rows marked yes/no are properties, reported but not '
                   "required (C is not unique; only C·dq is).</p>")
    return "\n".join(out)


def _swatch(colour: str) -> str:
    return f'<span class="swatch" style="background:{colour}"></span>'


def _limits_line(audit) -> str:
    if audit.limits_ok:
        return '<span class="ok">torque, velocity and position limits held</span>'
    lines = "<br>".join(_esc(line) for line in audit.limit_report().splitlines())
    failed = _esc(", ".join(audit.failed_limits))
    return f'<span class="bad">{failed} limit broken</span><br>{lines}'


def _torque_rows(audit) -> list:
    rows = []
    for i, name in enumerate(audit.joint_names):
        lim = audit.limit[i]
        unit = "N" if i < len(audit.joint_units) and audit.joint_units[i] == "m" else "N·m"
        rows.append((_esc(name), f"{audit.max_commanded[i]:.4g} {unit}",
                     f"{audit.max_applied[i]:.4g} {unit}",
                     "none" if not np.isfinite(lim) else f"{lim:.4g} {unit}",
                     "yes" if audit.max_commanded[i] <= lim else '<span class="bad">NO</span>',
                     str(int(audit.saturated_samples[i])), str(int(audit.position_violations[i])),
                     str(int(audit.velocity_violations[i]))))
    return rows


def audits_html(runs: dict, colours: dict) -> str:
    """Per run: energy (and momentum) audits, warnings, limits verdict and torque table.

    The momentum audit is a floating base's only; the position and velocity warnings are part
    of the limits verdict.
    """
    from ..sim.sanity import run_warnings

    out = ["<h2>Audits</h2>"]
    for name, traj in runs.items():
        energy, torque = traj.energy_audit(), traj.torque_audit()
        momentum = traj.momentum_audit()
        warnings = [w.message for w in run_warnings(traj)   # limits: in their own line below
                    if w.kind not in ("position_limit", "velocity_limit")]
        out.append(f'<div class="run"><h3>{_swatch(colours[name])}{_esc(name)}</h3>'
                   f"<p>{_esc(energy.to_text())}</p>"
                   + (f"<p>{_esc(momentum.to_text())}</p>" if momentum is not None else "")
                   + "".join(f'<p class="warning">warning: {_esc(w)}</p>' for w in warnings)
                   + f"<p>limits: {_limits_line(torque)}</p>"
                   + _table(("joint", "max|τ| asked", "max|τ| applied", "limit", "within",
                             "saturated", "q-limit", "dq-limit"), _torque_rows(torque),
                            "audit") + "</div>")
    return "\n".join(out)


def _fmt(value, unit: str = "") -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{value:g}{unit}"
    return "-" if value in (None, "") else _esc(str(value))


def metadata_html(runs: dict, colours: dict, files: dict | None = None) -> str:
    """Per run: file, robot, URDF sha256, controller, integrator, engine, dt, duration, version."""
    files = files or {}
    rows = []
    for name, traj in runs.items():
        meta = traj.metadata or {}
        sha = str(meta.get("urdf_sha256") or "")
        duration = float(traj.t[-1] - traj.t[0])
        rows.append((_swatch(colours[name]) + _esc(name), _esc(str(files.get(name, "-"))),
                     _fmt(meta.get("robot")), _fmt(meta.get("urdf")),
                     f'<code title="{_esc(sha)}">{_esc(sha[:12])}</code>' if sha else "-",
                     _fmt(meta.get("controller")), _fmt(meta.get("integrator")),
                     _fmt(meta.get("engine")), _fmt(meta.get("dt"), " s"),
                     f"{duration:g} s ({len(traj.t)} samples)",
                     _fmt(meta.get("urdfdyn_version"))))
    return "<h2>Runs</h2>" + _table(
        ("run", "file", "robot", "URDF", "URDF sha256", "controller", "integrator", "engine",
         "dt", "duration", "urdfdyn"), rows, "meta")
