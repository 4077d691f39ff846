"""Controllers for batched runs: ``(Q, dQ, t) -> tau`` over (B, n) arrays, per-run parameters.

:func:`~urdfdyn.sim.batch_simulator.simulate_batch` calls its controller once per step with the
states of every run, Q and dQ of shape (B, n), and takes (B, n) torques back. The laws here are
those of :mod:`urdfdyn.sim.controllers` with the same formulas, evaluated with the engine's
batched calls (one ``gravity_vector`` or ``inverse_dynamics`` per step for all runs); targets and
gains may be shared ((n,) or a number) or per run ((B, n)). :func:`per_run` runs a law written for
one state once per run (slower: B calls per step).

================================  ===========================================================
``pd_gravity(dyn, target, ...)``   τ = g(q) + kp (q* − q) − kd dq, q*, kp, kd shared or per run
``computed_torque(dyn, q0, ...)``  computed torque along each run's min-jerk path q0 → target
``gravity_compensation(dyn)``      τ = g(q)
``per_run(law)``                   any ``(q, dq, t) -> tau`` of one state, called per run
================================  ===========================================================
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..engines.base import Engine
from ..engines.user import wrap_engine
from ..errors import InvalidInput
from .controllers import Controller
from .gains import default_gains

__all__ = ["per_run", "pd_gravity", "computed_torque", "gravity_compensation",
           "make_batch_controller"]

FloatArray = NDArray[np.float64]


def _engine(dynamics: Any) -> Engine:
    """``dynamics`` as an Engine (a user's duck-typed engine wrapped once)."""
    return dynamics if isinstance(dynamics, Engine) else wrap_engine(dynamics, None)


def _fmt(x: FloatArray) -> str:
    return f"{x[0]:g}" if np.all(x == x[0]) else "[" + ", ".join(f"{v:g}" for v in x) + "]"


def _param(value: Any, n: int, runs: int | None, what: str, *, nonnegative: bool) -> FloatArray:
    """A number, (n,) or (B, n) parameter as a float array that broadcasts against (B, n)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be numbers, got {value!r}") from None
    shapes = [(), (n,)] + ([(runs, n)] if runs is not None else [])
    if arr.shape not in shapes and not (runs is None and arr.ndim == 2 and arr.shape[1] == n):
        raise InvalidInput(f"{what} must be a number, {n} numbers (shared) or shape (B, {n}) "
                           f"(one row per run), got shape {arr.shape}")
    if not np.isfinite(arr).all() or (nonnegative and (arr < 0).any()):
        raise InvalidInput(f"{what} must be finite{' and >= 0' if nonnegative else ''}")
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    return arr


def per_run(law: Callable[[FloatArray, FloatArray, float], Any]) -> Controller:
    """A law of one state, ``(q (n,), dq (n,), t) -> tau (n,)``, called once per run."""
    def control(Q: FloatArray, V: FloatArray, t: float) -> FloatArray:
        return np.array([np.asarray(law(q, v, t), dtype=float) for q, v in zip(Q, V,
                                                                                strict=True)])
    name = getattr(law, "description", None) or getattr(law, "__name__", None) or repr(law)
    return Controller(control, f"{name} (per run)")


def gravity_compensation(dynamics: Any) -> Controller:
    """τ = g(q) for every run (one batched ``gravity_vector`` per step)."""
    engine = _engine(dynamics)
    return Controller(lambda Q, V, t: np.asarray(engine.gravity_vector(Q), float),
                      "gravity compensation, tau = g(q)")


def pd_gravity(dynamics: Any, target: ArrayLike, kp: ArrayLike | None = None,
               kd: ArrayLike | None = None, *, runs: int | None = None) -> Controller:
    """PD + gravity for a batch: τ = g(q) + kp (target − q) − kd dq.

    Args:
        dynamics: the engine giving g(q).
        target: angles to hold [rad], (n,) shared or (B, n) per run.
        kp: [N·m/rad], a number, (n,) or (B, n); ``None``: the default (50).
        kd: [N·m·s/rad], likewise; ``None``: the default (10).
        runs: B, when known, to check per-run rows (default: any B).
    """
    engine = _engine(dynamics)
    n = engine.n_dof
    kp, kd = default_gains("pd", kp, kd)
    tgt = _param(target, n, runs, "target", nonnegative=False)
    kp_, kd_ = (_param(x, n, runs, w, nonnegative=True) for x, w in ((kp, "kp"), (kd, "kd")))

    def control(Q: FloatArray, V: FloatArray, t: float) -> FloatArray:
        return np.asarray(engine.gravity_vector(Q), float) + kp_ * (tgt - Q) - kd_ * V

    def label(x: FloatArray) -> str:
        return _fmt(x) if x.ndim == 1 else "per run"

    return Controller(control, f"PD + gravity, target {label(tgt)} rad, kp {label(kp_)}, "
                               f"kd {label(kd_)}")


def computed_torque(dynamics: Any, q0: ArrayLike, target: ArrayLike, ramp: float,
                    kp: ArrayLike | None = None, kd: ArrayLike | None = None) -> Controller:
    """Computed torque along each run's min-jerk path from its ``q0`` to ``target`` in ``ramp`` s.

    The law and the path are those of :func:`urdfdyn.sim.controllers.computed_torque` with
    :class:`~urdfdyn.sim.controllers.min_jerk` (start = the run's q0), per run.

    Args:
        dynamics: the engine (its batched ``inverse_dynamics``).
        q0: the runs' start angles [rad], (B, n).
        target: the paths' end [rad], (n,) or (B, n).
        ramp: seconds of the path, > 0.
        kp: [1/s²], a number, (n,) or (B, n); ``None``: the default (100).
        kd: [1/s], likewise; ``None``: the default (20).
    """
    engine = _engine(dynamics)
    n = engine.n_dof
    start = np.array(q0, dtype=float)
    if start.ndim != 2 or start.shape[1] != n:
        raise InvalidInput(f"q0 must have shape (B, {n}), got {start.shape}")
    runs = len(start)
    goal = _param(target, n, runs, "target", nonnegative=False)
    kp, kd = default_gains("computed-torque", kp, kd)
    kp_, kd_ = (_param(x, n, runs, w, nonnegative=True) for x, w in ((kp, "kp"), (kd, "kd")))
    if not float(ramp) > 0:
        raise InvalidInput(f"the min-jerk ramp must be > 0 s, got {ramp}")
    T = float(ramp)
    span = goal - start

    def control(Q: FloatArray, V: FloatArray, t: float) -> FloatArray:
        x = min(max(float(t) / T, 0.0), 1.0)
        qd = start + span * (10 * x**3 - 15 * x**4 + 6 * x**5)
        dqd = span * (30 * x**2 - 60 * x**3 + 30 * x**4) / T
        ddqd = span * (60 * x - 180 * x**2 + 120 * x**3) / T**2
        ref = ddqd + kp_ * (qd - Q) + kd_ * (dqd - V)
        return np.asarray(engine.inverse_dynamics(Q, V, ref), float)

    goal_text = _fmt(goal) if goal.ndim == 1 else "per run"
    return Controller(control, f"computed torque, min-jerk to {goal_text} rad in {T:g} s, "
                               f"kp {_fmt(kp_) if kp_.ndim == 1 else 'per run'}, "
                               f"kd {_fmt(kd_) if kd_.ndim == 1 else 'per run'}")


def make_batch_controller(name: str, engine: Any, *, q0: ArrayLike, target: Any = None,
                          kp: Any = None, kd: Any = None,
                          ramp: float | None = None) -> Controller | None:
    """The registered controller ``name`` for a batch starting at ``q0`` (B, n); None for zero.

    ``name`` is a key of :data:`~urdfdyn.sim.controller_registry.CONTROLLERS`; ``target``,
    ``kp``, ``kd`` shared or per run, ``ramp`` [s] the computed-torque path's duration.

    Raises:
        InvalidInput: unknown name (the choices listed), a missing target or ramp.
    """
    from .controller_registry import CONTROLLERS

    key = str(name).strip().lower().replace("_", "-")
    if key not in CONTROLLERS:
        raise InvalidInput(f"unknown controller {name!r}; choose one of: "
                           f"{', '.join(CONTROLLERS)}")
    if CONTROLLERS[key].needs_target and target is None:
        raise InvalidInput(f"controller {key} needs a target (one angle per joint)")
    if key == "zero":
        return None
    if key == "gravity":
        return gravity_compensation(engine)
    if key == "pd":
        return pd_gravity(engine, target, kp, kd, runs=len(np.asarray(q0)))
    if key == "computed-torque":
        if ramp is None:
            raise InvalidInput("computed-torque needs a ramp: the seconds of its min-jerk path")
        return computed_torque(engine, q0, target, ramp, kp, kd)
    raise InvalidInput(f"controller {key} has no batched form; wrap its law with per_run")
