"""Calling a user's engine from a check: failures of the user's code become report rows.

The wrapping itself (batched or single-state calls, shapes, joint order by name) is
:func:`urdfdyn.engines.user.wrap_engine`, shared with simulation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import EngineError

__all__ = ["safe_call"]


def safe_call(fn: Callable[..., Any], *args: Any) -> tuple[Any, str | None]:
    """``(fn(*args), None)``, or ``(None, "raised Type: message")`` when the call raises.

    An exception of the user's code arrives wrapped by the engine wrapper (an
    :class:`~urdfdyn.errors.EngineError` whose message names the method and the user's file and
    line); the row then says what the user's code raised, where.
    """
    try:
        return fn(*args), None
    except EngineError as exc:
        cause = exc.__cause__
        if cause is not None:   # the user's own exception: "raised RuntimeError: boom (at f:l)"
            return None, str(exc).split(" ", 1)[1]
        return None, str(exc)
    except Exception as exc:  # a user engine's bug becomes a failed row, not a crash
        return None, f"raised {type(exc).__name__}: {exc}"
