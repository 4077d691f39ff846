"""Whether a known behaviour accounts for what was measured: its effect checked, not its name.

A candidate behaviour (a detector's cause or the peer's own explanation) explains a disagreement
only when its effect has the size measured:

* **emulated** (:mod:`urdfdyn.audit.emulate`): the file rewritten as the peer reads it; Pinocchio
  on that copy, on the very same states, must agree with the peer within the tolerance. Backward
  elimination drops emulations that make the prediction worse; leave-one-out then keeps only the
  behaviours without which a quantity stops agreeing (one that changes nothing measured is not
  reported);
* **a peer option** (no URDF change reproduces it: contacts, passive forces, a free root...): the
  as-intended reading *is* the peer with those options off, so an as-loaded difference left after
  emulation is the options' when the as-intended reading agrees (after its own emulations); else
  the finding says its size was not measured;
* **a refusal**: only when the peer's error text is what that behaviour produces
  (:data:`REFUSALS`).

Whatever no checked behaviour accounts for stays as a residual, reported UNEXPLAINED with its size.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from urdfdyn.audit.compare import (
    TOLERANCE,
    ReadingResult,
    Reference,
    ddq_tolerance,
    errors_against,
    evaluate,
)
from urdfdyn.audit.detectors import Cause
from urdfdyn.audit.emulate import ALIASES, EMULATORS, emulate, set_armature

__all__ = ["REFUSALS", "Checked", "check_values", "check_refusal", "canonical", "errors_with"]

REFUSALS: dict[str, str] = {
    "pybullet-asymmetric-inertia": r"PyBullet's calculate\w+ failed \(Internal error",
    "mujoco-triangle-refuses": r"A \+ B >= C|positive eigenvalues",
    "mujoco-singular-inertia": r"mjMINVAL|moving bodies|positive eigenvalues",
    "mujoco-massless-body": r"mjMINVAL|moving bodies",
    "pybullet-missing-mesh": r"PyBullet cannot find the mesh",
    "mujoco-mesh-compile": r"mesh",
    "drake-unknown-mimic-refuses": r"mimic",
    "drake-fixed-mimic-refuses": r"mimic",
}
"""What each refusing behaviour's error text contains (a regular expression, case-insensitive).
When the text names the element at fault (MuJoCo's ``Element name 'x'``, an adapter's ``link
'x'``), the behaviour must concern that link too."""


PRIMARY = frozenset({"M", "g", "mass"})
"""Quantities a model change shows in first: an inertia change in M, gravity in g, a mass in mass
(C·dq, τ and ddq follow from them; a behaviour listing one of these must change it)."""

REFUSE_ONLY = frozenset(REFUSALS) - {"mujoco-mesh-compile"}
"""Refusals and nothing else: a peer that computed did not do them (MuJoCo's inflation of a
singular inertia to mjMINVAL = 1e-15 is below any tolerance); MuJoCo's mesh compile also
recomputes inertias (an as-loaded option)."""

FILE_WIDE = frozenset({"mujoco-mesh-compile"})
"""Behaviours found once for the whole file (the cause names the first link concerned): the
element a refusal names need not be that link."""


def canonical(code: str) -> str:
    """The behaviour's code, a peer's own name for a detector's behaviour mapped to it."""
    return ALIASES.get(code, code)


@dataclass
class Checked:
    """What the check of one reading found.

    Attributes:
        explained: ``(cause, quantities, how)``: each behaviour kept, the quantities it accounts
            for and how that was checked (``"emulated"``, ``"as-intended reading agrees"``,
            ``"not measured"``, ``"error text"``).
        residual: the quantities still off and their relative error after the emulations.
        applied: the emulated behaviours, in words (for the residual's message).
        rejected: the behaviours whose emulation made the prediction worse (dropped).
    """

    explained: list[tuple[Cause, tuple[str, ...], str]] = field(default_factory=list)
    residual: dict[str, float] = field(default_factory=dict)
    applied: list[str] = field(default_factory=list)
    rejected: list[str] = field(default_factory=list)


def _tolerances(result: ReadingResult, ref: Reference) -> dict[str, float]:
    tol = {k: TOLERANCE for k in ("M", "g", "Cdq", "tau", "mass")}
    tol["ddq"] = result.tolerances.get("ddq", ddq_tolerance(ref.condition))
    return tol


def errors_with(result: ReadingResult, ref: Reference, causes: Sequence[Cause]) -> dict[str, float]:
    """The peer's errors against Pinocchio on the file rewritten by ``causes``."""
    if not causes:
        return dict(result.errors)
    from urdfdyn.model.robot import from_text

    text, _ = emulate(ref.robot.urdf.root, list(causes), floating=bool(ref.robot.floating_base))
    robot = from_text(text, floating_base=bool(ref.robot.floating_base), geometry=False,
                      mimic=getattr(ref.robot, "mimic", "independent"))
    set_armature(robot)   # Drake's reflected rotor inertia (the only non-URDF emulation)
    values, total, static = evaluate(robot, ref)
    peer_mass = result.total_mass[0] if result.total_mass else total
    out = errors_against(values, result.values, (peer_mass, total, static))
    # a quantity the peer refused (no values) stays as measured: no emulation computes it
    return {k: out.get(k, v) for k, v in result.errors.items()}


def _failing(errors: dict[str, float], tol: dict[str, float]) -> set[str]:
    return {k for k, v in errors.items() if not v <= tol.get(k, TOLERANCE)}


def _groups(candidates: Sequence[Cause]) -> dict[str, list[Cause]]:
    out: dict[str, list[Cause]] = {}
    for cause in candidates:
        if canonical(cause.code) in EMULATORS:
            out.setdefault(canonical(cause.code), []).append(cause)
    return out


def _flatten(groups: dict[str, list[Cause]], without: str | None = None) -> list[Cause]:
    return [c for code, causes in groups.items() if code != without for c in causes]


def check_values(result: ReadingResult, ref: Reference, candidates: Sequence[Cause],
                 intended_agrees: bool) -> Checked:
    """Check the candidates of a disagreeing (compared) reading against the measured values.

    Args:
        result: the reading (``status == "disagree"``, with :attr:`ReadingResult.values`).
        ref: the reference it was compared with.
        candidates: the behaviours that might explain it.
        intended_agrees: whether the same peer's as-intended reading agrees after its own
            emulations (an as-loaded option is then measured by it).

    Returns:
        The behaviours kept, with the quantities each accounts for, and the residual.
    """
    tol = _tolerances(result, ref)
    differing = set(result.failing)
    _, applied = emulate(ref.robot.urdf.root, list(candidates),
                         floating=bool(ref.robot.floating_base))
    groups = _groups([c for c in candidates if any(c is a for a in applied)])
    errors = errors_with(result, ref, _flatten(groups))
    improved, rejected = True, []
    while improved and groups:   # backward elimination: drop what makes the prediction worse
        improved = False
        for code in list(groups):
            trial = errors_with(result, ref, _flatten(groups, code))
            if len(_failing(trial, tol)) < len(_failing(errors, tol)):
                rejected.append(groups.pop(code)[0].code)
                errors, improved = trial, True
                break
    now_failing = _failing(errors, tol)
    agree = differing - now_failing
    out = Checked(rejected=rejected)
    for code in list(groups):
        without = _failing(errors_with(result, ref, _flatten(groups, code)), tol)
        needed = tuple(q for q in result.errors if q in agree and q in without)
        if not needed:
            continue
        for cause in groups[code]:
            out.explained.append((cause, needed, "emulated"))
    out.applied = [f"{causes[0].code} on " + ", ".join(repr(c.link or c.joint)
                                                        for c in causes[:4])
                   + (f" and {len(causes) - 4} more" if len(causes) > 4 else "")
                   for causes in groups.values()]
    if agree and not out.explained:   # redundant emulations: together they are needed
        for causes in groups.values():
            for cause in causes:
                out.explained.append((cause, tuple(q for q in result.errors if q in agree),
                                      "emulated"))
    left = [q for q in result.errors if q in now_failing]
    options = [c for c in candidates if canonical(c.code) not in EMULATORS
               and c.code not in REFUSE_ONLY]
    for cause in options:
        hit = tuple(q for q in left if q in cause.quantities)
        # a behaviour that changes the model's inertia, gravity or mass shows in M, g or the
        # total mass: where none of those of its own differs, it explains no force difference
        primary = set(cause.quantities) & PRIMARY
        if not hit or (primary and not primary & differing):
            continue
        if result.reading == "as-loaded" and intended_agrees and \
                tuple(cause.readings) == ("as-loaded",):
            out.explained.append((cause, hit, "as-intended reading agrees"))
        else:
            out.explained.append((cause, hit, "not measured"))
    covered = {q for c, qs, how in out.explained if how != "emulated" for q in qs}
    out.residual = {q: errors[q] for q in left if q not in covered}
    return out


def check_refusal(result: ReadingResult, candidates: Sequence[Cause]) -> list[Cause]:
    """The refusing behaviours whose error text matches what the peer said."""
    text = result.error or ""
    named = {a or b for a, b in re.findall(r"Element name '([^']+)'|link '([^']+)'", text)}
    return [c for c in candidates
            if canonical(c.code) in REFUSALS
            and re.search(REFUSALS[canonical(c.code)], text, re.IGNORECASE)
            and (not named or c.link is None or c.link in named or c.code in FILE_WIDE)]


def describe_residual(checked: Checked, errors: dict[str, Any]) -> str:
    """E.g. ``"after drake-zero-mass-sphere on 'x', M still differs by 6.9e+02"``."""
    what = ", ".join(f"{q} still differs by {v:.2e}" for q, v in errors.items())
    if not checked.applied:
        what = what.replace("still differs", "differs")
    else:
        what = f"after emulating {'; '.join(checked.applied)}, {what}"
    if checked.rejected:
        what += f" (the emulation of {', '.join(checked.rejected)} does not reproduce it)"
    return what
