"""Symbolic equations of motion (sympy) of planar chains, and their LaTeX, Python and text forms.

``planar(n)`` gives the :class:`SymbolicModel` of an n-link planar chain in the project's planar
convention, with named parameters (per link ``m``, ``l``, ``r = com_ratio · l``, ``I``; gravity
``g``). Importing this package imports sympy; ``import urdfdyn`` does not (``urdfdyn.symbolic``
is imported on first use).
"""

from __future__ import annotations

from .model import SymbolicModel
from .planar import planar

__all__ = ["planar", "SymbolicModel"]
