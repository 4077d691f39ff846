"""Pinocchio for one state: one raw ``pin`` call on the twin model and its own preallocated data.

:class:`OneState` serves ``PinocchioDynamics``' public methods when they are called with one
native float64 state of shape (nv,) (see :func:`~urdfdyn.engines._single.one_state`): on the
twin model (:func:`~urdfdyn.engines._pinocchio_twin.twin_model`, continuous joints as revolute)
joint angles are Pinocchio's ``q``, so a call is ``pin.computeGeneralizedGravity`` / ``rnea`` /
``crba`` / ``aba`` on the caller's arrays, with nothing converted or reshaped.

What the general path guarantees stays true, checked once when the engine is built (a probe on
a random state):

* results are new arrays: Pinocchio 4's bindings return ``data.tau``, ``data.M``, ``data.ddq``
  by value; where a binding returns a view into ``data`` instead, the call is followed by a copy;
* M has both triangles: Pinocchio's ``crba`` binding mirrors the upper triangle into the lower one;
  where it does not, the upper triangle is mirrored here.

Robots the twin does not apply to (a floating base, spherical or planar joints, coupled mimic
joints) have no :class:`OneState` and keep the general path.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from .base import FloatArray

__all__ = ["OneState", "one_state_for"]


class OneState:
    """One-state Pinocchio calls on a twin model (see the module docstring).

    Args:
        twin: a Pinocchio model whose configuration is the joint angles (nq = nv).

    Attributes:
        shape: ``(nv,)``, the shape of a state this path takes.
        gravity: ``q -> g(q)`` [N·m], (nv,).
        rnea: ``(q, dq, ddq) -> τ`` [N·m], (nv,).
        crba: ``q -> M(q)`` [kg·m²], (nv, nv), both triangles.
        aba: ``(q, dq, tau) -> ddq`` [rad/s²], (nv,), unchecked (the engine applies the
            singular-M policy).
    """

    def __init__(self, twin: Any):
        import pinocchio as pin

        self.model = twin
        self.data = twin.createData()
        self.shape: tuple[int, ...] = (int(twin.nv),)
        model, data = twin, self.data
        raw: dict[str, Callable[..., FloatArray]] = {
            "gravity": partial(pin.computeGeneralizedGravity, model, data),
            "rnea": partial(pin.rnea, model, data),
            "crba": partial(pin.crba, model, data),
            "aba": partial(pin.aba, model, data)}
        fresh = _returns_fresh_arrays(raw, self.shape[0])
        for name, fn in raw.items():
            if not fresh[name]:   # a view into data: copy it (never hand data's memory out)
                raw[name] = _copying(fn)
        if not fresh["symmetric"]:
            raw["crba"] = _mirrored(raw["crba"])
        self.gravity = raw["gravity"]
        self.rnea = raw["rnea"]
        self.crba = raw["crba"]
        self.aba = raw["aba"]


def one_state_for(model: Any) -> OneState | None:
    """The one-state path for a Pinocchio model, or ``None`` when its twin does not apply."""
    from ._pinocchio_twin import twin_model

    twin = twin_model(model)
    return None if twin is None or twin.nq != twin.nv else OneState(twin)


def _returns_fresh_arrays(calls: dict[str, Callable[..., FloatArray]], n: int) -> dict[str, bool]:
    """Per call: does a result stay unchanged by the next call (a new array, not a view)?

    Also ``"symmetric"``: is ``crba``'s M exactly symmetric although the lower triangle of
    ``data.M`` was poisoned with NaN first?
    """
    rng = np.random.default_rng(0)
    x = [rng.uniform(-1.0, 1.0, (3, n)) for _ in range(2)]
    args = {"gravity": 1, "rnea": 3, "crba": 1, "aba": 3}
    out: dict[str, bool] = {}
    for name, k in args.items():
        first = calls[name](*x[0][:k])
        kept = np.array(first, copy=True)
        second = calls[name](*x[1][:k])
        out[name] = second is not first and np.array_equal(first, kept, equal_nan=True)
    data = calls["crba"].args[1] if isinstance(calls["crba"], partial) else None
    if data is not None and n:
        M = np.array(data.M)
        M[np.tril_indices(n, -1)] = np.nan
        data.M = M
    M = calls["crba"](x[0][0])
    out["symmetric"] = bool(np.array_equal(M, M.T))
    return out


def _copying(fn: Callable[..., FloatArray]) -> Callable[..., FloatArray]:
    def call(*args: FloatArray) -> FloatArray:
        return np.array(fn(*args))
    return call


def _mirrored(fn: Callable[..., FloatArray]) -> Callable[..., FloatArray]:
    def call(q: FloatArray) -> FloatArray:
        M = fn(q)
        return np.triu(M) + np.triu(M, 1).T
    return call
