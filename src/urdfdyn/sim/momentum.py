r"""Momentum audit of a floating-base run: linear and angular momentum must be conserved.

A floating-base robot without contacts is acted on from outside only by gravity (its joint
torques, damping and friction are internal: they act between its bodies; its base is never
actuated). So, exactly, its total spatial momentum about its centre of mass, in world-aligned
axes (``pin.computeCentroidalMomentum``: linear ``p`` [kg·m/s], angular ``L`` [kg·m²/s]),
satisfies

.. math:: p(t) = p(0) + m\,\vec g\,(t - t_0), \qquad L(t) = L(0)

(uniform gravity acts at the centre of mass: no torque about it). Without gravity (a
free-floating run) both are constant. The *drifts* are the residuals of these two equations,
like the energy drift of :mod:`urdfdyn.sim.audits`; a real check of the integrator and of the
engine that no viewer offers.

Relative drifts use the largest momentum the run's kinetic energy allows:

.. math:: p_\text{scale} = \sqrt{2 m\,KE_\max}, \qquad
          L_\text{scale} = \sqrt{2 \lambda_\max(I_G)\,KE_\max},

with ``m`` the total mass and ``λ_max(I_G)`` the largest principal moment of the composite
inertia about the centre of mass at the start (metadata ``total_mass``, ``inertia_bound``): a
rigid motion of kinetic energy KE has at most these momenta, so the figure does not depend on the
momentum being zero at the start (a tumbling body whose centre of mass is at rest).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .sanity import RunWarning, momentum_warning

if TYPE_CHECKING:
    from .trajectory import Trajectory

__all__ = ["MomentumAudit", "momentum_audit", "momentum_series", "inertia_facts",
           "known_gravity"]

FloatArray = NDArray[np.float64]


def momentum_series(model: Any, Q: FloatArray, V: FloatArray) -> FloatArray:
    """Centroidal momentum per state: ``(p, L)``, shape (N, 6) [kg·m/s, kg·m²/s].

    Args:
        model: the robot's ``pinocchio.Model``.
        Q: Pinocchio configurations, shape (N, nq).
        V: velocities, shape (N, nv).
    """
    import pinocchio as pin

    data = model.createData()
    out = np.empty((len(Q), 6))
    for k, (q, v) in enumerate(zip(Q, V, strict=True)):
        h = pin.computeCentroidalMomentum(model, data, q, v)
        out[k, :3], out[k, 3:] = h.linear, h.angular
    return out


def known_gravity(engine: Any) -> float | None:
    """The gravity [m/s², along −z] an engine models, or ``None`` when it says nowhere.

    Looked up on the engine (``gravity``: urdfdyn's engines), then on a user's engine it wraps
    (:class:`~urdfdyn.engines.user.UserEngine`'s ``wrapped``): its own ``gravity``, else the
    ``gravity`` of the :class:`~urdfdyn.engines.description.RobotDescription` it was built from
    (any attribute holding one). Never inferred from the engine's dynamics: the momentum audit
    judges those against this gravity, so a sign error in them shows.
    """
    from ..engines.description import RobotDescription

    def number(value: Any) -> float | None:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        return float(value) if ok and np.isfinite(value) else None

    found = number(getattr(engine, "gravity", None))
    wrapped = getattr(engine, "wrapped", None)
    if found is not None or wrapped is None:
        return found
    found = number(getattr(wrapped, "gravity", None))
    if found is not None:
        return found
    for value in (vars(wrapped) if hasattr(wrapped, "__dict__") else {}).values():
        if isinstance(value, RobotDescription):
            return number(value.gravity)
    return None


def inertia_facts(model: Any, q: FloatArray) -> tuple[float, float]:
    """``(total mass [kg], λ_max of the composite inertia about the COM [kg·m²])`` at ``q``."""
    import pinocchio as pin

    data = model.createData()
    pin.ccrba(model, data, q, np.zeros(model.nv))
    inertia = np.asarray(data.Ig.inertia, float)
    return float(data.Ig.mass), float(np.linalg.eigvalsh(0.5 * (inertia + inertia.T))[-1])


@dataclass(frozen=True)
class MomentumAudit:
    """Momentum balance of a floating-base run (see the module docstring).

    Attributes:
        linear_drift: ``|p(t) − p(0) − m g (t − t0)|`` [kg·m/s], shape (N,).
        angular_drift: ``|L(t) − L(0)|`` [kg·m²/s], shape (N,).
        max_linear, max_angular: their maxima. linear_scale, angular_scale: ``p_scale``,
            ``L_scale``. max_linear_rel, max_angular_rel: maxima over the scales (0 when the
            run has no kinetic energy and no drift).
        gravity: the run's gravity [m/s²] (``None``: not known; the linear balance is then
            not judged, its drifts are NaN and :meth:`to_text` says so).
        warnings: the ``momentum_drift`` :class:`~urdfdyn.sim.sanity.RunWarning`, if any.
    """

    linear_drift: FloatArray
    angular_drift: FloatArray
    max_linear: float
    max_angular: float
    linear_scale: float
    angular_scale: float
    max_linear_rel: float
    max_angular_rel: float
    gravity: float | None
    warnings: tuple[RunWarning, ...] = ()

    @property
    def free_floating(self) -> bool:
        """Whether the run had no gravity: both momenta constant."""
        return self.gravity == 0.0

    @property
    def still(self) -> bool:
        """Whether nothing moves: no kinetic energy (both scales 0) and no drift."""
        return (self.linear_scale == 0 and self.angular_scale == 0 and self.max_angular == 0
                and (self.gravity is None or self.max_linear == 0))

    def to_text(self) -> str:
        """One line: the two drifts, absolute and relative to their scales (never NaN)."""
        if self.still:
            return ("momentum: nothing moves (no kinetic energy at any sample): p and L stay "
                    "0, exactly")
        where = "(about the centre of mass, world axes)"
        angular = (f"max |L(t) - L(0)| {self.max_angular:.3e} kg·m²/s = "
                   f"{self.max_angular_rel:.3e} of {self.angular_scale:.4g}")
        if self.gravity is None:
            return (f"momentum: linear momentum not judged: the engine's gravity is unknown; "
                    f"{angular} {where}")
        lin = "p(t) - p(0)" if self.free_floating else "p(t) - p(0) - m g t"
        return (f"momentum: max |{lin}| {self.max_linear:.3e} kg·m/s = "
                f"{self.max_linear_rel:.3e} of {self.linear_scale:.4g} (g = {self.gravity:g} "
                f"m/s²); {angular} {where}")


def _ratio(drift: float, scale: float) -> float:
    if scale > 0:
        return drift / scale
    return 0.0 if drift == 0 else float("inf")


def momentum_audit(traj: Trajectory) -> MomentumAudit | None:
    """The :class:`MomentumAudit` of a floating-base ``traj``; ``None`` for other runs.

    Needs ``traj.momentum`` (computed by :func:`~urdfdyn.simulate` for floating-base runs and
    saved with the trajectory) and the metadata ``total_mass``, ``inertia_bound`` and
    ``gravity``.
    """
    H = traj.momentum
    meta = traj.metadata or {}
    mass, bound = meta.get("total_mass"), meta.get("inertia_bound")
    if H is None or not isinstance(mass, (int, float)) or not isinstance(bound, (int, float)):
        return None
    g = meta.get("gravity")
    gravity = float(g) if isinstance(g, (int, float)) and not isinstance(g, bool) else None
    elapsed = (traj.t - traj.t[0])[:, None]
    if gravity is None:
        linear = np.full(len(H), np.nan)
    else:
        expected = H[0, :3] + float(mass) * np.array([0.0, 0.0, -gravity]) * elapsed
        linear = np.linalg.norm(H[:, :3] - expected, axis=1)
    angular = np.linalg.norm(H[:, 3:] - H[0, 3:], axis=1)
    ke = float(np.max(traj.kinetic_energy))
    p_scale, l_scale = np.sqrt(2 * float(mass) * ke), np.sqrt(2 * float(bound) * ke)
    max_lin, max_ang = float(np.max(linear)), float(np.max(angular))
    rel_lin, rel_ang = _ratio(max_lin, p_scale), _ratio(max_ang, l_scale)
    warning = momentum_warning(rel_lin, rel_ang, max_lin, max_ang, gravity)
    return MomentumAudit(linear_drift=linear, angular_drift=angular, max_linear=max_lin,
                         max_angular=max_ang, linear_scale=float(p_scale),
                         angular_scale=float(l_scale), max_linear_rel=rel_lin,
                         max_angular_rel=rel_ang, gravity=gravity,
                         warnings=() if warning is None else (warning,))
