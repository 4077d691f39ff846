"""Calling a user's engine: duck-typed protocol methods, batched or one state at a time, mapped to
the reference's joint order by name. Used by :func:`urdfdyn.check.crosscheck`."""

from __future__ import annotations

from typing import Callable, Mapping

import numpy as np

from ..engines.base import PROTOCOL_METHODS
from ..errors import EngineError, InvalidInput

__all__ = ["ALIASES", "EngineAdapter", "joint_permutation", "name_of", "safe_call"]

ALIASES = {method: (method, *{"inverse_dynamics": ("compute_torques",)}.get(method, ()))
           for method in PROTOCOL_METHODS}
"""Protocol method -> the attribute names that provide it (``compute_torques`` is the article's)."""


class _Method:
    """One protocol method of a user engine, called on (B, ...) batches in reference order.

    Tries one batched call; if that raises, gives the wrong shape or differs from per-state calls,
    it calls the method once per state instead.
    """

    def __init__(self, fn: Callable, name: str, out_tail: tuple, to_engine, from_engine):
        self.fn, self.name, self.out_tail = fn, name, out_tail
        self.to_engine, self.from_engine = to_engine, from_engine
        self.batched: bool | None = None

    def _single(self, args):
        out = np.asarray(self.fn(*args), dtype=float)
        if out.shape != self.out_tail:
            raise EngineError(f"{self.name} returned shape {out.shape} for one state, expected "
                              f"{self.out_tail}")
        return out

    def __call__(self, *arrays):
        args = [self.to_engine(a) for a in arrays]
        B = len(args[0])
        if self.batched is None:
            self._single([a[0] for a in args])  # raises EngineError on a wrong shape
            self.batched = False
            if B > 1:
                try:
                    out = np.asarray(self.fn(*args), dtype=float)
                    probe = np.array([self._single([a[i] for a in args])
                                      for i in range(min(B, 3))])
                    # rounding may differ between a batched and a single call (BLAS picks other
                    # kernels), which shows in entries that are ~0: compare against the scale
                    scale = float(np.max(np.abs(probe), initial=0.0)) if probe.size else 0.0
                    self.batched = (out.shape == (B, *self.out_tail) and np.allclose(
                        out[:len(probe)], probe, rtol=1e-12, atol=1e-12 * scale + 1e-300,
                        equal_nan=True))
                    if self.batched:
                        return self.from_engine(out)
                except Exception:
                    self.batched = False
        if self.batched:
            out = np.asarray(self.fn(*args), dtype=float)
            if out.shape != (B, *self.out_tail):
                raise EngineError(f"{self.name} returned shape {out.shape}, expected "
                                  f"{(B, *self.out_tail)}")
        else:
            out = np.array([self._single([a[i] for a in args]) for i in range(B)])
        return self.from_engine(out)


class EngineAdapter:
    """The engine's methods, mapped to the reference's joint order by name."""

    def __init__(self, engine, functions: Mapping[str, Callable], n: int, perm):
        self.methods: dict[str, _Method] = {}
        self.skipped: dict[str, str] = {}
        perm = np.asarray(perm)
        inv = np.argsort(perm)
        vec_in = lambda a: a[..., perm]              # reference order -> engine order
        vec_out = lambda a: a[..., inv]              # engine order -> reference order
        mat_out = lambda a: a[..., inv, :][..., :, inv]
        for method, aliases in ALIASES.items():
            fn = functions.get(method)
            if fn is None and engine is not None:
                fn = next((getattr(engine, a) for a in aliases
                           if callable(getattr(engine, a, None))), None)
            if fn is None:
                self.skipped[method] = "not provided"
                continue
            tail = (n, n) if method in ("mass_matrix", "coriolis_matrix") else (
                () if method.endswith("energy") else (n,))
            out = mat_out if len(tail) == 2 else (vec_out if tail else (lambda a: a))
            self.methods[method] = _Method(fn, method, tail, vec_in, out)

    def has(self, *names) -> bool:
        return all(name in self.methods for name in names)

    def __getattr__(self, name):
        try:
            return self.__dict__["methods"][name]
        except KeyError:
            raise AttributeError(name) from None


def name_of(obj) -> str:
    if obj is None:
        return "functions"
    name = getattr(obj, "name", None)
    return name if isinstance(name, str) else type(obj).__name__


def joint_permutation(engine, reference, n: int, joint_names):
    ref_names = tuple(getattr(reference, "joint_names", ()) or ())
    names = joint_names if joint_names is not None else getattr(engine, "joint_names", None)
    if names is None or not ref_names:
        return np.arange(n), ref_names
    names = tuple(names)
    if len(names) != n:
        raise InvalidInput(f"the engine names {len(names)} joints but the reference has {n}: "
                           f"{', '.join(ref_names)}")
    missing = [x for x in names if x not in ref_names]
    if missing:
        if joint_names is None:  # the engine's own labels do not match: compare by position
            return np.arange(n), ref_names
        raise InvalidInput(f"joint names {', '.join(missing)} are not in the reference; valid "
                           f"names: {', '.join(ref_names)}")
    return np.array([ref_names.index(x) for x in names]), ref_names


def safe_call(fn, *args):
    try:
        return fn(*args), None
    except Exception as exc:  # a user engine's bug becomes a failed row, not a crash
        return None, f"raised {type(exc).__name__}: {exc}"
