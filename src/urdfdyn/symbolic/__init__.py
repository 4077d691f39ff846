"""Symbolic equations of motion (sympy) of planar chains, and their LaTeX, Python and text forms.

``planar(n)`` gives the :class:`SymbolicModel` of an n-link planar chain in the project's planar
convention, with named parameters (per link ``m``, ``l``, ``r = com_ratio · l``, ``I``; gravity
``g``); :func:`to_latex`, :func:`to_python` and :func:`to_text` write it out, and
:func:`numeric` evaluates it as an engine for an arm. Importing this package imports sympy;
``import urdfdyn`` does not (``urdfdyn.symbolic`` is imported on first use).
"""

from __future__ import annotations

from .._util.optional import require

require("sympy", "urdfdyn.symbolic")   # the symbolic extra: a MissingDependency saying so

from .latex import to_latex  # noqa: E402 - after the check that sympy is installed
from .model import SymbolicModel  # noqa: E402
from .planar import planar  # noqa: E402
from .python_code import numeric, to_python  # noqa: E402
from .text import to_text  # noqa: E402

__all__ = ["planar", "SymbolicModel", "to_latex", "to_python", "to_text", "numeric"]
