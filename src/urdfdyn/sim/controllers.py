"""Controllers: callables ``(q, dq, t) -> tau`` built on any engine of the Dynamics protocol.

Shapes: ``q`` [rad], ``dq`` [rad/s] of shape (n,), ``t`` [s]; the returned ``tau`` [N·m] has shape
(n,). Gains are scalars or (n,) arrays: ``kp`` [N·m/rad], ``kd`` [N·m·s/rad]. Each controller has
a ``description`` (stored in trajectory metadata). Any plain callable works as a controller too.

================================  ===========================================================
``zero_torque(dyn)``               τ = 0
``gravity_compensation(dyn)``      τ = g(q)
``pd_gravity(dyn, target, kp, kd)``  τ = g(q) + kp (q* − q) − kd dq  (the article's PD + gravity)
``computed_torque(dyn, q_d, ...)``   τ = M(q) (q̈_d + kp e + kd ė) + C(q, dq) dq + g(q),
                                     e = q_d(t) − q, ė = dq_d(t) − dq
================================  ===========================================================

:data:`~urdfdyn.sim.controller_registry.CONTROLLERS` is the registry the CLI (``--controller``) and
the demo build from; the default gains are written once, in :mod:`urdfdyn.sim.gains`. A new
controller is one function here plus one registry entry there.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._util.validate import joint_vector
from ..engines.base import Engine
from ..engines.user import wrap_engine
from ..errors import InvalidInput
from .gains import default_gains

__all__ = ["Controller", "zero_torque", "gravity_compensation", "pd_gravity", "computed_torque",
           "min_jerk"]

FloatArray = NDArray[np.float64]


class Controller:
    """A named controller: ``controller(q, dq, t) -> tau`` with a ``description``.

    Args:
        fn: the law, ``(q, dq, t) -> tau``.
        description: one line for metadata and reports.
        loop: the same law for the simulator's loops, or ``None``: called only with float64
            arrays ``q``, ``dq`` of shape (n,) and a float ``t``, it returns a new float64 array
            of shape (n,) equal to ``fn``'s, so its output needs no check at every step
            (urdfdyn's own laws give one; see :meth:`loop_law`).
        recipe: ``(factory, args)`` that builds this controller again, or ``None``. A
            controller with a recipe is pickled as it (another process, e.g. a dask worker,
            rebuilds it with its own engine and fast paths, which hold library functions that
            do not pickle); without one it is pickled by value.
    """

    def __init__(self, fn: Callable[[FloatArray, FloatArray, float], ArrayLike],
                 description: str, *,
                 loop: Callable[[FloatArray, FloatArray, float], FloatArray] | None = None,
                 recipe: tuple[Callable[..., Controller], tuple[Any, ...]] | None = None
                 ) -> None:
        self._fn = fn
        self._loop = loop
        self._recipe = recipe
        self.description = description

    def __reduce__(self) -> Any:
        """Pickled as its recipe when it has one (see ``recipe``), else by value."""
        if self._recipe is not None and type(self) is Controller:
            return self._recipe
        return super().__reduce__()

    def __call__(self, q: FloatArray, dq: FloatArray, t: float) -> ArrayLike:
        """The torque [N·m] at state ``q`` [rad], ``dq`` [rad/s], time ``t`` [s]; shape (n,)."""
        return self._fn(q, dq, t)

    def loop_law(self) -> Callable[[FloatArray, FloatArray, float], FloatArray] | None:
        """The law the simulator may call without checking its output, or ``None``.

        ``None`` when the controller was built without one, and for a subclass that overrides
        ``__call__`` (its own law is then what runs, checked at every step).
        """
        if type(self).__call__ is not Controller.__call__:
            return None
        return self._loop

    def __repr__(self) -> str:
        return f"Controller({self.description!r})"


def _single_state(dynamics: Engine, name: str) -> Callable[..., FloatArray] | None:
    """The engine's single-state function ``name`` (``gravity``, ``inverse_dynamics``) or None.

    Only for urdfdyn's own engine classes: a user's subclass may override the protocol method
    the single-state function would bypass.
    """
    if not type(dynamics).__module__.startswith("urdfdyn."):
        return None
    fn: Callable[..., FloatArray] | None = getattr(dynamics.single_state(), name, None)
    return fn


def _is_state(x: Any, n: int) -> bool:
    """Whether ``x`` is what single-state functions take: a float64 array of shape (n,)."""
    return type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (n,)


def _engine(dynamics: Any) -> Engine:
    """``dynamics`` as an :class:`~urdfdyn.engines.base.Engine`.

    A user's duck-typed engine is wrapped once, here, as everywhere else.
    """
    return dynamics if isinstance(dynamics, Engine) else wrap_engine(dynamics, None)


def _gain(value: ArrayLike, n: int, what: str) -> FloatArray:
    return joint_vector(value, n, what, nonnegative=True)


def _target(value: ArrayLike, n: int, what: str) -> FloatArray:
    return joint_vector(value, n, what, scalar=False)


def _fmt(x: np.ndarray) -> str:
    return f"{x[0]:g}" if np.all(x == x[0]) else "[" + ", ".join(f"{v:g}" for v in x) + "]"


def zero_torque(dynamics: Any) -> Controller:
    """τ = 0 (free motion). ``dynamics`` may also be the number of joints."""
    n = int(dynamics) if isinstance(dynamics, (int, np.integer)) else _engine(dynamics).n_dof
    zero = np.zeros(n)

    def control(q: Any, dq: Any, t: float) -> FloatArray:
        return zero.copy()

    return Controller(control, "zero torque", loop=control, recipe=(zero_torque, (dynamics,)))


def _gravity_of(dynamics: Engine) -> tuple[Callable[[Any], FloatArray],
                                             Callable[[FloatArray], FloatArray] | None]:
    """``(g, fast)``: g(q) for any input, and the engine's single-state g for (n,) floats."""
    n, fast = dynamics.n_dof, _single_state(dynamics, "gravity")

    def gravity(q: Any) -> FloatArray:
        if fast is not None and _is_state(q, n):
            return fast(q)
        return np.asarray(dynamics.gravity_vector(q), float)

    return gravity, fast


def gravity_compensation(dynamics: Any) -> Controller:
    """τ = g(q) from ``dynamics.gravity_vector``: the arm floats where it is (drifts with dq0)."""
    gravity, fast = _gravity_of(_engine(dynamics))

    def control(q: Any, dq: Any, t: float) -> FloatArray:
        return gravity(q)

    loop = None if fast is None else (lambda q, dq, t: fast(q))
    return Controller(control, "gravity compensation, tau = g(q)", loop=loop,
                      recipe=(gravity_compensation, (dynamics,)))


def pd_gravity(dynamics: Any, target: ArrayLike, kp: ArrayLike | None = None,
               kd: ArrayLike | None = None) -> Controller:
    """PD + gravity: τ = g(q) + kp (target − q) − kd dq.

    Args:
        dynamics: engine used for g(q).
        target: joint angles to hold [rad], shape (n,).
        kp: [N·m/rad], scalar or (n,); ``None``: the registry's default (``CONTROLLERS["pd"]``,
            the article's 50).
        kd: [N·m·s/rad], scalar or (n,); ``None``: the registry's default (the article's 10).
    """
    dynamics = _engine(dynamics)
    n = dynamics.n_dof
    target = _target(target, n, "target")
    kp, kd = default_gains("pd", kp, kd)
    kp, kd = _gain(kp, n, "kp"), _gain(kd, n, "kd")

    gravity, fast = _gravity_of(dynamics)

    def control(q: FloatArray, dq: FloatArray, t: float) -> FloatArray:
        return gravity(q) + kp * (target - q) - kd * dq

    loop = None
    if fast is not None:
        def loop(q: FloatArray, dq: FloatArray, t: float) -> FloatArray:
            return fast(q) + kp * (target - q) - kd * dq

    return Controller(control, f"PD + gravity, target {_fmt(target)} rad, kp {_fmt(kp)}, "
                               f"kd {_fmt(kd)}", loop=loop,
                      recipe=(pd_gravity, (dynamics, target, kp, kd)))


def _signal(value: Any, n: int, what: str) -> Callable[[float], FloatArray]:
    if value is None:
        zero = np.zeros(n)
        return lambda t: zero
    if callable(value):
        return lambda t: np.asarray(value(t), float)
    const = _target(value, n, what)
    return lambda t: const


def computed_torque(dynamics: Any, q_d: Any, dq_d: Any = None, ddq_d: Any = None,
                    kp: ArrayLike | None = None, kd: ArrayLike | None = None) -> Controller:
    r"""Computed torque (inverse dynamics) tracking a reference trajectory.

    :math:`\tau = M(q)(\ddot q_d + k_p e + k_d \dot e) + C(q,\dot q)\dot q + g(q)`, with
    ``e = q_d(t) − q``, evaluated as ``dynamics.inverse_dynamics(q, dq, ddq_ref)``.

    Args:
        dynamics: engine used for the inverse dynamics.
        q_d: reference angles [rad]: a callable of t returning (n,), or constant (n,) angles;
            ``None`` is not allowed. See :func:`min_jerk` for a smooth reference.
        dq_d: reference velocities [rad/s], callable of t or constant (n,); ``None`` means zero.
        ddq_d: reference accelerations [rad/s²], callable of t or constant (n,); ``None`` means
            zero.
        kp: [1/s²], scalar or (n,) (gain of the linearised error dynamics); ``None``: the
            registry's default (``CONTROLLERS["computed-torque"]``, 100).
        kd: [1/s], scalar or (n,); ``None``: the registry's default (20).
    """
    dynamics = _engine(dynamics)
    n = dynamics.n_dof
    if q_d is None:
        raise InvalidInput("computed_torque needs a reference q_d (a callable of t or angles)")
    qd, dqd, ddqd = _signal(q_d, n, "q_d"), _signal(dq_d, n, "dq_d"), _signal(ddq_d, n, "ddq_d")
    kp, kd = default_gains("computed-torque", kp, kd)
    kp, kd = _gain(kp, n, "kp"), _gain(kd, n, "kd")

    fast = _single_state(dynamics, "inverse_dynamics")
    inverse = dynamics.inverse_dynamics

    def control(q: FloatArray, dq: FloatArray, t: float) -> FloatArray:
        ref = ddqd(t) + kp * (qd(t) - q) + kd * (dqd(t) - dq)
        if fast is not None and _is_state(q, n) and _is_state(dq, n) and _is_state(ref, n):
            return fast(q, dq, ref)
        return np.asarray(inverse(q, dq, ref), float)

    loop = None
    if fast is not None:
        def loop(q: FloatArray, dq: FloatArray, t: float) -> FloatArray:
            ref = ddqd(t) + kp * (qd(t) - q) + kd * (dqd(t) - dq)
            if ref.shape == (n,):   # a reference of another length: the checked method says so
                return fast(q, dq, ref)
            return np.asarray(inverse(q, dq, ref), float)

    name = getattr(q_d, "description", "given reference" if callable(q_d) else
                   f"target {_fmt(_target(q_d, n, 'q_d'))} rad")
    return Controller(control, f"computed torque, {name}, kp {_fmt(kp)}, kd {_fmt(kd)}",
                      loop=loop, recipe=(computed_torque, (dynamics, q_d, dq_d, ddq_d, kp, kd)))


class min_jerk:  # noqa: N801 - used like a function
    """Minimum-jerk reference from ``start`` to ``goal`` [rad] over ``duration`` [s], then hold.

    ``s(τ) = 10τ³ − 15τ⁴ + 6τ⁵``, τ = t / duration. Calling it gives q_d(t); ``.velocity(t)`` and
    ``.acceleration(t)`` give dq_d, ddq_d; each returns shape (n,). ``goal − start`` is taken
    once, when it is built.
    """

    def __init__(self, start: ArrayLike, goal: ArrayLike, duration: float) -> None:
        self.start = np.asarray(start, float)
        self.goal = np.asarray(goal, float)
        if self.start.shape != self.goal.shape or self.start.ndim != 1:
            raise InvalidInput(f"start and goal must be (n,) arrays of one shape, got "
                               f"{self.start.shape} and {self.goal.shape}")
        if not float(duration) > 0:
            raise InvalidInput(f"min_jerk duration must be > 0, got {duration}")
        self.duration = float(duration)
        self._delta = self.goal - self.start
        self.description = f"min-jerk to {_fmt(self.goal)} rad in {self.duration:g} s"

    def _tau(self, t: float) -> float:
        return min(max(float(t) / self.duration, 0.0), 1.0)

    def __call__(self, t: float) -> FloatArray:
        """The reference angles q_d(t) [rad], shape (n,)."""
        x = self._tau(t)
        return self.start + self._delta * (10 * x**3 - 15 * x**4 + 6 * x**5)

    def velocity(self, t: float) -> FloatArray:
        """The reference velocities dq_d(t) [rad/s], shape (n,)."""
        x = self._tau(t)
        return self._delta * (30 * x**2 - 60 * x**3 + 30 * x**4) / self.duration

    def acceleration(self, t: float) -> FloatArray:
        """The reference accelerations ddq_d(t) [rad/s²], shape (n,)."""
        x = self._tau(t)
        return self._delta * (60 * x - 180 * x**2 + 120 * x**3) / self.duration**2
