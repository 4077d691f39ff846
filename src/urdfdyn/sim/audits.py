r"""Energy and torque audits of a :class:`~urdfdyn.sim.trajectory.Trajectory`.

Energy balance (work–energy theorem): with ``E = KE + V``, ``W`` the work of the applied torque and
``W_p`` that of joint damping/friction, an exact solution has ``E(t) − E(0) = W(t) + W_p(t)``. The
*drift* is the residual ``E(t) − E(0) − W(t) − W_p(t)`` [J]; for a torque-free, undamped run it is
plain ``E(t) − E(0)``.

Relative drift uses the scale

.. math:: E_\text{scale} = \max_t KE(t) + (\max_t V(t) - \min_t V(t)),

the energy the run moves around, which does not depend on where the potential's zero is (dividing
by E(0), as the article does, makes the figure depend on that arbitrary zero and blows up when
E(0) ≈ 0). A run that moves (almost) no energy, e.g. gravity compensation from rest, has
E_scale at the rounding level of E itself; the relative drift is then taken against
``1e-8 · max |E(t)|`` instead, so rounding reads as rounding rather than as a large fraction of
nothing (only then does the potential's zero enter, and only as that floor).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._util.tables import text_table
from .sanity import RunWarning, drift_warning, limit_warning

if TYPE_CHECKING:
    from .trajectory import Trajectory

__all__ = ["EnergyAudit", "TorqueAudit", "energy_audit", "torque_audit", "energy_scale"]


def energy_scale(kinetic: ArrayLike, potential: ArrayLike) -> float:
    """``max KE + (max V − min V)`` over the samples [J] (see the module docstring)."""
    kinetic, potential = np.asarray(kinetic, float), np.asarray(potential, float)
    return float(kinetic.max() + potential.max() - potential.min())


@dataclass(frozen=True)
class EnergyAudit:
    """Energy balance of a run.

    Attributes:
        initial: E(0) [J] (its value depends on the potential's zero: base height).
        final: E at the end [J].
        work: work done by the applied torques [J]. passive_work: by damping/friction [J] (≤ 0).
        drift: the residual E(t) − E(0) − W(t) − W_p(t) [J], shape (N,).
        max_drift: max |drift| [J]. final_drift: drift at the end [J].
        scale: E_scale [J]. max_drift_rel: max_drift / scale (scale floored at
            1e-8·max|E| for runs that move no energy).
        undriven: no torque was applied and damping/friction did no work (energy must then be
            conserved up to the integrator's error).
        warnings: the ``energy_drift`` :class:`~urdfdyn.sim.sanity.RunWarning` when an undriven
            run drifts more than 1 % of E_scale; empty otherwise.
    """

    initial: float
    final: float
    work: float
    passive_work: float
    drift: np.ndarray
    max_drift: float
    final_drift: float
    scale: float
    max_drift_rel: float
    undriven: bool = False
    warnings: tuple[RunWarning, ...] = ()

    def to_text(self) -> str:
        """One line: initial and final energy [J], work in, and the maximum drift.

        A run whose energy scale is 0 (nothing moves) gets its absolute drift only: a fraction
        of 0 means nothing.
        """
        head = (f"energy: E0 {self.initial:.6g} J, final {self.final:.6g} J, work in "
                f"{self.work:.6g} J, passive {self.passive_work:.6g} J; max drift "
                f"{self.max_drift:.3e} J")
        if self.scale == 0:
            return f"{head} (the energy scale, max KE + V range, is 0: absolute drift only)"
        return (f"{head} = {self.max_drift_rel:.3e} of E_scale {self.scale:.6g} J "
                "(max KE + V range)")


def energy_audit(traj: Trajectory) -> EnergyAudit:
    """The :class:`EnergyAudit` of ``traj`` (see the module docstring for drift and scale)."""
    ke, pe = traj.kinetic_energy, traj.potential_energy
    E = ke + pe
    drift = E - E[0] - traj.work - traj.passive_work
    scale = energy_scale(ke, pe)
    worst = float(np.max(np.abs(drift)))
    denominator = max(scale, 1e-8 * float(np.max(np.abs(E))))  # see the module docstring
    rel = worst / denominator if denominator > 0 else (0.0 if worst == 0 else float("inf"))
    undriven = not (np.any(traj.tau) or np.any(traj.passive_work))
    # judged from the samples only when every step was recorded, or enough of them were
    every = (traj.metadata or {}).get("record_every")
    samples = interval = None
    if isinstance(every, int) and not isinstance(every, bool) and every > 1:
        span = float(traj.t[-1] - traj.t[0]) if len(traj.t) > 1 else 0.0
        samples = len(traj.t)
        interval = float(np.max(np.diff(traj.t))) / span if span > 0 else 1.0
    warning = drift_warning(rel, worst, scale, undriven, samples=samples, interval=interval)
    return EnergyAudit(initial=float(E[0]), final=float(E[-1]), work=float(traj.work[-1]),
                       passive_work=float(traj.passive_work[-1]), drift=drift, max_drift=worst,
                       final_drift=float(drift[-1]), scale=scale, max_drift_rel=rel,
                       undriven=undriven, warnings=() if warning is None else (warning,))


@dataclass(frozen=True)
class TorqueAudit:
    """Torques and limits per joint: "do torques stay within motor limits?".

    Attributes:
        joint_names: (n,).
        max_commanded: max |τ| the controller asked for [N·m, or N for a prismatic joint], (n,).
        max_applied: max |τ| applied after saturation [N·m], (n,).
        limit: torque limit [N·m], (n,), inf where none.
        saturated_samples: samples in which each joint was clipped, (n,).
        position_violations, velocity_violations: recorded samples outside the limits, (n,);
            at least 1 where the run left a limit between recorded samples (every step is
            checked: metadata ``step_extremes``).
        max_position_excess, max_velocity_excess: worst excursion past the position limits
            [rad or m] and the velocity limit [rad/s or m/s] per joint, 0 where none, (n,).
        warnings: the ``position_limit`` / ``velocity_limit``
            :class:`~urdfdyn.sim.sanity.RunWarning` (which joints, how many samples, how far).
    """

    joint_names: tuple
    max_commanded: np.ndarray
    max_applied: np.ndarray
    limit: np.ndarray
    saturated_samples: np.ndarray
    position_violations: np.ndarray
    velocity_violations: np.ndarray
    joint_units: tuple = ()
    """Per joint "rad" (torque in N·m) or "m" (a prismatic joint: force in N); empty: all rad."""
    max_position_excess: np.ndarray | None = None
    max_velocity_excess: np.ndarray | None = None
    warnings: tuple[RunWarning, ...] = ()

    @property
    def within_limits(self) -> bool:
        """True when the controller never asked for more than a torque limit."""
        return bool(np.all(self.max_commanded <= self.limit))

    @property
    def failed_limits(self) -> tuple[str, ...]:
        """Which limits the run broke: a subset of ``("torque", "velocity", "position")``."""
        failed = []
        if not self.within_limits:
            failed.append("torque")
        if np.any(self.velocity_violations):
            failed.append("velocity")
        if np.any(self.position_violations):
            failed.append("position")
        return tuple(failed)

    @property
    def limits_ok(self) -> bool:
        """True when torque, velocity and position limits all held."""
        return not self.failed_limits

    def limit_report(self) -> str:
        """One line per broken limit: which joints and by how much ("" when all held)."""
        lines = []
        if not self.within_limits:
            units = ["N" if i < len(self.joint_units) and self.joint_units[i] == "m" else "N·m"
                     for i in range(len(self.joint_names))]
            over = [f"{name} asked {self.max_commanded[i]:.3g} {units[i]} (limit "
                    f"{self.limit[i]:.3g} {units[i]})" for i, name in enumerate(self.joint_names)
                    if self.max_commanded[i] > self.limit[i]]
            lines.append("torque limit exceeded: " + ", ".join(over))
        lines += [w.message for w in self.warnings]
        return "\n".join(lines)

    @property
    def saturations(self) -> int:
        """Total clipped (sample, joint) pairs."""
        return int(self.saturated_samples.sum())

    def to_text(self) -> str:
        """A table: per joint, torques asked and applied, limits and limit violations."""
        header = ("joint", "max|tau| asked", "max|tau| applied", "limit", "within", "saturated",
                  "q-limit", "dq-limit")
        rows = []
        for i, name in enumerate(self.joint_names):
            lim = self.limit[i]
            unit = "N" if i < len(self.joint_units) and self.joint_units[i] == "m" else "N·m"
            rows.append((name, f"{self.max_commanded[i]:.4g} {unit}",
                         f"{self.max_applied[i]:.4g} {unit}",
                         "none" if not np.isfinite(lim) else f"{lim:.4g} {unit}",
                         "yes" if self.max_commanded[i] <= lim else "NO",
                         str(int(self.saturated_samples[i])),
                         str(int(self.position_violations[i])),
                         str(int(self.velocity_violations[i]))))
        lines = text_table(header, rows)
        return "\n".join(lines)


def _limit_warnings(traj: Trajectory, units: tuple) -> tuple[tuple[RunWarning, ...],
                                                            np.ndarray, np.ndarray]:
    """Position and velocity warnings of ``traj``, and the worst excess per joint of each."""
    n = traj.n_dof
    unit = [units[i] if i < len(units) else "rad" for i in range(n)]
    position = traj.position_violation
    with np.errstate(invalid="ignore"):   # inf - inf where a joint has no limit
        past_q = np.nan_to_num(np.maximum(traj.lower - traj.q, traj.q - traj.upper), nan=0.0,
                               neginf=0.0)
        past_dq = np.nan_to_num(np.abs(traj.dq) - traj.velocity_limits, nan=0.0, neginf=0.0)
    velocity = traj.velocity_violation
    step_q, step_dq = _step_excess(traj)
    found = [
        limit_warning("position_limit", traj.joint_names, position, past_q,
                      [f"[{lo:.4g}, {hi:.4g}] {u}"
                       for lo, hi, u in zip(traj.lower, traj.upper, unit, strict=True)], unit,
                      step_q),
        limit_warning("velocity_limit", traj.joint_names, velocity, past_dq,
                      [f"{v:.4g} {u}/s" for v, u in zip(traj.velocity_limits, unit, strict=True)],
                      [f"{u}/s" for u in unit], step_dq)]
    worst_q = np.where(position, past_q, 0.0).max(axis=0, initial=0.0)
    worst_dq = np.where(velocity, past_dq, 0.0).max(axis=0, initial=0.0)
    if step_q is not None and step_dq is not None:
        worst_q = np.maximum(worst_q, np.where(step_q > 0, step_q, 0.0))
        worst_dq = np.maximum(worst_dq, np.where(step_dq > 0, step_dq, 0.0))
    return tuple(w for w in found if w is not None), worst_q, worst_dq


def _step_excess(traj: Trajectory) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Worst excess past the position and velocity limits over every step, (n,) each.

    From the metadata ``step_extremes`` the simulator's general loop writes (min q, max q,
    max |dq| over every step); > 0 only where a limit was exceeded by more than
    :attr:`~urdfdyn.sim.trajectory.Trajectory.LIMIT_SLACK`, 0 elsewhere. ``(None, None)`` when
    the trajectory has none (every step recorded, or not from :func:`~urdfdyn.simulate`).
    """
    ext = (traj.metadata or {}).get("step_extremes")
    n = traj.n_dof
    if not isinstance(ext, dict):
        return None, None
    try:
        q_min, q_max, dq_abs = (np.asarray(ext[k], float) for k in ("q_min", "q_max",
                                                                    "dq_abs_max"))
    except (TypeError, KeyError, ValueError):
        return None, None
    if not q_min.shape == q_max.shape == dq_abs.shape == (n,):
        return None, None
    slack = traj.LIMIT_SLACK
    with np.errstate(invalid="ignore"):
        past_q = np.nan_to_num(np.maximum(traj.lower - q_min, q_max - traj.upper), nan=0.0,
                               neginf=0.0)
        past_dq = np.nan_to_num(dq_abs - traj.velocity_limits, nan=0.0, neginf=0.0)
    return (np.where(past_q > slack, past_q, 0.0), np.where(past_dq > slack, past_dq, 0.0))


def _violations(outside: np.ndarray, step: np.ndarray | None) -> np.ndarray:
    """Recorded samples outside a limit per joint, at least 1 where a step between them was."""
    counts = outside.sum(axis=0)
    return counts if step is None else np.maximum(counts, (step > 0).astype(counts.dtype))


def torque_audit(traj: Trajectory) -> TorqueAudit:
    """The :class:`TorqueAudit` of ``traj`` (torques, and position and velocity limits)."""
    units = tuple((traj.metadata or {}).get("joint_units") or ())
    warnings, worst_q, worst_dq = _limit_warnings(traj, units)
    step_q, step_dq = _step_excess(traj)
    return TorqueAudit(joint_names=tuple(traj.joint_names),
                       max_commanded=np.abs(traj.tau_cmd).max(axis=0),
                       max_applied=np.abs(traj.tau).max(axis=0), limit=traj.torque_limits,
                       saturated_samples=traj.saturated.sum(axis=0),
                       position_violations=_violations(traj.position_violation, step_q),
                       velocity_violations=_violations(traj.velocity_violation, step_dq),
                       joint_units=units, max_position_excess=worst_q,
                       max_velocity_excess=worst_dq, warnings=warnings)
