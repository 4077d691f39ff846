r"""Formulas pasted from LaTeX -> :class:`~.formula_set.FormulaSet`.

Only math is read: ``$…$``, ``$$…$$``, ``\[…\]``, ``\(…\)`` and the ``equation``, ``align``,
``gather``, ``multline``, ``eqnarray`` environments (starred too); a file without any of them is
read as math throughout. ``%`` comments are dropped. Recognised left-hand sides (``&=`` works):

* ``M_{11} =``, ``M_{1,2} =``, ``C_{12} =``: one entry (1-based); ``M_{21} = M_{12}`` is symmetry;
* ``M =``, ``M(q) =``, ``C(q,\dot q) =``, ``G(q) =``, ``g =`` followed by a ``bmatrix``/``pmatrix``/
  ``matrix`` (rows ``\\``, columns ``&``): the whole matrix or vector;
* ``G_1 =`` or ``g_1 =``: gravity torque 1; ``(C\dot q)_1 =`` or ``C\dot q = <vector>``: C·dq;
* ``T =``, ``V =``: the energies.

``g = 9.81`` (a bare ``g`` with no matrix) is the gravity constant and is skipped. A right-hand
side runs to the end of the math, the next left-hand side, or a ``\\`` line break that is not
followed by ``+``/``-`` (a continued line); ``a = b = c`` keeps the last form. Symbols: see
:mod:`.latex_symbols`.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

from ..errors import InvalidFormula
from .formula_set import FormulaSet, Quantity, entry_label
from .formula_symbols import Names
from .latex_symbols import parse_rhs

__all__ = ["from_latex_file", "from_latex_text"]

_MATH = re.compile(
    r"\\begin\{(equation|align|gather|multline|eqnarray|flalign|alignat|displaymath|math)"
    r"(\*?)\}(?P<a>.*?)\\end\{\1\2\}|\$\$(?P<b>.*?)\$\$|\\\[(?P<c>.*?)\\\]|\\\((?P<d>.*?)\\\)|"
    r"(?<!\\)\$(?P<e>[^$]*?)(?<!\\)\$", re.S)
_DQ = r"\\dot\s*\{?\s*q\s*\}?"
_ARGS = r"(?:\s*\([^()=$]*\))?"     # (q), (q, \dot q), (\theta), …
_LHS = re.compile(
    r"(?<![A-Za-z\\{}_^])(?:"
    rf"\(\s*C{_ARGS}\s*{_DQ}\s*\)\s*_\{{?\s*(?P<cdq_i>\d+)\s*\}}?"
    rf"|(?P<cdq>C{_ARGS}\s*{_DQ})"
    r"|(?P<mat>[MC])_(?:\{\s*(?P<i>\d+)\s*,\s*(?P<j>\d+)\s*\}|\{\s*(?P<i2>\d)(?P<j2>\d)\s*\}"
    r"|(?P<i3>\d)(?P<j3>\d))"
    r"|(?P<vec>[Gg])_\{?\s*(?P<k>\d+)\s*\}?" + _ARGS
    + rf"|(?P<whole>[MCGg]){_ARGS}"
    + rf"|(?P<scalar>[TV]){_ARGS})\s*&?\s*=(?!=)")
_MATRIX = re.compile(r"^\s*[\[(]?\s*\\begin\{(bmatrix|pmatrix|Bmatrix|vmatrix|matrix|array)\}"
                     r"(?:\{[^}]*\})?(?P<body>.*)\\end\{\1\}\s*[\])]?\s*$", re.S)
_DROP = re.compile(r"\\(label|tag|text|mathrm\{where\})\s*\{[^}]*\}|\\(nonumber|notag)\b")
_CONTINUED = re.compile(r"\s*(?:&|\\q?quad\b|\\,|\\;|\s)*(?:[+\-]|\\cdot|\\times)")
_ALIAS = re.compile(r"^\s*M_\{?\s*(\d)\s*,?\s*(\d)\s*\}?\s*$")


@dataclass
class _Entry:
    quantity: str
    index: tuple[int, int]
    text: str
    line: int
    whole: bool = False     # ``M = <expr>`` without a matrix: only a 1-joint robot's M


def from_latex_file(path: str | os.PathLike[str], n: int | None = None) -> FormulaSet:
    """Read the formulas of a ``.tex`` file (see the module docstring).

    Raises:
        InvalidFormula: unreadable file, no recognised formula, an unknown symbol, a parse error
            or a wrong size; the message names the file, line and entry.
    """
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as handle:
            text = handle.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidFormula(f"cannot read it: {exc}", path=path) from None
    return from_latex_text(text, n, source=path)


def from_latex_text(text: str, n: int | None = None, *, source: str | None = None
                    ) -> FormulaSet:
    """Read formulas from LaTeX text; ``n`` joints (``None``: from the largest index)."""
    text = re.sub(r"(?<!\\)%[^\n]*", lambda m: " " * len(m.group(0)), text)
    notes: list[str] = []
    entries = _entries(text, notes, source)
    if not entries:
        raise InvalidFormula("no formula found: write M_{11} = …, M = \\begin{bmatrix}…, "
                             "G_1 = …, C_{12} = …, (C\\dot q)_1 = …, T = … or V = … in math",
                             path=source)
    if n is None:
        n = max([max(e.index) + 1 for e in entries] + [1])
    names = Names()
    quantities: dict[str, Quantity] = {}
    aliases = []
    for entry in entries:
        quantity = quantities.setdefault(entry.quantity, Quantity(entry.quantity,
                                                                  _shape(entry.quantity, n)))
        label = entry_label(entry.quantity, entry.index)
        rows, cols = quantity.shape
        if entry.whole and n > 1:
            raise InvalidFormula(f"{entry.quantity} = … must be a \\begin{{bmatrix}} … "
                                 f"\\end{{bmatrix}} for {n} joints (or write its entries "
                                 f"{entry.quantity}_{{11}} = …)", path=source, line=entry.line,
                                 entry=entry.quantity)
        if entry.index[0] >= rows or entry.index[1] >= cols:
            raise InvalidFormula(f"wrong matrix size: {label} is outside the {rows}×{cols} "
                                 f"{entry.quantity} of a {n}-joint robot", path=source,
                                 line=entry.line, entry=label)
        if entry.index in quantity.entries or entry.index in quantity.lines:
            raise InvalidFormula(f"{label} is given twice (lines "
                                 f"{quantity.lines[entry.index]} and {entry.line})", path=source,
                                 line=entry.line, entry=label)
        quantity.lines[entry.index] = entry.line
        alias = _ALIAS.match(entry.text) if entry.quantity == "M" else None
        if alias:
            aliases.append((quantity, entry, (int(alias.group(1)) - 1, int(alias.group(2)) - 1)))
            continue
        try:
            quantity.entries[entry.index] = parse_rhs(entry.text, n, names)
        except InvalidFormula as exc:
            raise InvalidFormula(f"{label}: {exc}", path=source, line=entry.line,
                                 entry=label) from None
    for quantity, entry, other in aliases:
        if other not in quantity.entries:
            raise InvalidFormula(f"{entry_label('M', entry.index)} = {entry_label('M', other)}, "
                                 "which is not given", path=source, line=entry.line)
        quantity.entries[entry.index] = quantity.entries[other]
    return FormulaSet(quantities, names, source=source, n=n, notes=notes)


def _shape(name: str, n: int) -> tuple[int, int]:
    return (n, n) if name in ("M", "C") else ((n, 1) if name in ("g", "Cdq") else (1, 1))


def _spans(text: str) -> list[tuple[int, int]]:
    spans = []
    for match in _MATH.finditer(text):
        group = next(g for g in ("a", "b", "c", "d", "e") if match.group(g) is not None)
        spans.append((match.start(group), match.end(group)))
    return spans or [(0, len(text))]


def _line(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def _rhs_end(text: str, start: int, stop: int) -> tuple[int, list[int]]:
    r"""Where a right-hand side starting at ``start`` ends (before ``stop``).

    Also returns the offsets of its top-level ``\\`` line breaks (continued lines).
    """
    depth, i = 0, start
    breaks: list[int] = []
    while i < stop:
        if text.startswith("\\begin{", i):
            depth += 1
        elif text.startswith("\\end{", i):
            depth -= 1
        elif depth == 0 and text.startswith("\\\\", i):
            if not _CONTINUED.match(text, i + 2, stop):
                return i, breaks
            breaks.append(i)
            i += 2
            continue
        i += 1
    return stop, breaks


def _entries(text: str, notes: list[str], source: str | None) -> list[_Entry]:
    out = []
    for span_start, span_end in _spans(text):
        matches = list(_LHS.finditer(text, span_start, span_end))
        pending: list[re.Match[str]] = []    # M_{12} = M_{21} = …: one right-hand side for both
        for k, match in enumerate(matches):
            stop = matches[k + 1].start() if k + 1 < len(matches) else span_end
            if k + 1 < len(matches) and not text[match.end():stop].strip():
                pending.append(match)
                continue
            end, breaks = _rhs_end(text, match.end(), stop)
            chars = list(text[match.end():end])
            for at in breaks:
                chars[at - match.end()] = chars[at - match.end() + 1] = " "
            rhs = re.sub(r"\\(left|right)(?![A-Za-z])", "", _DROP.sub(" ", "".join(chars)))
            rhs = re.split(r"(?<![<>\\])=", rhs)[-1].strip().rstrip(",.;").strip()
            for each in [*pending, match]:
                line = _line(text, each.start())
                out += _classify(each, rhs, line, text, match.end(), notes, source)
            pending = []
    return out


def _classify(match: re.Match[str], rhs: str, line: int, text: str, offset: int,
              notes: list[str], source: str | None) -> list[_Entry]:
    """The entries one left-hand side gives."""
    groups = match.groupdict()
    if groups["cdq_i"]:
        return [_Entry("Cdq", (int(groups["cdq_i"]) - 1, 0), rhs, line)]
    if groups["mat"]:
        i = groups["i"] or groups["i2"] or groups["i3"]
        j = groups["j"] or groups["j2"] or groups["j3"]
        return [_Entry(groups["mat"], (int(i) - 1, int(j) - 1), rhs, line)]
    if groups["vec"]:
        return [_Entry("g", (int(groups["k"]) - 1, 0), rhs, line)]
    if groups["scalar"]:
        return [_Entry(groups["scalar"], (0, 0), rhs, line)]
    name = "Cdq" if groups["cdq"] else groups["whole"]
    quantity = {"G": "g"}.get(name, name)
    matrix = _MATRIX.match(rhs)
    if matrix is None:
        if name == "g":
            notes.append(f"line {line}: g = {rhs} read as the gravity constant (the value comes "
                         "from the robot), not as the vector g")
            return []
        if quantity in ("g", "Cdq"):
            raise InvalidFormula(f"{name} must be a column \\begin{{bmatrix}} … \\end{{bmatrix}}",
                                 path=source, line=line, entry=name)
        return [_Entry(quantity, (0, 0), rhs, line, whole=True)]   # a 1-joint robot's M
    body_start = offset + text[offset:].find(matrix.group("body")[:20]) if matrix.group(
        "body").strip() else offset
    rows = [r for r in re.split(r"\\\\", matrix.group("body")) if r.strip()]
    cells = [[c.strip() for c in r.split("&")] for r in rows]
    if quantity in ("g", "Cdq") and len(cells) == 1 and len(cells[0]) > 1:
        cells = [[c] for c in cells[0]]          # a row written where a column was meant
    width = {len(r) for r in cells}
    if len(width) != 1 or (quantity in ("M", "C") and width != {len(cells)}) or (
            quantity in ("g", "Cdq") and width != {1}):
        shape = f"{len(cells)} rows of {'/'.join(str(w) for w in sorted(width))} columns"
        raise InvalidFormula(f"wrong matrix size: {name} has {shape}; expected "
                             f"{'a square matrix' if quantity in ('M', 'C') else 'a column'}",
                             path=source, line=line, entry=name)
    out, position = [], body_start
    for i, row in enumerate(cells):
        for j, cell in enumerate(row):
            at = text.find(cell, position) if cell else -1
            position = at + len(cell) if at >= 0 else position
            out.append(_Entry(quantity, (i, j), cell, _line(text, at) if at >= 0 else line))
    return out
