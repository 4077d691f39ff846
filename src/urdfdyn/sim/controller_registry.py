"""The controller registry: name -> factory, with the default gains of :mod:`.gains`.

The CLI's ``--controller`` choices and help, and the demo, read :data:`CONTROLLERS`. A new
controller is one function in :mod:`urdfdyn.sim.controllers` plus one entry here. This module
imports no numerical library (``urdfdyn --help`` reads it); the factories import the controllers
when they are called.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import InvalidInput
from .gains import DEFAULT_GAINS, default_gains

__all__ = ["ControllerEntry", "CONTROLLERS", "default_gains", "make_controller"]


@dataclass(frozen=True)
class ControllerEntry:
    """One registered controller.

    Attributes:
        build: ``(engine, *, q0, target, kp, kd, ramp) -> controller or None`` (``None``: no
            controller, the simulator's zero-torque run). ``q0`` start angles [rad] (n,),
            ``target`` [rad] (n,) or ``None``, gains scalars, (n,) or ``None`` (the defaults
            below), ``ramp`` [s] the duration of a min-jerk reference.
        summary: one line for help texts.
        kp, kd: default gains (``None`` when the law has none); units are the law's.
        needs_target: whether ``target`` is required.
    """

    build: Callable[..., Any]
    summary: str
    kp: float | None = None
    kd: float | None = None
    needs_target: bool = False


def _zero(engine: Any, **_: Any) -> None:
    return None


def _gravity(engine: Any, **_: Any) -> Any:
    from .controllers import gravity_compensation
    return gravity_compensation(engine)


def _pd(engine: Any, *, target: Any, kp: Any = None, kd: Any = None, **_: Any) -> Any:
    from .controllers import pd_gravity
    return pd_gravity(engine, target, kp, kd)


def _computed_torque(engine: Any, *, q0: Any, target: Any, kp: Any = None, kd: Any = None,
                     ramp: float | None = None, **_: Any) -> Any:
    from .controllers import computed_torque, min_jerk
    if ramp is None:
        raise InvalidInput("computed-torque needs a ramp: the seconds of its min-jerk path")
    path = min_jerk(q0, target, ramp)
    return computed_torque(engine, path, path.velocity, path.acceleration, kp, kd)


CONTROLLERS: dict[str, ControllerEntry] = {
    "zero": ControllerEntry(_zero, "no torque (free motion)"),
    "gravity": ControllerEntry(_gravity, "gravity compensation, tau = g(q)"),
    "pd": ControllerEntry(_pd, "PD + gravity to a target (kp [N·m/rad], kd [N·m·s/rad])",
                          *DEFAULT_GAINS["pd"], needs_target=True),
    "computed-torque": ControllerEntry(_computed_torque, "computed torque along a min-jerk path "
                                       "to a target (kp [1/s²], kd [1/s])",
                                       *DEFAULT_GAINS["computed-torque"], needs_target=True),
}
"""Controllers by name (the CLI's ``--controller`` choices), with their default gains."""


def make_controller(name: str, engine: Any, *, q0: Any = None, target: Any = None,
                    kp: Any = None, kd: Any = None, ramp: float | None = None) -> Any:
    """Build the registered controller ``name`` (underscores or hyphens) for ``engine``.

    Args:
        name: a key of :data:`CONTROLLERS`.
        engine: the engine the law uses (g, M, C).
        q0: start angles [rad], (n,): the start of a min-jerk path (default zeros).
        target: target angles [rad], (n,), for the laws that need one.
        kp: proportional gain, scalar or (n,); ``None``: the entry's default.
        kd: derivative gain, scalar or (n,); ``None``: the entry's default.
        ramp: seconds of the min-jerk path (computed torque).

    Returns:
        The controller (``(q, dq, t) -> tau``), or ``None`` for ``zero`` (no controller).

    Raises:
        InvalidInput: unknown name (the message lists the choices), a missing target or ramp.
    """
    key = str(name).strip().lower().replace("_", "-")
    entry = CONTROLLERS.get(key)
    if entry is None:
        raise InvalidInput(f"unknown controller {name!r}; choose one of: "
                           f"{', '.join(CONTROLLERS)}")
    if entry.needs_target and target is None:
        raise InvalidInput(f"controller {key} needs a target (one angle per joint)")
    if q0 is None:
        q0 = [0.0] * int(engine.n_dof)
    return entry.build(engine, q0=q0, target=target, kp=kp, kd=kd, ramp=ramp)
