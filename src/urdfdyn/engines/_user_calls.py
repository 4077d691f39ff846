"""Calling one method of a user's engine: batched or one state at a time, shapes checked."""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import EngineError, InvalidInput
from .base import PROTOCOL_METHODS, FloatArray

__all__ = ["ALIASES", "UserMethod", "user_functions"]

ALIASES = {method: (method, *{"inverse_dynamics": ("compute_torques",)}.get(method, ()))
           for method in PROTOCOL_METHODS}
"""Protocol method -> the attribute names that provide it (``compute_torques`` is the article's)."""


def user_functions(obj: object, functions: Mapping[str, Callable[..., Any]]
                   ) -> dict[str, Callable[..., Any]]:
    """The protocol methods ``obj`` and ``functions`` provide, by protocol name.

    Raises:
        InvalidInput: a function name that is not a protocol method (nor ``compute_torques``).
    """
    unknown = set(functions) - set(ALIASES) - {"compute_torques"}
    if unknown:
        raise InvalidInput(f"unknown function(s) {', '.join(sorted(unknown))}; valid: "
                           f"{', '.join(ALIASES)}")
    given = dict(functions)
    if "compute_torques" in given:
        given.setdefault("inverse_dynamics", given.pop("compute_torques"))
    out: dict[str, Callable[..., Any]] = {}
    for method, aliases in ALIASES.items():
        fn = given.get(method)
        if fn is None and obj is not None and not isinstance(obj, type):
            fn = next((getattr(obj, a) for a in aliases if callable(getattr(obj, a, None))),
                      None)
        if fn is not None:
            out[method] = fn
    return out


def user_location(exc: BaseException) -> str:
    """`` (at FILE:LINE)``: where in the user's code ``exc`` was raised.

    That is the innermost frame outside urdfdyn, or ``""`` when the traceback has none.
    """
    frames = traceback.extract_tb(exc.__traceback__)
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    mine = [f for f in frames if not os.path.abspath(f.filename).startswith(package)]
    return f" (at {mine[-1].filename}:{mine[-1].lineno})" if mine else ""


class UserMethod:
    """One protocol method of a user engine, called on ``(B, ...)`` float batches.

    The first call with two or more states decides whether the method takes batches: one batched
    call that raises, gives the wrong shape or differs from per-state calls means one state at a
    time from then on.
    Every call checks the output's shape.

    Args:
        fn: the user's callable.
        name: the protocol method name, for messages.
        out_tail: the shape of one state's result: ``(n, n)``, ``(n,)`` or ``()``.
    """

    def __init__(self, fn: Callable[..., Any], name: str, out_tail: tuple[int, ...]):
        self.fn, self.name, self.out_tail = fn, name, out_tail
        self.batched: bool | None = None

    def _call(self, args: Sequence[ArrayLike]) -> Any:
        """The user's function on ``args``.

        What it raises becomes an :class:`EngineError` naming the method and the user's file and
        line (the original exception is its ``__cause__``).
        """
        try:
            return self.fn(*args)
        except Exception as exc:
            raise EngineError(f"{self.name} raised {type(exc).__name__}: {exc}"
                              f"{user_location(exc)}") from exc

    def _single(self, args: Sequence[ArrayLike]) -> FloatArray:
        out = np.asarray(self._call(args), dtype=float)
        if out.shape != self.out_tail:
            raise EngineError(f"{self.name} returned shape {out.shape} for one state, expected "
                              f"{self.out_tail}")
        return out

    def _batch(self, args: Sequence[FloatArray], B: int) -> FloatArray:
        out = np.asarray(self._call(args), dtype=float)
        if out.shape != (B, *self.out_tail):
            raise EngineError(f"{self.name} returned shape {out.shape} for {B} states, "
                              f"expected {(B, *self.out_tail)}")
        return out

    def _decide(self, args: Sequence[FloatArray], B: int) -> FloatArray | None:
        """First call on a batch: the batched result if the method takes batches, else ``None``.

        One state is answered without deciding (a later batch decides).
        """
        first = self._single([a[0] for a in args])  # raises EngineError on a wrong shape
        if B < 2:
            return first[None]
        self.batched = False
        try:
            out = np.asarray(self.fn(*args), dtype=float)
            probe = np.array([self._single([a[i] for a in args]) for i in range(min(B, 3))])
        except Exception:  # a single-state method may fail on a batch in any way
            return None
        # rounding may differ between a batched and a single call (BLAS picks other kernels),
        # which shows in entries that are ~0: compare against the scale
        scale = float(np.max(np.abs(probe), where=np.isfinite(probe), initial=0.0))
        self.batched = bool(out.shape == (B, *self.out_tail) and np.allclose(
            out[:len(probe)], probe, rtol=1e-12, atol=1e-12 * scale + 1e-300, equal_nan=True))
        return out if self.batched else None

    def __call__(self, *args: FloatArray) -> FloatArray:
        """Results for ``(B, n)`` arguments, shape ``(B, *out_tail)``.

        Raises:
            EngineError: the method returned an array of the wrong shape.
        """
        B = len(args[0])
        if self.batched is None:
            out = self._decide(args, B)
            if out is not None:
                return out
        if self.batched:
            return self._batch(args, B)
        out = np.empty((B, *self.out_tail))
        for i in range(B):
            out[i] = self._single([a[i] for a in args])
        return out
