r"""Fixed-step integrators for :math:`M(q)\ddot q + C(q,\dot q)\dot q + g(q) = \tau`: the registry.

A small family in the style of scipy's ``integrate/_ivp``: :class:`~urdfdyn.sim.integrator.
Integrator` has a public ``step()`` over a private step rule and ``run()``, its own loop over a
plant and a recorder; explicit Runge–Kutta schemes carry their Butcher tableau as class data
(``A``, ``B``, ``C``) and share one rule (:mod:`urdfdyn.sim.runge_kutta`); the symplectic schemes
are in :mod:`urdfdyn.sim.symplectic`. A new integrator is one class plus one entry in
:data:`INTEGRATORS`.

=======================  =====  ==========================================================
name                     order  scheme
=======================  =====  ==========================================================
``explicit_euler``       1      q' = q + h dq, dq' = dq + h ddq(q, dq)  (RK tableau of size 1)
``semi_implicit_euler``  1      dq' = dq + h ddq(q, dq), q' = q + h dq'  (the article's; default)
``rk4``                  4      classical Runge–Kutta on x = (q, dq)
``implicit_midpoint``    2      implicit midpoint on the canonical state (q, p = M(q) dq)
=======================  =====  ==========================================================

Each works on a floating base's configuration too (a Lie group, ``q' = q ⊕ h·…`` through
``pin.integrate``) with the same order: see :mod:`urdfdyn.sim.group_steps`.
"""

from __future__ import annotations

from typing import Any

from ..errors import InvalidInput
from .integrator import Integrator
from .runge_kutta import RK4, ExplicitEuler, ExplicitRungeKutta
from .symplectic import ImplicitMidpoint, SemiImplicitEuler

__all__ = ["Integrator", "ExplicitRungeKutta", "ExplicitEuler", "SemiImplicitEuler", "RK4",
           "ImplicitMidpoint", "INTEGRATORS", "get_integrator"]

INTEGRATORS: dict[str, type[Integrator]] = {
    cls.name: cls for cls in (ExplicitEuler, SemiImplicitEuler, RK4, ImplicitMidpoint)}
"""Integrator classes by name (the CLI spells them with hyphens: ``semi-implicit-euler``)."""


def get_integrator(spec: Any) -> Integrator:
    """An :class:`Integrator` from a name (underscores or hyphens), a class, or an instance.

    Raises:
        InvalidInput: unknown name; the message lists the valid ones.
    """
    if isinstance(spec, Integrator):
        return spec
    if isinstance(spec, type) and issubclass(spec, Integrator):
        return spec()
    key = str(spec).strip().lower().replace("-", "_")
    if key not in INTEGRATORS:
        raise InvalidInput(f"unknown integrator {spec!r}; choose one of: "
                           f"{', '.join(n.replace('_', '-') for n in INTEGRATORS)}")
    return INTEGRATORS[key]()
