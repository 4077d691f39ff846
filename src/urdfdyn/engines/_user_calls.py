"""Calling one method of a user's engine: batched or one state at a time, shapes checked."""

from __future__ import annotations

import os
import sysconfig
import traceback
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import EngineError, InvalidInput, UrdfDynError
from .base import PROTOCOL_METHODS, FloatArray

__all__ = ["ALIASES", "UserMethod", "user_functions", "user_location", "real_output", "call_user"]

_REAL_KINDS = frozenset("fiu")
"""dtype kinds a user's output may have (float, signed and unsigned integer): converted to float64.
Complex values (their imaginary part would be dropped), object arrays (sympy expressions, ragged
lists), booleans and strings are refused."""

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


def _library_dirs() -> tuple[str, ...]:
    """Folders of installed code (stdlib, site-packages) and urdfdyn's own package."""
    paths = sysconfig.get_paths()
    dirs = {os.path.abspath(paths[k]) for k in ("stdlib", "platstdlib", "purelib", "platlib")
            if k in paths}
    return tuple(sorted(dirs))


_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def user_location(exc: BaseException, user_files: tuple[str, ...] = ()) -> str:
    """`` (at FILE:LINE)``: where in the user's code ``exc`` was raised.

    The innermost frame of the traceback in one of ``user_files`` (the user's module), else the
    innermost frame outside urdfdyn, the standard library, site-packages and frozen importlib
    code, else the innermost frame outside urdfdyn; ``""`` when there is none. A
    :class:`SyntaxError` names the offending line of the file it is about.
    """
    if isinstance(exc, SyntaxError) and exc.filename and exc.lineno:
        return f" (at {exc.filename}:{exc.lineno})"
    frames = [f for f in traceback.extract_tb(exc.__traceback__)
              if not f.filename.startswith("<")
              and not os.path.abspath(f.filename).startswith(_PACKAGE + os.sep)]
    wanted = {os.path.abspath(f) for f in user_files}
    libraries = _library_dirs()
    for choose in (lambda f: os.path.abspath(f.filename) in wanted,
                   lambda f: not os.path.abspath(f.filename).startswith(libraries),
                   lambda f: True):
        mine = [f for f in frames if choose(f)]
        if mine:
            return f" (at {mine[-1].filename}:{mine[-1].lineno})"
    return ""


def source_file(fn: object) -> tuple[str, ...]:
    """The file defining ``fn`` (a function, bound method or callable object), or ``()``."""
    target = getattr(fn, "__func__", fn)
    code = getattr(target, "__code__", None)
    if code is None:   # a callable object: its class's __call__
        code = getattr(vars(type(fn)).get("__call__"), "__code__", None)
    return (code.co_filename,) if code is not None else ()


def call_user(fn: Callable[..., Any], what: str, *args: Any) -> Any:
    """``fn(*args)``; whatever the user's code raises becomes an :class:`EngineError`.

    Any :class:`BaseException` but :class:`KeyboardInterrupt` (so also ``sys.exit()`` and
    :class:`SystemExit`) is reported as ``"WHAT raised TYPE: MESSAGE (at FILE:LINE)"`` (the place:
    :func:`user_location`) with the original as ``__cause__``; urdfdyn's own errors raised from
    inside (e.g. a singular M found by a urdfdyn engine the user calls) pass through.
    """
    try:
        return fn(*args)
    except (KeyboardInterrupt, UrdfDynError):
        raise
    except BaseException as exc:
        message = f": {exc}" if str(exc) else ""
        if isinstance(exc, SystemExit):
            message = f" (code {exc.code!r}): user code must not exit the program"
        raise EngineError(f"{what} raised {type(exc).__name__}{message}"
                          f"{user_location(exc, source_file(fn))}") from exc


def real_output(value: Any, what: str, shape: tuple[int, ...], where: str = "",
                error: type[UrdfDynError] = EngineError) -> FloatArray:
    """``value`` as a float64 array of ``shape``, or an :class:`EngineError` saying why not.

    Cheap on the hot path: a float64 ndarray of the right shape is returned as is.

    Args:
        value: what the user's code returned.
        what: the method (or controller) name, for the message.
        shape: the expected shape, e.g. ``(n,)``; a scalar is not broadcast.
        where: words after the shape in the message (``" for 3 states"``, ``" at t = 0.5 s"``).
        error: the error class raised (default :class:`EngineError`).

    Raises:
        EngineError: (or ``error``) complex, object, boolean or string values, a ragged
            sequence, or another shape.
    """
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == shape:
        return value
    try:
        out = np.asarray(value)
    except (ValueError, TypeError) as exc:   # ragged lists and the like
        raise error(f"{what} returned {type(value).__name__} that is not an array of "
                          f"numbers{where} ({exc}); return a float array of shape {shape}"
                          ) from None
    if out.dtype.kind not in _REAL_KINDS:
        kind = {"c": f"complex values (dtype {out.dtype})",
                "O": "an object array (dtype object, e.g. symbolic expressions)",
                "b": "booleans"}.get(out.dtype.kind, f"values of dtype {out.dtype}")
        raise error(f"{what} returned {kind}{where}; return a real float array of shape "
                    f"{shape}")
    if out.shape != shape:
        raise error(f"{what} returned shape {out.shape}{where}, expected {shape}")
    return out.astype(np.float64, copy=False)


class UserMethod:
    """One protocol method of a user engine, called on ``(B, ...)`` float batches.

    The first call with two or more states decides whether the method takes batches: one batched
    call that raises, gives the wrong shape or differs from per-state calls means one state at a
    time from then on.
    Every call checks the output's shape and dtype (:func:`real_output`: real numbers only, no
    broadcasting), and what the user's code raises or exits with is an :class:`EngineError`
    (:func:`call_user`).

    Args:
        fn: the user's callable.
        name: the protocol method name, for messages.
        out_tail: the shape of one state's result: ``(n, n)``, ``(n,)`` or ``()``.
    """

    def __init__(self, fn: Callable[..., Any], name: str, out_tail: tuple[int, ...]):
        self.fn, self.name, self.out_tail = fn, name, out_tail
        self.batched: bool | None = None

    def _call(self, args: Sequence[ArrayLike]) -> Any:
        """The user's function on ``args`` (see :func:`call_user`)."""
        return call_user(self.fn, self.name, *args)

    def _single(self, args: Sequence[ArrayLike]) -> FloatArray:
        out = self._call(args)
        if type(out) is np.ndarray and out.dtype == np.float64 and out.shape == self.out_tail:
            return out
        return real_output(out, self.name, self.out_tail, " for one state")

    def _batch(self, args: Sequence[FloatArray], B: int) -> FloatArray:
        out = self._call(args)
        shape = (B, *self.out_tail)
        if type(out) is np.ndarray and out.dtype == np.float64 and out.shape == shape:
            return out
        return real_output(out, self.name, shape, f" for {B} states")

    def _decide(self, args: Sequence[FloatArray], B: int) -> FloatArray | None:
        """First call on a batch: the batched result if the method takes batches, else ``None``.

        One state is answered without deciding (a later batch decides).
        """
        first = self._single([a[0] for a in args])  # raises EngineError on a wrong shape
        if B < 2:
            return first[None]
        self.batched = False
        try:
            out = self._batch(args, B)
            probe = np.array([self._single([a[i] for a in args]) for i in range(min(B, 3))])
        except UrdfDynError:  # a single-state method may fail on a batch in any way
            return None
        # rounding may differ between a batched and a single call (BLAS picks other kernels),
        # which shows in entries that are ~0: compare against the scale
        scale = float(np.max(np.abs(probe), where=np.isfinite(probe), initial=0.0))
        self.batched = bool(np.allclose(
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
