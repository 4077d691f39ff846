"""Simulation: :func:`~urdfdyn.sim.simulator.simulate` steps an engine with an integrator and a
controller into a :class:`~urdfdyn.sim.trajectory.Trajectory`; audits and controller comparison.

Families: integrators (:mod:`~urdfdyn.sim.integrators`, a registry of
:class:`~urdfdyn.sim.integrator.Integrator` classes), controllers (:mod:`~urdfdyn.sim.controllers`
and their registry :mod:`~urdfdyn.sim.controller_registry`).
"""
