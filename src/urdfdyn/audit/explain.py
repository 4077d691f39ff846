"""Findings: each measured disagreement tied to the known importer behaviours that explain it.

A reading that disagrees (a quantity above tolerance, a refusal, a different joint set) has as
candidates the :class:`~urdfdyn.audit.detectors.Cause` objects of the same peer and reading and
the peer's own explanations (one finding per behaviour and link or joint: a detector's cause and
the peer's report of the same behaviour are merged). A candidate explains only what its effect
accounts for, checked by :mod:`urdfdyn.audit.effects` (the file emulated as the peer reads it, the
as-intended reading, the refusal's error text). Whatever is left is an UNEXPLAINED finding with
the residual's size.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

from urdfdyn.audit.compare import ReadingResult, Reference
from urdfdyn.audit.detectors import JOINTS, REFUSE, Cause
from urdfdyn.audit.effects import Checked, canonical, check_refusal, check_values, describe_residual

__all__ = ["Finding", "explain"]


@dataclass(frozen=True)
class Finding:
    """One explanation (or the lack of one) of a peer's disagreement.

    Attributes:
        peer: the peer.
        reading: the reading.
        code: the behaviour's identifier; ``"unexplained"`` when none is known.
        quantities: the differing quantities it explains (or leaves unexplained).
        message: what happens.
        link: the link at fault, or ``None``.
        joint: the joint at fault, or ``None``.
        line: the URDF line at fault, or ``None``.
        remedy: the peer option or file change that removes it.
        check: how its size was checked (``"emulated"``, ``"as-intended reading agrees"``,
            ``"error text"``, ``"not measured"``; empty for an unexplained finding).
    """

    peer: str
    reading: str
    code: str
    quantities: tuple[str, ...]
    message: str
    link: str | None = None
    joint: str | None = None
    line: int | None = None
    remedy: str = ""
    check: str = ""

    @property
    def explained(self) -> bool:
        """Whether a known behaviour explains it."""
        return self.code != "unexplained"

    def as_dict(self) -> dict[str, object]:
        """The finding as JSON-ready values."""
        return {"peer": self.peer, "reading": self.reading, "code": self.code,
                "quantities": list(self.quantities), "message": self.message,
                "link": self.link, "joint": self.joint, "line": self.line,
                "remedy": self.remedy, "check": self.check, "explained": self.explained}


def _differing(result: ReadingResult) -> tuple[str, ...]:
    """What differs in ``result``: failing quantities, ``refuse`` or ``joints``."""
    if result.status == "failed":
        return (REFUSE,)
    if result.status == "joints":
        return (JOINTS,) + result.failing
    return result.failing


def _peer_causes(result: ReadingResult) -> list[Cause]:
    """The peer's own explanations as causes (no quantities given: they cover all)."""
    out = []
    for e in result.explanations:
        quantities = e.quantities or ("M", "g", "Cdq", "tau", "ddq", "mass", REFUSE, JOINTS)
        out.append(Cause(e.code, result.peer, (result.reading,), tuple(quantities), e.message,
                         link=e.link, joint=e.joint, line=getattr(e, "line", None),
                         remedy=e.remedy))
    return out


def _superseded(cause: Cause, own: Sequence[Cause], differing: Sequence[str]) -> bool:
    """Whether the peer's own explanations of the same link or joint cover what ``cause`` would.

    The peer saw the behaviour happen; the detector's static guess about the same link is then
    the same finding twice.
    """
    if cause.link is None and cause.joint is None:
        return False
    mine = {q for q in differing if q in cause.quantities}
    theirs = {q for c in own if (c.link, c.joint) == (cause.link, cause.joint)
              for q in c.quantities}
    return bool(mine) and mine <= theirs


def _merged(detected: Sequence[Cause], own: Sequence[Cause],
            differing: Sequence[str]) -> list[Cause]:
    """The candidates, one per behaviour and link or joint.

    A detector's cause and the peer's own report of the same behaviour on the same element are
    one finding: the peer's words (it saw it happen), the union of the quantities, and the
    detector's line (the element the remedy changes: the ``<inertia>`` of a mass-0 link, not its
    ``<mass>`` one line above). A peer's report of the behaviour without an element (a contact
    pair) absorbs the detector's. A detector cause of another behaviour on an element the peer
    explains is dropped (:func:`_superseded`).
    """
    out: list[Cause] = []
    index: dict[tuple[str, str | None, str | None], int] = {}
    for cause in own:   # the peer's reports of one behaviour on one element: the first one
        key = (canonical(cause.code), cause.link, cause.joint)
        if key not in index or (cause.link is None and cause.joint is None):
            index.setdefault(key, len(out))
            out.append(cause)
    bare = {canonical(c.code) for c in own if c.link is None and c.joint is None}
    for cause in detected:
        key = (canonical(cause.code), cause.link, cause.joint)
        if key[0] in bare:
            _absorb(out, key[0], cause)
            continue
        if key not in index:
            if not _superseded(cause, own, differing):
                out.append(cause)
            continue
        first = out[index[key]]
        quantities = first.quantities + tuple(q for q in cause.quantities
                                              if q not in first.quantities)
        line = cause.line or first.line
        message = re.sub(r"\(line \d+\)", f"(line {line})", first.message) if line \
            else first.message
        out[index[key]] = Cause(first.code, first.peer, first.readings, quantities, message,
                                link=first.link, joint=first.joint, line=line,
                                remedy=first.remedy or cause.remedy)
    return _setting_absorbs(out)


def _setting_absorbs(out: list[Cause]) -> list[Cause]:
    """The user's own ``<compiler inertiafromgeom>`` and what MuJoCo did per link: one finding.

    The setting (its line, its remedy) is the behaviour; the links it reached join its message.
    """
    setting = next((k for k, c in enumerate(out) if c.code == "mujoco-user-setting"
                    and "inertiafromgeom=" in c.message), None)
    if setting is None:
        return out
    reached = [c for c in out if canonical(c.code) == "mujoco-inertiafromgeom"
               and "user's inertiafromgeom" in c.message]
    if not reached:
        return out
    first = out[setting]
    names = ", ".join(repr(c.link) for c in reached[:6]) + \
        (f" and {len(reached) - 6} more" if len(reached) > 6 else "")
    quantities = first.quantities + tuple(dict.fromkeys(
        q for c in reached for q in c.quantities if q not in first.quantities))
    out[setting] = Cause(first.code, first.peer, first.readings, quantities,
                         f"{first.message} (MuJoCo did so for link(s) {names})", line=first.line,
                         remedy=first.remedy)
    return [c for c in out if not any(c is r for r in reached)]


def _absorb(out: list[Cause], code: str, cause: Cause) -> None:
    """The peer's bare report of ``code`` (pairs it saw) absorbs the detector's static count."""
    total = re.search(r"can collide (\d+) link pairs", cause.message)
    for k, own in enumerate(out):
        seen = re.search(r"between (\d+) link pair", own.message)
        if canonical(own.code) != code or own.link or own.joint or not (total and seen):
            continue
        more = int(total.group(1)) - int(seen.group(1))
        if more > 0 and "more possible" not in own.message:
            out[k] = Cause(own.code, own.peer, own.readings, own.quantities,
                           f"{own.message}; and {more} more possible pair(s) the file allows",
                           line=own.line, remedy=cause.remedy or own.remedy)


def _unexplained(result: ReadingResult, left: Sequence[str], residual: str = "") -> Finding:
    """The loud finding for what no cause covers."""
    if REFUSE in left:
        what = f"the peer's error: {result.error or 'the peer failed'}"
    elif JOINTS in left:
        what = (f"the joint sets differ (missing {list(result.missing_joints)}, extra "
                f"{list(result.extra_joints)})")
    elif residual:
        what = residual
    else:
        worst = ", ".join(f"{k} {result.errors[k]:.2e}" for k in left if k in result.errors)
        what = f"{', '.join(left)} differ from Pinocchio (max relative error {worst})"
    return Finding(result.peer, result.reading, "unexplained", tuple(left),
                   f"UNEXPLAINED: {result.peer} ({result.reading}): {what}; no known importer "
                   "behaviour of this file accounts for it")


def _finding(result: ReadingResult, cause: Cause, hit: tuple[str, ...], how: str) -> Finding:
    note = {"emulated": "checked: Pinocchio on the file as the peer reads it agrees",
            "as-intended reading agrees": "checked: the as-intended reading, without this "
                                          "option, agrees",
            "error text": "checked: the peer's error text",
            "peer's own computation": "checked: the peer's own computation failed so",
            "not measured": "size not measured"}.get(how, how)
    return Finding(result.peer, result.reading, cause.code, hit, f"{cause.message} [{note}]",
                   link=cause.link, joint=cause.joint, line=cause.line, remedy=cause.remedy,
                   check=how)


def _matched(result: ReadingResult, candidates: Sequence[Cause],
             differing: Sequence[str], how: str) -> tuple[list[Finding], list[str]]:
    """Findings by quantity alone (joint sets, or no values to check): the old rule."""
    findings: list[Finding] = []
    covered: set[str] = set()
    for cause in candidates:
        hit = tuple(q for q in differing if q in cause.quantities)
        if hit:
            covered.update(hit)
            findings.append(_finding(result, cause, hit, how))
    return findings, [q for q in differing if q not in covered]


def _uncomputed(result: ReadingResult, candidates: Sequence[Cause]) -> list[Finding]:
    """A finding per quantity the peer could not compute: the cause it names, else loud."""
    out = []
    for q, why in result.uncomputed.items():
        named = [c for c in candidates if tuple(c.quantities) == (q,)]
        out += [_finding(result, c, (q,), "peer's own computation") for c in named[:1]] or \
            [Finding(result.peer, result.reading, "unexplained", (q,),
                     f"UNEXPLAINED: {result.peer} ({result.reading}): {q} not computable: {why}")]
    return out


def _said(result: ReadingResult) -> list[Cause]:
    """Refusals the peer's own error text names with their element (a missing mesh)."""
    found = re.search(r"link '([^']+)' (<\w+> <mesh filename='[^']*'>) \(line (\d+)\): "
                      r"PyBullet cannot find the mesh", result.error or "")
    if result.peer != "pybullet" or not found:
        return []
    link, element, line = found.group(1), found.group(2), int(found.group(3))
    return [Cause("pybullet-missing-mesh", "pybullet", (result.reading,), (REFUSE,),
                  f"link {link!r} {element} (line {line}): PyBullet cannot find the mesh and "
                  "refuses the whole file; urdfdyn (and the dynamics) read no geometry",
                  link=link, line=line,
                  remedy="the mesh at that path, or package_dirs for its package")]


def _one(result: ReadingResult, candidates: list[Cause], ref: Reference | None,
         intended_agrees: bool) -> tuple[list[Finding], bool]:
    """The findings of one disagreeing reading and whether all of it is accounted for."""
    if result.uncomputed and result.status != "failed":
        found = _uncomputed(result, candidates)
        rest = [c for c in candidates if not set(c.quantities) <= set(result.uncomputed)]
        if not result.failing:
            return found, all(f.explained for f in found)
        more, whole = _compared(replace(result, uncomputed={}), rest, ref, intended_agrees)
        return found + more, whole and all(f.explained for f in found)
    return _compared(result, candidates, ref, intended_agrees)


def _compared(result: ReadingResult, candidates: list[Cause], ref: Reference | None,
              intended_agrees: bool) -> tuple[list[Finding], bool]:
    """The findings of a disagreeing reading whose quantities were all computed (or refused)."""
    differing = _differing(result)
    if result.status == "failed":
        candidates = candidates + _said(result)
        matched = check_refusal(result, [c for c in candidates if REFUSE in c.quantities])
        if not matched:
            return [_unexplained(result, [REFUSE])], False
        return [_finding(result, c, (REFUSE,), "error text") for c in matched], True
    if result.status == "joints" or ref is None or not result.values:
        how = "joint names compared" if result.status == "joints" else "not measured"
        findings, left = _matched(result, candidates, differing, how)
        if left:
            findings.append(_unexplained(result, left))
        return findings, not left
    checked: Checked = check_values(result, ref, candidates, intended_agrees)
    findings = [_finding(result, c, hit, how) for c, hit, how in checked.explained]
    if checked.residual:
        findings.append(_unexplained(result, list(checked.residual),
                                     describe_residual(checked, checked.residual)))
    return findings, not checked.residual


def explain(results: Sequence[ReadingResult], causes: Sequence[Cause],
            ref: Reference | None = None) -> list[Finding]:
    """The findings of every disagreeing reading.

    Args:
        results: the comparison's results (every peer and reading).
        causes: what the detectors found in the URDF.
        ref: the reference the results were compared with (its file and states are used to
            check each explanation's size); without it (or without a result's values) the
            findings say their size was not measured.

    Returns:
        One finding per behaviour that accounts for a differing quantity of a reading (merged
        per behaviour and element), and one ``"unexplained"`` finding per reading for what none
        accounts for.
    """
    by_reading: dict[int, list[Finding]] = {}
    intended: dict[str, bool] = {}
    order = sorted(range(len(results)), key=lambda i: results[i].reading != "as-intended")
    for i in order:
        result = results[i]
        if not result.differs:
            if result.reading == "as-intended":
                intended[result.peer] = True
            continue
        differing = _differing(result)
        own = _peer_causes(result)
        detected = [c for c in causes if c.peer == result.peer and result.reading in c.readings]
        findings, whole = _one(result, _merged(detected, own, differing), ref,
                               intended.get(result.peer, False))
        if result.reading == "as-intended":
            intended[result.peer] = whole
        by_reading[i] = findings
    return [f for i in range(len(results)) for f in by_reading.get(i, [])]
