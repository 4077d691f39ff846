"""Calling a user's engine from a check: failures of the user's code become report rows.

The wrapping itself (batched or single-state calls, shapes, joint order by name) is
:func:`urdfdyn.engines.user.wrap_engine`, shared with simulation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..engines._user_calls import ALIASES

__all__ = ["ALIASES", "safe_call"]


def safe_call(fn: Callable[..., Any], *args: Any) -> tuple[Any, str | None]:
    """``(fn(*args), None)``, or ``(None, "raised Type: message")`` when the call raises."""
    try:
        return fn(*args), None
    except Exception as exc:  # a user engine's bug becomes a failed row, not a crash
        return None, f"raised {type(exc).__name__}: {exc}"
