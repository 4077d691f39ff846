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
    r"|(?P<mat>[MC])_(?:\{\s*(?P<i>\d+)\s*,\s*(?P<j>\d+)\s*\}|\{\s*(?P<i2>\d)\s*(?P<j2>\d)\s*\}"
    r"|(?P<i3>\d)(?P<j3>\d))"
    r"|(?P<vec>[Gg])_\{?\s*(?P<k>\d+)\s*\}?" + _ARGS
    + rf"|(?P<whole>[MCGg]){_ARGS}"
    + rf"|(?P<scalar>[TV]){_ARGS})\s*&?\s*=(?!=)")
_TRANSPOSE = (r"\^\s*(?:T|\\top|\\intercal|\{\s*(?:T|\\top|\\intercal|\\math(?:sf|rm|it)\s*"
              r"(?:T|\{\s*T\s*\}))\s*\})(?![A-Za-z])")
_LOOKS = re.compile(r"(?<![A-Za-z\\{}_^])[MCGg]\s*_\s*(?:\{[^{}=$]*\}|[A-Za-z0-9])\s*&?\s*=(?!=)")
_MATRIX = re.compile(r"^\s*[\[(]?\s*\\begin\{(bmatrix|pmatrix|Bmatrix|vmatrix|matrix|array)\}"
                     r"(?:\{[^}]*\})?(?P<body>.*)\\end\{\1\}\s*[\])]?\s*"
                     rf"(?P<t>{_TRANSPOSE})?\s*$", re.S)
# aligned/split/gathered inside equation: only their \\ and & matter, so the wrapper goes
_INNER = re.compile(r"\\(?:begin\{(?:aligned|split|gathered|multlined)\}|begin\{alignedat\}"
                    r"\s*\{\d+\}|end\{(?:aligned|split|gathered|multlined|alignedat)\})")
# what may stand between the start of a line (\\, &, ',', math start) and a left-hand side
_SEPARATOR = re.compile(r"(?:\s|&|,|;|\\\\|\\q?quad(?![A-Za-z])|\\[,;:! ]|~|\\(?:label|tag|text)"
                        r"\s*\{[^{}]*\}|\\(?:nonumber|notag)(?![A-Za-z]))*$")
_TRAILING = re.compile(r"(?:\s|,|;|\.|&|~|\\q?quad(?![A-Za-z])|\\[,;:! ]|\\\\|\\text\s*\{\s*"
                       r"(?:and|,|;)?\s*\})*$")
_BREAK = re.compile(r"\\\\|&|,|;|\\q?quad(?![A-Za-z])")
_MOTION = re.compile(r"\\ddot|=\s*(?:\\(?:boldsymbol|mathbf|bm)\s*\{?\s*)?\\tau(?![A-Za-z])|"
                     r"(?<![A-Za-z\\])\\tau\s*(?:\([^()]*\))?\s*&?\s*=")
_DROP = re.compile(r"\\(label|tag|text|mathrm\{where\})\s*\{[^}]*\}|\\(nonumber|notag)\b")
_CONTINUED = re.compile(r"\s*(?:&|\\q?quad\b|\\,|\\;|\s)*(?:[+\-]|\\cdot|\\times)")
_OPEN_END = re.compile(r"(?:[+\-(]|\\cdot|\\times|\\left\s*[(\[])\s*(?:&|\\q?quad|\s)*$")
_ALIAS = re.compile(r"^\s*M_\{?\s*(\d)\s*,?\s*(\d)\s*\}?\s*$")


@dataclass
class _Entry:
    quantity: str
    index: tuple[int, int]
    text: str
    line: int
    whole: bool = False     # ``M = <expr>`` without a matrix: only a 1-joint robot's M
    written: str = ""       # the left-hand side as written (``M_{00}``), for messages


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
    text = _INNER.sub(lambda m: " " * len(m.group(0)), text)     # offsets (lines) unchanged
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
    shorthand_lines: dict[str, int] = {}
    for entry in entries:
        quantity = quantities.setdefault(entry.quantity, Quantity(entry.quantity,
                                                                  _shape(entry.quantity, n)))
        rows, cols = quantity.shape
        _check_index(entry, rows, cols, n, source)
        label = entry_label(entry.quantity, entry.index)
        if entry.whole and n > 1:
            raise InvalidFormula(f"{entry.quantity} = … must be a \\begin{{bmatrix}} … "
                                 f"\\end{{bmatrix}} for {n} joints (or write its entries "
                                 f"{entry.quantity}_{{11}} = …)", path=source, line=entry.line,
                                 entry=entry.quantity)
        _check_index(entry, rows, cols, n, source)
        if entry.index in quantity.entries or entry.index in quantity.lines:
            raise InvalidFormula(f"{label} is given twice (lines "
                                 f"{quantity.lines[entry.index]} and {entry.line})", path=source,
                                 line=entry.line, entry=label)
        quantity.lines[entry.index] = entry.line
        alias = _ALIAS.match(entry.text) if entry.quantity == "M" else None
        if alias:
            aliases.append((quantity, entry, (int(alias.group(1)) - 1, int(alias.group(2)) - 1)))
            continue
        before = len(names.shorthand)
        try:
            quantity.entries[entry.index] = parse_rhs(entry.text, n, names)
        except InvalidFormula as exc:
            raise InvalidFormula(f"{label}: {exc}", path=source, line=entry.line,
                                 entry=label) from None
        for written in list(names.shorthand)[before:]:
            shorthand_lines[written] = entry.line
    for written, line in shorthand_lines.items():   # c_2 might have meant a COM distance
        meaning = re.sub(r"q\d+", lambda m: names.user_name(m.group(0)), names.shorthand[written])
        notes.append(f"line {line}: {written} read as {meaning} (the "
                     "c_i/s_i shorthand; a COM distance is l_{ci} or r_i)")
    for quantity, entry, other in aliases:
        if other not in quantity.entries:
            raise InvalidFormula(f"{entry_label('M', entry.index)} = {entry_label('M', other)}, "
                                 "which is not given", path=source, line=entry.line)
        quantity.entries[entry.index] = quantity.entries[other]
    return FormulaSet(quantities, names, source=source, n=n, notes=notes)


def _check_index(entry: _Entry, rows: int, cols: int, n: int, source: str | None) -> None:
    """Refuse an entry outside the matrix: index 0 (entries are 1-based) or past ``n``."""
    i, j = entry.index
    if 0 <= i < rows and 0 <= j < cols:
        return
    written = entry.written or entry_label(entry.quantity, entry.index).split(" ")[0]
    valid = (f"rows and columns 1..{n}" if cols > 1 else f"1..{n}")
    kind = "matrix" if cols > 1 else "vector"
    if min(i, j) < 0:
        raise InvalidFormula(f"{written}: entries are 1-based: the {rows}×{cols} {kind} "
                             f"{entry.quantity} of a {n}-joint robot has {valid}", path=source,
                             line=entry.line, entry=written)
    label = entry_label(entry.quantity, entry.index)
    raise InvalidFormula(f"wrong matrix size: {label} is outside the {rows}×{cols} "
                         f"{entry.quantity} of a {n}-joint robot (1-based: {valid})",
                         path=source, line=entry.line, entry=label)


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


def _rhs_end(text: str, start: int, stop: int, plain: bool = False) -> tuple[int, list[int]]:
    r"""Where a right-hand side starting at ``start`` ends (before ``stop``).

    Also returns the offsets of its top-level ``\\`` line breaks (continued lines). In a file
    without math delimiters (``plain``) a line end ends it too, unless the line is continued.
    """
    depth, i = 0, start
    breaks: list[int] = []
    while i < stop:
        if text.startswith("\\begin{", i):
            depth += 1
        elif text.startswith("\\end{", i):
            depth -= 1
        elif depth == 0 and text.startswith("\\\\", i):
            if not _CONTINUED.match(text, i + 2, stop) and not _OPEN_END.search(text, start, i):
                return i, breaks
            breaks.append(i)
            i += 2
            continue
        elif plain and depth == 0 and text[i] == "\n" and text[start:i].strip() and not (
                _CONTINUED.match(text, i + 1, stop) or _OPEN_END.search(text, start, i)):
            return i, breaks
        i += 1
    return stop, breaks


def _starts(text: str, start: int, end: int, lhs: re.Pattern[str] = _LHS
            ) -> list[re.Match[str]]:
    r"""The left-hand sides that start a line or equation in ``text[start:end]``.

    A match counts when only separators (``\\``, ``&``, ``,``, ``\quad``, spaces, a ``\label``; a
    line end unless the line before ends in ``+``, ``-``, ``(``) stand between it and the text
    before it, or it directly follows another left-hand side's
    ``=`` (``M_{12} = M_{21} = …``); ``+ G(q) = \tau`` inside an equation of motion does not.
    """
    out: list[re.Match[str]] = []
    for match in lhs.finditer(text, start, end):
        before = text[start:match.start()]
        if out and not text[out[-1].end():match.start()].strip():
            out.append(match)
            continue
        head = _SEPARATOR.sub("", before)
        tail = before[len(head):]
        if not head.strip() or _BREAK.search(tail) or "\n" in tail and not _OPEN_END.search(head):
            out.append(match)     # a new line of a file without \\ starts an entry too
    return out


def _motion_notes(text: str, start: int, end: int, starts: list[int], notes: list[str],
                  plain: bool) -> None:
    r"""A note for each line of ``text[start:end]`` that is the equation of motion (skipped).

    A line (between ``\\\\``) with ``=``, with ``\ddot`` or ``= \tau``, and no left-hand side in
    ``starts``.
    """
    offset = start
    for piece in re.split(r"(\\\\|\n(?!\s*[+\-]))" if plain else r"(\\\\)", text[start:end]):
        inside = any(offset <= at < offset + len(piece) for at in starts)
        if (piece not in ("\\\\", "\n") and "=" in piece and _MOTION.search(piece)
                and not inside):   # an equation: a notation table's \ddot{q} is none
            shown = " ".join(piece.replace("&", " ").split())
            shown = shown if len(shown) <= 60 else shown[:57] + "…"
            notes.append(f"line {_line(text, offset + len(piece) - len(piece.lstrip()))}: "
                         f"{shown} is the equation of motion, skipped: give M, C (or C\\dot q) "
                         "and G entry by entry or as matrices")
        offset += len(piece)


def _entries(text: str, notes: list[str], source: str | None) -> list[_Entry]:
    out = []
    spans = _spans(text)
    plain = spans == [(0, len(text))] and not _MATH.search(text)
    for span_start, span_end in spans:
        matches = _starts(text, span_start, span_end)
        read = {m.start() for m in matches}
        for looks in _starts(text, span_start, span_end, _LOOKS):
            if looks.start() not in read:      # M_{123} =, C_{1;2} =: never dropped silently
                written = " ".join(looks.group(0).rstrip("=& ").split())
                raise InvalidFormula(f"{written} = … is not an entry urdfdyn reads: write "
                                     "M_{12} or M_{1,2} (1-based row and column), G_1, "
                                     "(C\\dot q)_1", path=source,
                                     line=_line(text, looks.start()), entry=written)
        _motion_notes(text, span_start, span_end, [m.start() for m in matches], notes,
                      plain)
        pending: list[re.Match[str]] = []    # M_{12} = M_{21} = …: one right-hand side for both
        for k, match in enumerate(matches):
            stop = matches[k + 1].start() if k + 1 < len(matches) else span_end
            if k + 1 < len(matches) and not text[match.end():stop].strip():
                pending.append(match)
                continue
            end, breaks = _rhs_end(text, match.end(), stop, plain)
            chars = list(text[match.end():end])
            for at in breaks:
                chars[at - match.end()] = chars[at - match.end() + 1] = " "
            rhs = re.sub(r"\\(left|right)(?![A-Za-z])", "", _DROP.sub(" ", "".join(chars)))
            rhs = _TRAILING.sub("", re.split(r"(?<![<>\\])=", rhs)[-1]).strip()
            for each in [*pending, match]:
                line = _line(text, each.start())
                out += _classify(each, rhs, line, text, match.end(), notes, source)
            pending = []
    return out


def _classify(match: re.Match[str], rhs: str, line: int, text: str, offset: int,
              notes: list[str], source: str | None) -> list[_Entry]:
    """The entries one left-hand side gives."""
    groups = match.groupdict()
    written = " ".join(re.sub(r"\s*&?\s*=$", "", match.group(0)).split())
    if groups["cdq_i"]:
        return [_Entry("Cdq", (int(groups["cdq_i"]) - 1, 0), rhs, line, written=written)]
    if groups["mat"]:
        i = groups["i"] or groups["i2"] or groups["i3"]
        j = groups["j"] or groups["j2"] or groups["j3"]
        return [_Entry(groups["mat"], (int(i) - 1, int(j) - 1), rhs, line, written=written)]
    if groups["vec"]:
        return [_Entry("g", (int(groups["k"]) - 1, 0), rhs, line, written=written)]
    if groups["scalar"]:
        return [_Entry(groups["scalar"], (0, 0), rhs, line)]
    name = "Cdq" if groups["cdq"] else groups["whole"]
    quantity = {"G": "g"}.get(name, name)
    matrix = _MATRIX.match(rhs)
    if matrix is None:
        if _MOTION.search("= " + rhs):          # G(q) = \tau: a piece of the equation of motion
            notes.append(f"line {line}: {' '.join(match.group(0).split())} {rhs} is the "
                         "equation of motion, skipped: give G entry by entry or as a matrix")
            return []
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
    position = body_start
    cells: list[list[tuple[str, int]]] = []
    for row in rows:                         # (text, line) of each cell, in reading order
        cells.append([])
        for cell in (c.strip() for c in row.split("&")):
            at = text.find(cell, position) if cell else -1
            position = at + len(cell) if at >= 0 else position
            cells[-1].append((cell, _line(text, at) if at >= 0 else line))
    if matrix.group("t") and len({len(r) for r in cells}) == 1:   # ^T, ^\top, ^{\mathsf T}
        cells = [list(column) for column in zip(*cells, strict=True)]
    if quantity in ("g", "Cdq") and len(cells) == 1 and len(cells[0]) > 1:
        cells = [[c] for c in cells[0]]          # a row written where a column was meant
    width = {len(r) for r in cells}
    if len(width) != 1 or (quantity in ("M", "C") and width != {len(cells)}) or (
            quantity in ("g", "Cdq") and width != {1}):
        shape = f"{len(cells)} rows of {'/'.join(str(w) for w in sorted(width))} columns"
        raise InvalidFormula(f"wrong matrix size: {name} has {shape}; expected "
                             f"{'a square matrix' if quantity in ('M', 'C') else 'a column'}",
                             path=source, line=line, entry=name)
    return [_Entry(quantity, (i, j), cell, at) for i, row in enumerate(cells)
            for j, (cell, at) in enumerate(row)]
