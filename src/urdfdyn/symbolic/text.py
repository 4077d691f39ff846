"""A readable text form of a :class:`~urdfdyn.symbolic.model.SymbolicModel`: :func:`to_text`.

The notation table, then every entry as ``M[1,2] = …`` (1-based) in sympy's own syntax, so a line
can be pasted into Python (with the symbols of :mod:`urdfdyn.symbolic.model`) or a formula file.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._util.tables import text_table
from .latex import entries
from .model import SymbolicModel
from .notation import EQUATION, NOTATION, UNITS, entry_name

if TYPE_CHECKING:
    from ..model.arm import PlanarArm

__all__ = ["to_text"]


def to_text(sym: SymbolicModel, arm: "PlanarArm | None" = None) -> str:
    """The equations of motion as plain text, entry by entry, with the notation table.

    Args:
        sym: the symbolic model.
        arm: a PlanarArm whose parameter values are listed too (optional).

    Returns:
        the text, ending with a newline.
    """
    lines = [f"Planar {sym.n}-link chain: {EQUATION[0]}",
             "urdfdyn's planar convention: x-z plane, joint axes (0, -1, 0), q = 0 along +x, "
             "gravity -z.", ""]
    lines += text_table(("symbol", "meaning", "unit"),
                        [(text, meaning, unit) for text, _, meaning, _, unit in NOTATION])
    if arm is not None:
        lines += ["", f"Parameter values of the arm {arm.name!r}:"]
        lines += text_table(("parameter", "value", "unit"),
                            [(str(s), repr(v), UNITS[str(s)[0]])
                             for s, v in sym.values(arm).items()], align="<><")
    lines.append("")
    lines += [f"{entry_name(name, index, sym.n, latex=False)} = {expr}"
              for name, index, expr in entries(sym)]
    return "\n".join(lines) + "\n"
