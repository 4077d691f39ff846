"""Dynamics engines: the Pinocchio reference and urdfdyn's hand-written ones."""

from .base import PROTOCOL_METHODS, Dynamics
from .lagrangian import LagrangianDynamics
from .newton_euler import NewtonEulerDynamics
from .pinocchio import PinocchioDynamics

__all__ = ["Dynamics", "PROTOCOL_METHODS", "PinocchioDynamics", "LagrangianDynamics",
           "NewtonEulerDynamics"]
