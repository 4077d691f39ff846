"""Interim: a duck-typed engine seen through the :class:`~urdfdyn.engines.base.Engine` contract.

:func:`~urdfdyn.sim.simulator.simulate` takes an :class:`Engine`; an object that only has some
protocol methods is wrapped here, once, at its boundary. (The engines package is getting the one
wrapper for user engines, ``engines.user.wrap_engine``; when it lands, :func:`as_engine` calls it
and this module goes.) A single-state object (one state per call) is called row by row for a
batch; a missing ``kinetic_energy`` is ½ dqᵀ M dq; a missing method raises
:class:`~urdfdyn.errors.EngineError` naming it when the simulation needs it.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..engines.base import Engine, ModelIdentity
from ..errors import EngineError

__all__ = ["as_engine"]

FloatArray = NDArray[np.float64]


def as_engine(dynamics: Any) -> Engine:
    """``dynamics`` itself when it is an :class:`Engine`, else a wrapper around it."""
    return dynamics if isinstance(dynamics, Engine) else _Wrapped(dynamics)


class _Wrapped(Engine):
    def __init__(self, obj: Any) -> None:
        self._obj = obj
        self.name = str(getattr(obj, "name", None) or type(obj).__name__)  # type: ignore[misc]
        self.n_dof = int(obj.n_dof)
        names = getattr(obj, "joint_names", None)
        self.joint_names = tuple(names) if names is not None else tuple(
            f"joint{i + 1}" for i in range(self.n_dof))

    @property
    def identity(self) -> ModelIdentity:
        return ModelIdentity(name=self.name)

    def _method(self, name: str) -> Callable[..., Any]:
        fn = getattr(self._obj, name, None)
        if not callable(fn):
            raise EngineError(f"{type(self._obj).__name__} has no {name}(): the simulation "
                              "needs it")
        return fn

    def _rows(self, name: str, *arrays: ArrayLike) -> FloatArray:
        fn = self._method(name)
        first = np.asarray(arrays[0], dtype=float)
        if first.ndim <= 1:
            return np.asarray(fn(*arrays), dtype=float)
        rows = zip(*(np.asarray(a, dtype=float).reshape(-1, self.n_dof) for a in arrays),
                   strict=True)
        out = np.array([np.asarray(fn(*row), dtype=float) for row in rows])
        return out.reshape(first.shape[:-1] + out.shape[1:])

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        return self._rows("mass_matrix", q)

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        return self._rows("coriolis_matrix", q, dq)

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        return self._rows("gravity_vector", q)

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        return self._rows("forward_dynamics", q, dq, tau)

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        if callable(getattr(self._obj, "kinetic_energy", None)):
            return self._rows("kinetic_energy", q, dq)
        dq = np.asarray(dq, dtype=float)
        return 0.5 * np.einsum("...i,...ij,...j->...", dq, self.mass_matrix(q), dq)

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        return self._rows("potential_energy", q)

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        if callable(getattr(self._obj, "inverse_dynamics", None)):
            return self._rows("inverse_dynamics", q, dq, ddq)
        return super().inverse_dynamics(q, dq, ddq)
