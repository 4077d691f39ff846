"""Recognising a floating-base convention mismatch: :func:`base_convention_hint`.

When a floating-base engine fails, its results are re-read in every other base convention of
:data:`~urdfdyn.engines.base_conventions.CONVENTIONS` (velocity frames and order) and
configuration layout (:data:`~urdfdyn.engines.base_conventions.CONFIGURATION_LAYOUTS`): if one
reading matches the reference on every quantity the engine provides, the engine was derived in
that convention, and the failed rows say so, with the one line that wraps it
(:func:`urdfdyn.in_base_convention`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..engines.base_conventions import (
    CONFIGURATION_LAYOUTS,
    CONVENTIONS,
    BaseConvention,
    BaseConventionEngine,
)
from .adapter import safe_call

if TYPE_CHECKING:
    from .context import CheckContext

__all__ = ["base_convention_hint", "HINT_STATES", "convention_call"]

HINT_STATES = 4
"""Sampled states each candidate convention is tried on (a wrong reading fails on any state)."""

_ROWS = ("M", "C·dq", "g", "tau", "ddq", "KE", "PE")
"""Reference rows a base convention changes (the order in which candidates are judged)."""

_LAYOUT_WORDS = {"xyzw": "(x, y, z, qx, qy, qz, qw, joints)",
                 "wxyz": "(x, y, z, qw, qx, qy, qz, joints)",
                 "wxyz-first": "(qw, qx, qy, qz, x, y, z, joints)",
                 "angles": "urdfdyn's nv angles"}


def convention_call(engine: BaseConventionEngine, row: str, q: Any, dq: Any, ddq: Any,
                    tau: Any) -> Callable[[], Any] | None:
    """A call of ``engine`` computing row ``row`` (``None`` when it lacks the method)."""
    calls: dict[str, tuple[str, Callable[[], Any]]] = {
        "M": ("mass_matrix", lambda: engine.mass_matrix(q)),
        "C·dq": ("coriolis_matrix", lambda: np.einsum(
            "bij,bj->bi", engine.coriolis_matrix(q, dq), dq)),
        "g": ("gravity_vector", lambda: engine.gravity_vector(q)),
        "tau": ("inverse_dynamics",
                lambda: engine.inverse_dynamics(q, dq, ddq)),
        "ddq": ("forward_dynamics",
                lambda: engine.forward_dynamics(q, dq, tau)),
        "KE": ("kinetic_energy", lambda: engine.kinetic_energy(q, dq)),
        "PE": ("potential_energy", lambda: engine.potential_energy(q)),
    }
    method, call = calls[row]
    return call if callable(getattr(engine, method, None)) else None


def _velocity_conventions() -> list[BaseConvention]:
    """The named conventions, then the other combinations of frames and order (``custom``)."""
    named = list(CONVENTIONS.values())
    have = {(c.linear, c.angular, c.angular_first) for c in named}
    others = [BaseConvention("custom", lin, ang, first, "xyzw", "")
              for lin in ("local", "world") for ang in ("local", "world")
              for first in (False, True) if (lin, ang, first) not in have]
    return named + others


def _candidates(current: str) -> Iterator[BaseConvention]:
    """Every other reading of the base, most likely first.

    The engine's own q layout with each velocity convention, then each convention's own
    layout, then the rest.
    """
    seen: set[tuple[object, ...]] = {("pinocchio", current)}
    conventions = _velocity_conventions()
    for layouts in (lambda c: [current], lambda c: [c.configuration],
                    lambda c: list(CONFIGURATION_LAYOUTS)):
        for convention in conventions:
            for layout in layouts(convention):
                key = (convention.name, convention.linear, convention.angular,
                       convention.angular_first, layout)
                if (convention.name, layout) not in seen and key not in seen:
                    seen.add(key)
                    yield replace(convention, configuration=layout)


def _matches(ctx: CheckContext, candidate: BaseConventionEngine, rows: list[str]) -> float | None:
    """The largest relative error of ``candidate`` over ``rows`` on the first states, or None."""
    k = min(HINT_STATES, len(ctx.q))
    q, dq, ddq, tau = ctx.q[:k], ctx.dq[:k], ctx.ddq[:k], ctx.ref["tau"][:k]
    worst = 0.0
    for row in rows:
        call = convention_call(candidate, row, q, dq, ddq, tau)
        if call is None:
            continue
        value, error = safe_call(call)
        if error or value is None:
            return None
        ref = ctx.ref[row]
        scale = max(float(np.max(np.abs(ref))), float(np.max(np.abs(ctx.ref["tau"])))
                    if row in ("C·dq", "g") else 0.0, 1e-300)
        value = np.asarray(value, dtype=float)
        if value.shape != ref[:k].shape or not np.all(np.isfinite(value)):
            return None
        rel = float(np.max(np.abs(value - ref[:k]))) / scale
        if not rel <= max(ctx.tol[row], 1e-8):
            return None
        worst = max(worst, rel)
    return worst


def base_convention_hint(ctx: CheckContext) -> None:
    """Add the base-convention finding to the failed rows, when one reading explains them."""
    robot = getattr(ctx.reference, "robot", None)
    # rows that raised count too: an engine that takes another q layout may fail on urdfdyn's
    failed = [r for r in ctx.rows if r.quantity in _ROWS and not r.passed]
    if robot is None or not getattr(robot, "floating_base", False) or not failed:
        return
    eng = ctx.engine
    if isinstance(eng.wrapped, BaseConventionEngine):   # already wrapped: not a mix-up of these
        return
    current = "xyzw" if eng.accepts_configuration else "angles"
    inner = eng.wrapped if eng.wrapped is not None else None
    rows = [r for r in _ROWS if any(x.quantity == r for x in ctx.rows)]
    for convention in _candidates(current):
        try:
            candidate = BaseConventionEngine(inner, convention, robot, eng.functions)
        except Exception:   # noqa: BLE001 - a reading that cannot even be built is not the one
            continue
        # one quantity first (cheap), then every quantity the engine provides
        first = _matches(ctx, candidate, rows[:1])
        if first is None:
            continue
        error = _matches(ctx, candidate, rows)
        if error is None:
            continue
        _report(ctx, convention, current, error, failed)
        return


def _wrapping(convention: BaseConvention) -> str:
    """The call that wraps an engine of ``convention``."""
    name, layout = convention.name, convention.configuration
    if name in CONVENTIONS:
        extra = f", configuration={layout!r}" if layout != CONVENTIONS[name].configuration else ""
        return f"ud.in_base_convention(engine, {name!r}, description{extra})"
    return (f"ud.in_base_convention(engine, BaseConvention('mine', linear={convention.linear!r}, "
            f"angular={convention.angular!r}, angular_first={convention.angular_first}, "
            f"configuration={layout!r}), description) (BaseConvention from "
            "urdfdyn.engines.base_conventions)")


def _report(ctx: CheckContext, convention: BaseConvention, current: str, error: float,
            failed: list[Any]) -> None:
    layout = convention.configuration
    q_words = f"; q = {_LAYOUT_WORDS[layout]}" if layout != current else ""
    which = (f"the {convention.name!r} convention" if convention.name in CONVENTIONS
             else "a convention of its own")
    line = (f"base convention: the engine matches the reference (to {error:.1e} relative) read "
            f"in {which} ({convention.velocity_words}{q_words}), not urdfdyn's "
            "(Pinocchio's: root_joint.vx ... wz = the root link's velocity in its own frame, "
            f"linear first). Wrap it: {_wrapping(convention)}, e.g. returned by your factory")
    failed[0].diagnosis.insert(0, line)
    for row in failed[1:]:
        row.diagnosis.insert(0, f"explained by the base convention (see the {failed[0].quantity} "
                                "row)")
