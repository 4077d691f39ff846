"""Symbolic equations of motion (sympy) of planar chains, and their LaTeX, Python and text forms.

``planar(n)`` gives the :class:`SymbolicModel` of an n-link planar chain in the project's planar
convention, with named parameters (per link ``m``, ``l``, ``r = com_ratio · l``, ``I``; gravity
``g``); :func:`to_latex`, :func:`to_python` and :func:`to_text` write it out, and
:func:`numeric` evaluates it as an engine for an arm. Importing this package imports sympy;
``import urdfdyn`` does not (``urdfdyn.symbolic`` is imported on first use).
"""

from __future__ import annotations

from .latex import to_latex
from .model import SymbolicModel
from .planar import planar
from .python_code import numeric, to_python
from .text import to_text

__all__ = ["planar", "SymbolicModel", "to_latex", "to_python", "to_text", "numeric"]
