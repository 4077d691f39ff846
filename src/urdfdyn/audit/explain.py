"""Findings: each measured disagreement tied to the known importer behaviours that explain it.

A reading that disagrees (a quantity above tolerance, a refusal, a different joint set) is
explained by the :class:`~urdfdyn.audit.detectors.Cause` objects of the same peer and reading
whose quantities cover what differs, and by the peer's own explanations. Whatever no cause covers
is an UNEXPLAINED finding: the audit knows no reason for it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from urdfdyn.audit.compare import ReadingResult
from urdfdyn.audit.detectors import JOINTS, REFUSE, Cause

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

    @property
    def explained(self) -> bool:
        """Whether a known behaviour explains it."""
        return self.code != "unexplained"

    def as_dict(self) -> dict[str, object]:
        """The finding as JSON-ready values."""
        return {"peer": self.peer, "reading": self.reading, "code": self.code,
                "quantities": list(self.quantities), "message": self.message,
                "link": self.link, "joint": self.joint, "line": self.line,
                "remedy": self.remedy, "explained": self.explained}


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


def _unexplained(result: ReadingResult, left: Sequence[str]) -> Finding:
    """The loud finding for what no cause covers."""
    if REFUSE in left:
        what = f"{result.error or 'the peer failed'}"
    elif JOINTS in left:
        what = (f"the joint sets differ (missing {list(result.missing_joints)}, extra "
                f"{list(result.extra_joints)})")
    else:
        worst = ", ".join(f"{k} {result.errors[k]:.2e}" for k in left if k in result.errors)
        what = f"{', '.join(left)} differ from Pinocchio (max relative error {worst})"
    return Finding(result.peer, result.reading, "unexplained", tuple(left),
                   f"UNEXPLAINED: {result.peer} ({result.reading}): {what}; no known importer "
                   "behaviour of this file explains it")


def explain(results: Sequence[ReadingResult], causes: Sequence[Cause]) -> list[Finding]:
    """The findings of every disagreeing reading.

    Args:
        results: the comparison's results (every peer and reading).
        causes: what the detectors found in the URDF.

    Returns:
        One finding per cause that covers a differing quantity of a reading, and one
        ``"unexplained"`` finding per reading for the quantities no cause covers.
    """
    findings: list[Finding] = []
    for result in results:
        if not result.differs:
            continue
        differing = _differing(result)
        own = _peer_causes(result)
        candidates = [c for c in causes if c.peer == result.peer and result.reading in c.readings
                      and not _superseded(c, own, differing)] + own
        covered: set[str] = set()
        for cause in candidates:
            hit = tuple(q for q in differing if q in cause.quantities)
            if not hit:
                continue
            covered.update(hit)
            findings.append(Finding(result.peer, result.reading, cause.code, hit, cause.message,
                                    link=cause.link, joint=cause.joint, line=cause.line,
                                    remedy=cause.remedy))
        left = [q for q in differing if q not in covered]
        if left:
            findings.append(_unexplained(result, left))
    return findings
