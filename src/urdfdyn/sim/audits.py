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

    def to_text(self) -> str:
        """One line: initial and final energy [J], work in, and the maximum drift."""
        return (f"energy: E0 {self.initial:.6g} J, final {self.final:.6g} J, work in "
                f"{self.work:.6g} J, passive {self.passive_work:.6g} J; max drift "
                f"{self.max_drift:.3e} J = {self.max_drift_rel:.3e} of E_scale "
                f"{self.scale:.6g} J (max KE + V range)")


def energy_audit(traj: Trajectory) -> EnergyAudit:
    """The :class:`EnergyAudit` of ``traj`` (see the module docstring for drift and scale)."""
    ke, pe = traj.kinetic_energy, traj.potential_energy
    E = ke + pe
    drift = E - E[0] - traj.work - traj.passive_work
    scale = energy_scale(ke, pe)
    worst = float(np.max(np.abs(drift)))
    denominator = max(scale, 1e-8 * float(np.max(np.abs(E))))  # see the module docstring
    rel = worst / denominator if denominator > 0 else (0.0 if worst == 0 else float("inf"))
    return EnergyAudit(initial=float(E[0]), final=float(E[-1]), work=float(traj.work[-1]),
                       passive_work=float(traj.passive_work[-1]), drift=drift, max_drift=worst,
                       final_drift=float(drift[-1]), scale=scale, max_drift_rel=rel)


@dataclass(frozen=True)
class TorqueAudit:
    """Torques and limits per joint: "do torques stay within motor limits?".

    Attributes:
        joint_names: (n,).
        max_commanded: max |τ| the controller asked for [N·m, or N for a prismatic joint], (n,).
        max_applied: max |τ| applied after saturation [N·m], (n,).
        limit: torque limit [N·m], (n,), inf where none.
        saturated_samples: samples in which each joint was clipped, (n,).
        position_violations, velocity_violations: samples outside the limits, (n,).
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

    @property
    def within_limits(self) -> bool:
        """True when the controller never asked for more than a limit."""
        return bool(np.all(self.max_commanded <= self.limit))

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


def torque_audit(traj: Trajectory) -> TorqueAudit:
    """The :class:`TorqueAudit` of ``traj``."""
    return TorqueAudit(joint_names=tuple(traj.joint_names),
                       max_commanded=np.abs(traj.tau_cmd).max(axis=0),
                       max_applied=np.abs(traj.tau).max(axis=0), limit=traj.torque_limits,
                       saturated_samples=traj.saturated.sum(axis=0),
                       position_violations=traj.position_violation.sum(axis=0),
                       velocity_violations=traj.velocity_violation.sum(axis=0),
                       joint_units=tuple((traj.metadata or {}).get("joint_units") or ()))
