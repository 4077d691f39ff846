"""Sanity warnings on a run: :class:`RunWarning` (data), built from a run's audits.

A run can finish (exit 0, a trajectory) and still be untrustworthy. These warnings say so:

* ``energy_drift``: an *undriven* run (no torque applied, no damping or friction work: energy
  must be conserved up to the integrator's error) whose energy drifts by more than
  :data:`DRIFT_WARNING` (1 %) of E_scale (see :mod:`urdfdyn.sim.audits`): the step is too large
  for this integrator, or the engine is wrong.
* ``momentum_drift``: a floating-base run whose linear momentum (less m·g·t) or angular momentum
  about its centre of mass drifts by more than :data:`DRIFT_WARNING` (1 %) of its scale (see
  :mod:`urdfdyn.sim.momentum`): nothing outside acts on a robot without contacts but gravity.
* ``step_too_large``: the step ``dt`` is larger than the duration asked for (the run is then one
  step of ``dt``, not the duration).
* ``position_limit`` / ``velocity_limit``: a joint outside its position limits or above its
  velocity limit at any step of the run: which joints, how many recorded samples, and by how
  much at worst. Every step is seen, whatever ``record_every`` is: the simulator's general loop
  tracks per joint the extremes of q and |dq| over every step (metadata ``step_extremes``);
  the fast paths record every step.
* ``drift_not_judged``: an undriven run recorded with ``record_every > 1`` and fewer than
  :data:`MIN_DRIFT_SAMPLES` samples, or a record interval longer than
  1/:data:`MIN_DRIFT_SAMPLES` of the run (a run recording every step is always judged): too few
  samples to judge the energy drift (E_scale and the drift are taken over the samples), so it
  is neither warned about nor passed.

Warnings are data (the CLI prints them; tests and the demo read them): :func:`run_warnings` on a
trajectory, or the ``warnings`` of :class:`~urdfdyn.sim.audits.EnergyAudit` and
:class:`~urdfdyn.sim.audits.TorqueAudit`. This module imports nothing of urdfdyn at run time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from .trajectory import Trajectory

__all__ = ["RunWarning", "DRIFT_WARNING", "MIN_DRIFT_SAMPLES", "run_warnings", "drift_warning",
           "limit_warning", "step_warning", "momentum_warning"]

DRIFT_WARNING = 0.01
"""Largest energy drift of an undriven run, relative to E_scale, that is not warned about."""
MIN_DRIFT_SAMPLES = 20
"""Fewest recorded samples (and largest record interval, as 1/this of the run) with which the
energy drift is judged."""


@dataclass(frozen=True)
class RunWarning:
    """One sanity warning on a run.

    Attributes:
        kind: ``"energy_drift"``, ``"momentum_drift"``, ``"drift_not_judged"``,
            ``"step_too_large"``,
            ``"position_limit"`` or ``"velocity_limit"``.
        message: one line saying what, where and by how much (also ``str(warning)``).
        joints: the joints concerned (limit warnings), in joint order; empty otherwise.
        samples: per joint in ``joints``, the recorded samples outside the limit.
        excess: per joint in ``joints``, the worst excursion past the limit [rad or m for
            positions, rad/s or m/s for velocities]; for ``energy_drift`` the relative drift,
            for ``momentum_drift`` the relative linear and angular drifts.
    """

    kind: str
    message: str
    joints: tuple[str, ...] = ()
    samples: tuple[int, ...] = ()
    excess: tuple[float, ...] = ()

    def __str__(self) -> str:
        return self.message


def drift_warning(max_drift_rel: float, max_drift: float, scale: float,
                  undriven: bool, samples: int | None = None,
                  interval: float | None = None) -> RunWarning | None:
    """The ``energy_drift`` warning of an undriven run drifting more than 1 % of E_scale.

    Args:
        max_drift_rel: max |E(t) − E(0)| / E_scale.
        max_drift: max |E(t) − E(0)| [J].
        scale: E_scale [J].
        undriven: no torque applied and no damping/friction work during the run.
        samples: recorded samples of a run that skipped steps (``None``: every step was
            recorded, or not known: judged).
        interval: the largest time between recorded samples relative to the run's duration
            (``None``: not known).

    Returns:
        The warning, a ``drift_not_judged`` warning when fewer than
        :data:`MIN_DRIFT_SAMPLES` samples were recorded or ``interval`` exceeds
        1/:data:`MIN_DRIFT_SAMPLES`, or ``None`` (a driven run, or drift within 1 %).
    """
    if not undriven:
        return None
    few = samples is not None and samples < MIN_DRIFT_SAMPLES
    if few or (interval is not None and interval > (1 + 1e-9) / MIN_DRIFT_SAMPLES):
        return RunWarning(
            "drift_not_judged",
            f"energy drift not judged: only {samples} samples recorded (at least "
            f"{MIN_DRIFT_SAMPLES}, at most 1/{MIN_DRIFT_SAMPLES} of the run apart, are needed); "
            "use a smaller --record-every (record_every)")
    if np.isnan(max_drift_rel):
        return RunWarning("energy_drift", "energy drift is NaN on an undriven run (no torque, "
                          "no damping): the energies are not finite", excess=(max_drift_rel,))
    if max_drift_rel <= DRIFT_WARNING:
        return None
    return RunWarning(
        "energy_drift",
        f"energy drift {100 * max_drift_rel:.3g}% of E_scale ({max_drift:.3g} J of "
        f"{scale:.3g} J) on an undriven run (no torque, no damping), more than "
        f"{100 * DRIFT_WARNING:g}%: energy should be conserved; use a smaller dt or another "
        "integrator (rk4, implicit-midpoint), or check the engine",
        excess=(float(max_drift_rel),))


def momentum_warning(linear_rel: float, angular_rel: float, linear: float, angular: float,
                     gravity: float | None) -> RunWarning | None:
    """The ``momentum_drift`` warning of a floating-base run drifting more than 1 % of a scale.

    Args:
        linear_rel: max drift of the linear momentum over its scale.
        angular_rel: max drift of the angular momentum over its scale.
        linear: the max drift of the linear momentum [kg·m/s].
        angular: the max drift of the angular momentum [kg·m²/s].
        gravity: the run's gravity [m/s²]; ``None``: the linear balance is not judged.
    """
    lin_bad = gravity is not None and not linear_rel <= DRIFT_WARNING   # also NaN
    ang_bad = not angular_rel <= DRIFT_WARNING
    if not (lin_bad or ang_bad):
        return None
    parts = []
    if lin_bad:
        parts.append(f"linear momentum {100 * linear_rel:.3g}% ({linear:.3g} kg·m/s)")
    if ang_bad:
        parts.append(f"angular momentum {100 * angular_rel:.3g}% ({angular:.3g} kg·m²/s)")
    return RunWarning(
        "momentum_drift",
        f"{' and '.join(parts)} of its scale drifted on a floating-base run, more than "
        f"{100 * DRIFT_WARNING:g}%: without contacts only gravity acts from outside, so momentum "
        "should be conserved; use a smaller dt or another integrator (rk4), or check the engine",
        excess=(float(linear_rel), float(angular_rel)))


def limit_warning(kind: str, joint_names: Sequence[str], outside: NDArray[np.bool_],
                  excess: NDArray[np.float64], bounds: Sequence[str],
                  units: Sequence[str],
                  step_excess: NDArray[np.float64] | None = None) -> RunWarning | None:
    """A ``position_limit`` or ``velocity_limit`` warning from per-sample and per-step violations.

    Args:
        kind: ``"position_limit"`` or ``"velocity_limit"``.
        joint_names: (n,) names.
        outside: True where a sample is outside the limit, (N, n).
        excess: how far past the limit each sample is (≤ 0 inside) [rad, m, rad/s or m/s],
            (N, n).
        bounds: per joint, the limit as text with its unit (``"[-1, 1] rad"``, ``"10 rad/s"``).
        units: per joint, the unit of ``excess`` (``"rad"``, ``"m"``, ``"rad/s"``, ``"m/s"``).
        step_excess: per joint, the worst excess over *every step* of the run (from the
            trajectory's ``step_extremes`` metadata), NaN or ≤ 0 where none, (n,); ``None``
            when the run recorded every step (the samples are then every step).

    Returns:
        The warning, or ``None`` when no sample and no step is outside.
    """
    counts = outside.sum(axis=0)
    n = len(joint_names)
    stepped = (np.zeros(n, bool) if step_excess is None
               else np.nan_to_num(np.asarray(step_excess, float), nan=0.0) > 0)
    hit = [i for i in range(n) if counts[i] > 0 or stepped[i]]
    if not hit:
        return None
    worst = [max(float(np.max(np.where(outside[:, i], excess[:, i], 0.0))),
                 float(step_excess[i]) if stepped[i] and step_excess is not None else 0.0)
             for i in hit]
    parts = [f"{joint_names[i]} ("
             + (f"{int(counts[i])} samples" if counts[i] else "between recorded samples")
             + f", up to {w:.3g} {units[i]} past {bounds[i]})"
             for i, w in zip(hit, worst, strict=True)]
    what = "velocity" if kind == "velocity_limit" else "position"
    total = int(outside.any(axis=1).sum())
    where = (f"in {total} of {len(outside)} samples" if step_excess is None else
             f"during the run (checked at every step; {total} of {len(outside)} recorded "
             "samples outside)")
    return RunWarning(kind, f"{what} limit exceeded {where}: " + "; ".join(parts),
                      joints=tuple(joint_names[i] for i in hit),
                      samples=tuple(int(counts[i]) for i in hit), excess=tuple(worst))


def step_warning(dt: float, duration: Any) -> RunWarning | None:
    """The ``step_too_large`` warning when ``dt`` [s] exceeds the ``duration`` [s] asked for."""
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        return None
    if not dt > duration:
        return None
    return RunWarning("step_too_large",
                      f"the step dt = {dt:g} s is larger than the duration {duration:g} s: the "
                      f"run is a single step of {dt:g} s; use dt < duration")


def run_warnings(traj: Trajectory, duration: float | None = None) -> list[RunWarning]:
    """Every sanity warning on ``traj``: energy drift, step size, position and velocity limits.

    Args:
        traj: a simulated trajectory.
        duration: the duration asked for [s]; default the trajectory's metadata ``duration``
            (written by :func:`~urdfdyn.sim.simulator.simulate`), else no step warning.

    Returns:
        The warnings, in the order step, energy, momentum (floating bases), position, velocity
        (empty: nothing to say).
    """
    found: list[RunWarning] = []
    dt = (traj.metadata or {}).get("dt")
    if duration is None:
        duration = (traj.metadata or {}).get("duration")
    if dt is not None and duration is not None:
        step = step_warning(float(dt), duration)
        if step is not None:
            found.append(step)
    found += list(traj.energy_audit().warnings)
    momentum = traj.momentum_audit()
    if momentum is not None:
        found += list(momentum.warnings)
    found += list(traj.torque_audit().warnings)
    return found
