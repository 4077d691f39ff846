"""A user's formulas as data: :class:`FormulaSet` of :class:`Quantity` entries in urdfdyn's symbols.

Entry names follow one style everywhere (reports, errors): the 1-based name as a derivation writes
it, then the 0-based index in brackets, e.g. ``M_{12} (M[0,1])``, ``g_{2} (g[1])``,
``(C·dq)_{1} ((C·dq)[0])``; the scalars are ``T`` and ``V``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .formula_symbols import Names

__all__ = ["QUANTITIES", "Quantity", "FormulaSet", "entry_label"]

QUANTITIES = ("M", "C", "Cdq", "g", "T", "V")
"""The quantities a user may give, in report order."""

_KIND = {"M": "matrix", "C": "matrix", "Cdq": "vector", "g": "vector", "T": "scalar",
         "V": "scalar"}
_PRINTED = {"Cdq": "C·dq"}


def entry_label(quantity: str, index: tuple[int, int]) -> str:
    """The report's name of one entry: ``M_{12} (M[0,1])``, ``g_{1} (g[0])``, ``T``.

    Args:
        quantity: one of :data:`QUANTITIES`.
        index: 0-based (row, column); the column is 0 for vectors and scalars.
    """
    kind = _KIND[quantity]
    name = _PRINTED.get(quantity, quantity)
    i, j = index
    if kind == "scalar":
        return name
    if kind == "vector":
        base = f"({name})" if quantity == "Cdq" else name
        return f"{base}_{{{i + 1}}} ({base}[{i}])"
    sep = "," if max(i, j) >= 9 else ""
    return f"{name}_{{{i + 1}{sep}{j + 1}}} ({name}[{i},{j}])"


@dataclass
class Quantity:
    """One of M, C, Cdq, g, T, V as the user gave it, entry by entry.

    Attributes:
        name: one of :data:`QUANTITIES`.
        shape: (rows, columns): (n, n) for M and C, (n, 1) for Cdq and g, (1, 1) for T and V.
        entries: 0-based (row, column) -> sympy expression in urdfdyn's symbols; entries the user
            did not give are absent.
        lines: 0-based (row, column) -> the 1-based line in the user's file (when known).
    """

    name: str
    shape: tuple[int, int]
    entries: dict[tuple[int, int], Any] = field(default_factory=dict)
    lines: dict[tuple[int, int], int] = field(default_factory=dict)

    @property
    def kind(self) -> str:
        """``matrix``, ``vector`` or ``scalar``."""
        return _KIND[self.name]

    def label(self, index: tuple[int, int]) -> str:
        """See :func:`entry_label`."""
        return entry_label(self.name, index)

    def where(self, index: tuple[int, int]) -> str:
        """``"line 12, "`` when the entry's line is known, else ``""``."""
        line = self.lines.get(index)
        return f"line {line}, " if line is not None else ""

    def all_indices(self) -> list[tuple[int, int]]:
        """Every index of the full shape, row by row."""
        return [(i, j) for i in range(self.shape[0]) for j in range(self.shape[1])]


@dataclass
class FormulaSet:
    """The formulas a user gave, in urdfdyn's symbols, with how they wrote the symbols.

    Attributes:
        quantities: name -> :class:`Quantity` (only the ones given).
        names: the user's notation for each urdfdyn symbol (for reports).
        source: the file the formulas came from (``None`` for Python objects).
        n: number of joints the formulas are written for (from their sizes or symbols).
        notes: what reading them decided (e.g. ``g = 9.81`` taken as the constant).
    """

    quantities: dict[str, Quantity]
    names: Names
    source: str | None = None
    n: int | None = None
    notes: list[str] = field(default_factory=list)
