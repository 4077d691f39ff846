r"""The LaTeX notation urdfdyn accepts for its symbols, and one right-hand side -> sympy.

Accepted (``i`` a joint/link number, 1-based, written ``_i`` or ``_{i}``):

=====================  ==========================================================================
urdfdyn                LaTeX
=====================  ==========================================================================
``qi`` (angle)         ``q_i``, ``\theta_i``, ``\vartheta_i`` (relative: θ2 is link 2 w.r.t. link 1)
``dqi`` (rate)         ``\dot{q}_i``, ``\dot q_i``, ``\dot{q_i}``, ``\dot\theta_i``,
                       ``\dot{\theta}_i``, ``\dot{\theta_i}`` (also with ``\vartheta``)
``mi`` (mass)          ``m_i``
``li`` (length)        ``l_i``, ``L_i``, ``\ell_i``
``ri`` (COM distance)  ``r_i``, ``r_{ci}``, ``l_{ci}``, ``L_{ci}``, ``\ell_{ci}``, ``l_{c,i}``,
                       ``l_{c_i}``
``Ii`` (COM inertia)   ``I_i``, ``J_i``, ``I_{ci}``, ``I_{c,i}``
``g`` (gravity)        ``g``
cos/sin shorthand      ``c_1 = \cos\theta_1``, ``s_{12} = \sin(\theta_1 + \theta_2)`` (one digit per
                       joint)
=====================  ==========================================================================

Functions: ``\cos``, ``\sin``, ``\tan`` with ``(…)``, ``{…}``, ``\left(…\right)`` or a single symbol
(``\cos\theta_2``), powers ``\cos^2\theta_1``; ``\frac``, ``\sqrt``, ``\cdot``, ``\times``, ``^``.
Each right-hand side is parsed with :func:`sympy.parsing.latex.parse_latex` (lark backend): every
symbol and every function call is first replaced by a placeholder and the products are made
explicit (``\cdot``), because the LaTeX grammar cannot tell ``m_1 (…)`` (a product) from a function
call, nor ``\cos(a) b`` from ``\cos(a·b)``; what lark then parses is plain arithmetic.
"""

from __future__ import annotations

import re
from typing import Any

from ..errors import InvalidFormula
from .formula_symbols import Names, accepted_names, canonical_symbol

__all__ = ["parse_rhs", "NOTATION"]

NOTATION = ("q_i/\\theta_i, \\dot{q}_i/\\dot\\theta_i, m_i, l_i/L_i/\\ell_i, "
            "r_i/l_{ci}/r_{ci}, I_i/J_i/I_{ci}, g, c_{12}/s_{12} shorthand")
"""The accepted LaTeX notation in one line (error messages)."""

_IDX = r"(?:_\{\s*(\d+)\s*\}|_(\d))"
_B = r"(?<![A-Za-z\\])"
_ANGLE = r"(?:(?<![A-Za-z\\])q|\\theta|\\vartheta)"
_LEN = r"(?:(?<![A-Za-z\\])[lL]|\\ell)"
_RULES: list[tuple[str, re.Pattern[str]]] = [
    ("dq", re.compile(rf"\\dot\s*\{{\s*{_ANGLE}\s*\}}\s*{_IDX}")),
    ("dq", re.compile(rf"\\dot\s*\{{\s*{_ANGLE}\s*{_IDX}\s*\}}")),
    ("dq", re.compile(rf"\\dot\s*{_ANGLE}(?![A-Za-z])\s*{_IDX}")),
    ("r", re.compile(rf"(?:{_LEN}|{_B}r)_\{{\s*c\s*,?\s*(\d+)\s*\}}()")),
    ("r", re.compile(rf"{_LEN}_\{{\s*c_\{{?\s*(\d+)\s*\}}?\s*\}}()")),
    ("r", re.compile(rf"{_B}r{_IDX}")),
    ("I", re.compile(rf"{_B}[IJ]_\{{\s*c\s*,?\s*(\d+)\s*\}}()")),
    ("I", re.compile(rf"{_B}[IJ]{_IDX}")),
    ("q", re.compile(rf"{_ANGLE}(?![A-Za-z]){_IDX}")),
    ("m", re.compile(rf"{_B}m{_IDX}")),
    ("l", re.compile(rf"{_LEN}(?![A-Za-z]){_IDX}")),
]
_SHORT = re.compile(rf"{_B}([cs])_(?:\{{\s*(\d+)\s*\}}|(\d))")
_GRAVITY = re.compile(rf"{_B}g(?![A-Za-z_])")
_TRIG = re.compile(r"\\(cos|sin|tan)(?![A-Za-z])\s*(?:\^\s*(\{\s*\d+\s*\}|\d))?\s*")
_PLACEHOLDER = re.compile(r"Z_\{[a-z]+\}")
_COMMAND = re.compile(r"\\([A-Za-z]+)(?:\s*\{[^{}]*\})?(?:_\{[^{}]*\}|_[A-Za-z0-9])?")
_ALLOWED_COMMANDS = {"cdot", "frac", "sqrt", "pi"}
# a superscript written before the subscript (l^2_{c2}, \dot\theta^2_1) moves after it
_SUPER_FIRST = re.compile(r"\^(\{[^{}]*\}|[A-Za-z0-9]|\\[A-Za-z]+)\s*(_(?:\{[^{}]*\}|[A-Za-z0-9]))")
_FONT = r"\\(?:mathrm|mathit|mathsf|mathbf|boldsymbol|bm)\s*\{\s*(\\[A-Za-z]+|[A-Za-z])\s*\}"
_CLEAN = [(re.compile(_FONT), r"\1"),                       # l_{\mathrm{c}2}: the letter stays
          (re.compile(r"\\(text|textrm|mathrm|mbox|label|tag)\s*\{[^{}]*\}"), " "),  # units, labels
          (re.compile(r"\\(left|right|big|Big|bigg|Bigg)(?![A-Za-z])"), ""),
          (re.compile(r"\\\{|\["), "("), (re.compile(r"\\\}|\]"), ")"),
          (re.compile(r"\\[dt]frac(?![A-Za-z])"), r"\\frac"),
          (re.compile(r"\\times(?![A-Za-z])"), r"\\cdot "),
          (re.compile(r"\\(quad|qquad)(?![A-Za-z])|\\[,;:! ]|~|&"), " ")]
_EXPLICIT = re.compile(r"(\}|\)|\d|\.)\s*(?=Z_\{|\(|\\frac|\\sqrt|\\pi)|"
                       r"(Z_\{[a-z]+\}|\))\s*(?=\d)")


def _token(k: int) -> str:
    letters = ""
    k += 26   # at least two letters
    while k:
        k, rest = divmod(k, 26)
        letters = "abcdefghijklmnopqrstuvwxyz"[rest] + letters
    return f"Z_{{{letters}}}"


def parse_rhs(text: str, n: int, names: Names) -> Any:
    r"""One right-hand side in LaTeX -> a sympy expression in urdfdyn's symbols.

    Args:
        text: the LaTeX (no ``=``), e.g. ``m_2 L_1 \frac{L_2}{2}\cos\theta_2``.
        n: the number of joints (indices above it are unknown symbols).
        names: records the notation used for each symbol (for reports).

    Raises:
        InvalidFormula: unknown symbols or commands (named, with the accepted notation) or a parse
            error (with the lark message); without file or line (the caller adds them).
    """
    import sympy

    if _PLACEHOLDER.search(text):
        raise InvalidFormula("Z_{...} with a letter subscript is reserved; rename it")
    table: dict[str, Any] = {}

    def place(value: Any) -> str:
        token = _token(len(table))
        table[token] = value
        return f" {token} "

    for text_rule in _CLEAN:
        text = text_rule[0].sub(text_rule[1], text)
    for _ in range(text.count("^")):
        text, swapped = _SUPER_FIRST.subn(r"\2^\1", text)
        if not swapped:
            break
    for stem, rule in _RULES:
        def symbol(match: re.Match[str], stem: str = stem) -> str:
            index = int(next(x for x in match.groups() if x))
            if not 1 <= index <= n:
                return match.group(0).replace("_", "\0")   # left for the unknown-symbol check
            names.saw(f"{stem}{index}", " ".join(match.group(0).split()))
            return place(canonical_symbol(f"{stem}{index}"))
        text = rule.sub(symbol, text)

    def short(match: re.Match[str]) -> str:
        digits = match.group(2) or match.group(3)
        joints = [int(d) for d in digits]
        if not all(1 <= j <= n for j in joints):
            return match.group(0).replace("_", "\0")
        angle = sympy.Add(*(canonical_symbol(f"q{j}") for j in joints))
        names.shorthand.setdefault(" ".join(match.group(0).split()),
                                   f"{'cos' if match.group(1) == 'c' else 'sin'}("
                                   + " + ".join(f"q{j}" for j in joints) + ")")
        return place((sympy.cos if match.group(1) == "c" else sympy.sin)(angle))

    text = _SHORT.sub(short, text)
    if _GRAVITY.search(text):
        names.saw("g", "g")
        text = _GRAVITY.sub(lambda m: place(canonical_symbol("g")), text)
    text = text.replace("\0", "_")
    _check_leftovers(text, n)
    text = _functions(text, place, n)
    expr = _arith(text)
    for _ in range(len(table) + 1):   # placeholders inside function arguments: a few rounds
        expr = expr.xreplace({sympy.Symbol(k): v for k, v in table.items()})
        if not any(str(s).startswith("Z_") for s in expr.free_symbols):
            break
    return expr


def _check_leftovers(text: str, n: int) -> None:
    """Unknown commands or letters left after the symbols were replaced: name them."""
    rest = _PLACEHOLDER.sub(" ", text)
    unknown = []
    for match in _COMMAND.finditer(rest):
        if match.group(1) not in _ALLOWED_COMMANDS | {"cos", "sin", "tan"}:
            unknown.append("".join(match.group(0).split()))
    rest = _COMMAND.sub(" ", rest)
    unknown += re.findall(r"[A-Za-z](?:_\{[^}]*\}|_[A-Za-z0-9])?", rest)
    if unknown:
        seen = list(dict.fromkeys(unknown))
        numbered = any(re.search(r"_\{?\s*(?:c\s*,?\s*)?\d", u) for u in seen)  # m_0, l_{c3}
        hint = f" (indices are 1-based: 1..{n})" if numbered else ""
        raise InvalidFormula(f"unknown symbol(s) {', '.join(seen)}{hint}; accepted: {NOTATION} "
                             f"(urdfdyn's {accepted_names(n)})")


def _functions(text: str, place: Any, n: int) -> str:
    r"""Replace every ``\cos(…)``/``\sin``/``\tan`` call by a placeholder, innermost first."""
    import sympy

    funcs = {"cos": sympy.cos, "sin": sympy.sin, "tan": sympy.tan}
    for _ in range(text.count("\\")):
        calls = list(_TRIG.finditer(text))
        if not calls:
            return text
        match = calls[-1]                 # the last call has no call inside its argument
        start, end = match.end(), match.end()
        if start < len(text) and text[start] in "({":
            close = {"(": ")", "{": "}"}[text[start]]
            depth = 0
            for end in range(start, len(text)):
                depth += {text[start]: 1, close: -1}.get(text[end], 0)
                if depth == 0:
                    break
            if depth != 0:
                raise InvalidFormula(f"unbalanced {text[start]} after \\{match.group(1)}")
            argument, end = text[start + 1:end], end + 1
        else:
            token = re.match(r"(?:\d+(?:\.\d+)?\s*)?Z_\{[a-z]+\}|\d+(?:\.\d+)?", text[start:])
            if token is None:
                raise InvalidFormula(f"\\{match.group(1)} needs an argument: (…), {{…}} or "
                                     "a symbol")
            argument, end = token.group(0), start + token.end()
        value = funcs[match.group(1)](_arith(argument))
        power = match.group(2)
        if power:
            value = value ** int(power.strip("{} "))
        text = text[:match.start()] + place(value) + text[end:]
    return text


def _arith(text: str) -> Any:
    """Plain arithmetic of placeholders and numbers -> sympy, products made explicit."""
    import sympy
    from sympy.parsing.latex import parse_latex

    text = " ".join(text.split())
    for _ in range(3):    # adjacent factors -> explicit \cdot (overlapping matches: a few passes)
        text = _EXPLICIT.sub(lambda m: (m.group(1) or m.group(2)) + r" \cdot ", text)
    text = re.sub(r"(Z_\{[a-z]+\})\s+(?=Z_\{)", r"\1 \\cdot ", text)
    if not text.strip():
        raise InvalidFormula("empty right-hand side")
    try:
        expr = parse_latex(text, backend="lark")
    except Exception as exc:  # lark's own errors: keep their first line
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InvalidFormula(f"cannot parse: {first}") from None
    if not isinstance(expr, sympy.Basic):   # an ambiguous parse (a lark Tree of readings)
        readings = [c for c in getattr(expr, "children", []) if isinstance(c, sympy.Basic)]
        if not readings or any(sympy.expand(r - readings[0]) != 0 for r in readings[1:]):
            raise InvalidFormula("ambiguous: add \\cdot or parentheses")
        expr = readings[0]
    return expr
