"""Several controllers from one start: :func:`compare_controllers` (the article's comparison).

For each controller, one :func:`~urdfdyn.sim.simulator.simulate` run, summarised in a table: max |τ|
per joint against its limit, final and RMS tracking error, energy-balance drift and saturations.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._util.tables import text_table
from ..errors import InvalidInput
from .simulator import simulate

__all__ = ["compare_controllers", "Comparison", "ComparisonRow"]


@dataclass(frozen=True)
class ComparisonRow:
    """One controller's summary.

    Attributes:
        name: the controller's key.
        max_tau: max |commanded τ| per joint [N·m], (n,). limit: torque limits [N·m], (n,).
        final_error: |q_d(T) − q(T)| (Euclidean over joints) [rad]; nan without a target.
        rms_error: RMS over samples of |q_d(t) − q(t)| [rad]; nan without a target.
        max_drift: max |energy-balance residual| [J]; drift_rel: relative to E_scale.
        saturations: clipped (sample, joint) pairs.
        velocity_violations, position_violations: recorded (sample, joint) pairs above a
            velocity limit / outside position limits.
    """

    name: str
    max_tau: np.ndarray
    limit: np.ndarray
    final_error: float
    rms_error: float
    max_drift: float
    drift_rel: float
    saturations: int
    velocity_violations: int = 0
    position_violations: int = 0

    @property
    def within_limits(self) -> bool:
        """Whether every joint's max |τ| stayed within its torque limit."""
        return bool(np.all(self.max_tau <= self.limit))

    @property
    def failed_limits(self) -> tuple[str, ...]:
        """The limits broken: a subset of ``("torque", "velocity", "position")``."""
        return tuple(name for name, broken in (("torque", not self.within_limits),
                                               ("velocity", self.velocity_violations > 0),
                                               ("position", self.position_violations > 0))
                     if broken)

    @property
    def limits_ok(self) -> bool:
        """Whether torque, velocity and position limits all held (the "limits ok" column)."""
        return not self.failed_limits


@dataclass
class Comparison:
    """The result of :func:`compare_controllers`: ``rows`` and the ``trajectories`` by name."""

    rows: list
    trajectories: dict = field(default_factory=dict)
    target_description: str = ""

    def row(self, name: str) -> ComparisonRow:
        """The row of controller ``name``.

        Raises:
            KeyError: no controller of that name.
        """
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(name)

    def to_text(self) -> str:
        """A table: one row per controller (torques, limits, errors, drift, saturations).

        "limits ok" covers torque, velocity and position limits; a "NO" names the broken ones.
        """
        header = ("controller", "max|tau| per joint [N·m]", "limits ok", "final err [rad]",
                  "RMS err [rad]", "energy drift", "saturations")
        rows = [(r.name, ", ".join(f"{x:.3g}" for x in r.max_tau),
                 "yes" if r.limits_ok else "NO: " + ", ".join(r.failed_limits),
                 f"{r.final_error:.3g}",
                 f"{r.rms_error:.3g}", f"{r.max_drift:.2e} J ({r.drift_rel:.1e})",
                 str(r.saturations)) for r in self.rows]
        lines = text_table(header, rows)
        return "\n".join(lines)


def compare_controllers(dynamics: Any, q0: ArrayLike, dq0: ArrayLike | None,
                        controllers: dict[str, Any], duration: float = 3.0, dt: float = 1e-3,
                        target: Any = None, **simulate_kwargs: Any) -> Comparison:
    """Run each controller from ``(q0, dq0)`` and tabulate the results.

    Args:
        dynamics: the engine simulated.
        q0: start angles [rad], (n,).
        dq0: start velocities [rad/s], (n,).
        controllers: ``{name: controller}``; a controller is ``(q, dq, t) -> tau`` or ``None``.
        duration: simulated time [s].
        dt: step [s].
        target: the reference for the tracking error: (n,) angles [rad] or a callable q_d(t);
            ``None`` leaves the errors as nan.
        **simulate_kwargs: passed to :func:`~urdfdyn.sim.simulator.simulate` (integrator,
            torque_limits, damping, record_every...).
    """
    if not controllers:
        raise InvalidInput("compare_controllers needs at least one controller")
    n = dynamics.n_dof
    if target is None:
        ref = None
    elif callable(target):
        ref = target
    else:
        goal = np.asarray(target, float)
        if goal.shape != (n,):
            raise InvalidInput(f"target must have {n} entries, got shape {goal.shape}")
        ref = lambda t: goal  # noqa: E731
    rows, trajs = [], {}
    for name, ctrl in controllers.items():
        traj = simulate(dynamics, q0, dq0, duration, dt, controller=ctrl, **simulate_kwargs)
        audit = traj.energy_audit()
        if ref is None:
            final = rms = float("nan")
        else:
            qd = np.array([np.asarray(ref(t), float) for t in traj.t])
            err = np.linalg.norm(qd - traj.q, axis=1)
            final, rms = float(err[-1]), float(np.sqrt(np.mean(err ** 2)))
        rows.append(ComparisonRow(name=name, max_tau=np.abs(traj.tau_cmd).max(axis=0),
                                  limit=traj.torque_limits, final_error=final, rms_error=rms,
                                  max_drift=audit.max_drift, drift_rel=audit.max_drift_rel,
                                  saturations=int(traj.saturated.sum()),
                                  velocity_violations=int(traj.velocity_violation.sum()),
                                  position_violations=int(traj.position_violation.sum())))
        trajs[name] = traj
    desc = "" if target is None else str(getattr(target, "description", target))
    return Comparison(rows=rows, trajectories=trajs, target_description=desc)
