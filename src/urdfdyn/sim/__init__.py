"""Simulation: integrators, controllers, trajectories and their energy and torque audits."""
