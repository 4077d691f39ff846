"""Calling a user's engine from a check: failures of the user's code become report rows.

The wrapping itself (batched or single-state calls, shapes, joint order by name) is
:func:`urdfdyn.engines.user.wrap_engine`, shared with simulation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import EngineError

__all__ = ["safe_call"]


def safe_call(fn: Callable[..., Any], *args: Any,
              causes: list[BaseException] | None = None) -> tuple[Any, str | None]:
    """``(fn(*args), None)``, or ``(None, message)`` when the call raises.

    ``causes``, when given, collects the exception behind each failure (the user's own, with
    its traceback), for ``--debug``.

    An exception of the user's code, or an output that is not a real array of the right shape,
    arrives as an :class:`~urdfdyn.errors.EngineError` from the engine wrapper whose message names
    the method (and the user's file and line): that message is returned. Anything else gives
    ``"raised Type: message"``.
    """
    try:
        return fn(*args), None
    except EngineError as exc:
        # "mass_matrix raised RuntimeError: boom (at f:l)", "mass_matrix returned shape ...":
        # the message names the method
        if causes is not None:
            causes.append(exc.__cause__ or exc)
        return None, str(exc)
    except Exception as exc:  # a user engine's bug becomes a failed row, not a crash
        if causes is not None:
            causes.append(exc)
        return None, f"raised {type(exc).__name__}: {exc}"
