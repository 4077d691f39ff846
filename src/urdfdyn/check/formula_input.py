"""A user's sympy formulas (objects or a ``.py`` file) -> :class:`~.formula_set.FormulaSet`.

A ``.py`` file defines any of ``M``, ``C`` or ``Cdq``, ``g`` (or ``G``), ``T``, ``V`` as sympy
expressions or Matrices (nested lists work too) in urdfdyn's names (``q1``, ``dq1``, ``m1``, ``l1``,
``r1``, ``I1``, ``g``; see :mod:`.formula_symbols`), or in its own names with a mapping
``SYMBOLS = {"theta1": "q1", "L1": "l1", ...}``. Functions of time work as well: ``q1(t)`` is
``q1`` and its time derivative is ``dq1`` (sympy.physics.mechanics' ``dynamicsymbols``). The file
runs in a fresh namespace (``runpy``); an error in it, or a ``sys.exit()`` (any code), names the
file and its line (Ctrl-C still interrupts).
"""

from __future__ import annotations

import os
import re
from typing import Any

from ..errors import InvalidFormula
from .formula_set import QUANTITIES, FormulaSet, Quantity
from .formula_symbols import Names, accepted_names, canonical_symbol, is_valid_name

__all__ = ["from_objects", "from_python_file"]

_ALIASES = {"G": "g", "C_dq": "Cdq"}
_NUMBERED = re.compile(r"^(dq|q|m|l|r|I)[0-9]+$")


def from_python_file(path: str | os.PathLike[str], n: int | None = None) -> FormulaSet:
    """Run the user's ``.py`` file and read its formulas.

    Args:
        path: the file.
        n: the number of joints (from the URDF), or ``None`` to take it from the formulas.

    Raises:
        InvalidFormula: the file cannot be read or run (names the file and line), defines none of
            the quantities, or uses unknown symbols or wrong sizes.
    """
    import runpy
    import traceback

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InvalidFormula("no such file (expected a .py file defining M, C or Cdq, g, T, V)",
                             path=path)
    try:
        namespace = runpy.run_path(path, run_name="__urdfdyn_formula__")
    except SyntaxError as exc:
        raise InvalidFormula(f"syntax error: {exc.msg}", path=path, line=exc.lineno) from None
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # the user's code raised or exited: say where, no traceback
        frames = [f for f in traceback.extract_tb(exc.__traceback__)
                  if os.path.abspath(f.filename) == os.path.abspath(path)]
        line = frames[-1].lineno if frames else None
        what = f"running it raised {type(exc).__name__}: {exc}"
        if isinstance(exc, SystemExit):   # sys.exit(0) would otherwise end urdfdyn silently
            what = (f"it called sys.exit({exc.code!r}) (SystemExit) while being run; a "
                    "formula file must define M, C, g, … and not exit the program")
        raise InvalidFormula(what, path=path, line=line) from exc
    import sympy

    given = {}
    for key, value in namespace.items():
        name = _ALIASES.get(key, key)
        if key == "g" and isinstance(value, sympy.Symbol):
            continue      # the gravity constant g, not the vector (that one may be G)
        if name in QUANTITIES:
            if name in given:
                raise InvalidFormula(f"defines both {name} and {key}: give the gravity vector "
                                     "once (g or G)", path=path)
            given[name] = value
    if not given:
        raise InvalidFormula("defines none of M, C, Cdq, g (or G), T, V", path=path)
    symbols = namespace.get("SYMBOLS")
    if symbols is not None and not isinstance(symbols, dict):
        raise InvalidFormula(f"SYMBOLS must be a dict from your names to urdfdyn's, got "
                             f"{type(symbols).__name__}", path=path)
    return from_objects(given, symbols=symbols, n=n, source=path)


def from_objects(given: dict[str, Any], *, symbols: dict[str, str] | None = None,
                 n: int | None = None, source: str | None = None) -> FormulaSet:
    """Convert sympy objects (``{"M": Matrix, "g": [...], "T": expr}``) to a FormulaSet.

    Args:
        given: quantity name (one of ``M, C, Cdq, g, T, V``) -> sympy Matrix, nested list or
            expression; ``None`` values are skipped.
        symbols: the user's symbol names -> urdfdyn's (``{"theta1": "q1"}``).
        n: the number of joints, or ``None`` to take it from the sizes of M, C, Cdq, g.
        source: the file they came from (for messages).

    Raises:
        InvalidFormula: an unknown quantity or symbol, a non-symbolic value, or a wrong size.
    """
    import sympy

    names = Names()
    mapping = {str(k): str(v) for k, v in (symbols or {}).items()}
    for user, canonical in mapping.items():
        if not is_valid_name(canonical, n):
            raise InvalidFormula(f"SYMBOLS maps {user!r} to {canonical!r}, which is not a urdfdyn "
                                 f"name; accepted: {accepted_names(n)}", path=source)
    matrices: dict[str, Any] = {}
    for name, value in given.items():
        if value is None:
            continue
        if name not in QUANTITIES:
            raise InvalidFormula(f"unknown quantity {name!r}; choose from {', '.join(QUANTITIES)}",
                                 path=source)
        try:
            matrix = sympy.Matrix(value) if not isinstance(value, sympy.Expr) or \
                isinstance(value, sympy.MatrixBase) else sympy.Matrix([[value]])
        except (TypeError, ValueError, sympy.SympifyError) as exc:
            raise InvalidFormula(f"{name} is not a sympy expression or Matrix "
                                 f"({type(value).__name__}: {exc})", path=source) from None
        matrices[name] = matrix
    n = _size(matrices, n, source)
    quantities = {}
    for name in QUANTITIES:
        if name not in matrices:
            continue
        matrix = matrices[name]
        quantity = Quantity(name, _shape(name, n))
        for i in range(matrix.rows):
            for j in range(matrix.cols):
                label = quantity.label((i, j))
                quantity.entries[(i, j)] = _to_canonical(matrix[i, j], mapping, names, n, label,
                                                         source)
        quantities[name] = quantity
    return FormulaSet(quantities, names, source=source, n=n)


def _shape(name: str, n: int) -> tuple[int, int]:
    if name in ("M", "C"):
        return (n, n)
    return (n, 1) if name in ("Cdq", "g") else (1, 1)


def _size(matrices: dict[str, Any], n: int | None, source: str | None) -> int:
    """The number of joints, checked against every matrix's size."""
    for name in ("M", "C", "Cdq", "g"):
        if name not in matrices:
            continue
        matrix = matrices[name]
        if name in ("Cdq", "g") and matrix.rows == 1 and matrix.cols > 1:
            matrix = matrices[name] = matrix.T       # a row given where a column was meant
        rows, cols = matrix.shape
        square = name in ("M", "C")
        size = rows if (cols == rows if square else cols == 1) else None
        if size is None or (n is not None and size != n):
            want = f"{n}×{n}" if square else f"{n}×1"
            want = want if n is not None else ("square" if square else "a column")
            raise InvalidFormula(f"wrong matrix size: {name} is {rows}×{cols}, expected {want}"
                                 + (f" (the robot has {n} joints)" if n is not None else ""),
                                 path=source, entry=name)
        n = size
    for name in ("T", "V"):
        if name in matrices and matrices[name].shape != (1, 1):
            raise InvalidFormula(f"{name} must be one expression, got a "
                                 f"{matrices[name].rows}×{matrices[name].cols} matrix",
                                 path=source, entry=name)
    if n is None:
        n = _largest_index(matrices)
    return n


def _largest_index(matrices: dict[str, Any]) -> int:
    from .formula_symbols import split_name

    largest = 1
    for matrix in matrices.values():
        for symbol in matrix.free_symbols:
            parts = split_name(str(symbol))
            if parts is not None:
                largest = max(largest, parts[1])
    return largest


def _to_canonical(expr: Any, mapping: dict[str, str], names: Names, n: int, label: str,
                  source: str | None) -> Any:
    """``expr`` with the user's symbols replaced by urdfdyn's (functions of t included)."""
    import sympy
    from sympy.core.function import AppliedUndef

    try:
        expr = sympy.sympify(expr)
    except sympy.SympifyError as exc:
        raise InvalidFormula(f"{label} is not a sympy expression: {exc}", path=source,
                             entry=label) from None
    replace: dict[Any, Any] = {}
    unknown: list[str] = []
    for derivative in expr.atoms(sympy.Derivative):
        inner = derivative.expr
        name = mapping.get(str(inner.func), str(inner.func)) if isinstance(inner, AppliedUndef) \
            else None
        if name is None or not name.startswith("q") or derivative.derivative_count != 1:
            unknown.append(str(derivative))
            continue
        names.saw("d" + name, f"d{inner.func}/dt")
        replace[derivative] = canonical_symbol("d" + name)
    for function in expr.atoms(AppliedUndef):
        name = mapping.get(str(function.func), str(function.func))
        if is_valid_name(name, n) and name.startswith("q"):
            names.saw(name, str(function.func))
            replace[function] = canonical_symbol(name)
        else:
            unknown.append(str(function))
    expr = expr.xreplace({d: v for d, v in replace.items() if isinstance(d, sympy.Derivative)})
    expr = expr.xreplace(replace)
    time_symbols = {s for s in expr.free_symbols if str(s) == "t"} if replace else set()
    symbol_map = {}
    for symbol in expr.free_symbols - time_symbols:
        user = str(symbol)
        name = mapping.get(user, user)
        if is_valid_name(name, n):
            names.saw(name, user)
            symbol_map[symbol] = canonical_symbol(name)
        else:
            unknown.append(user)
    if unknown:
        numbered = any(_NUMBERED.match(mapping.get(u, u)) for u in unknown)  # q0, m3 of 2 links
        hint = f" (indices are 1-based: 1..{n})" if numbered else ""
        raise InvalidFormula(f"{label}: unknown symbol(s) {', '.join(sorted(set(unknown)))}"
                             f"{hint}; accepted: {accepted_names(n)} (or map yours with "
                             "SYMBOLS = {'theta1': 'q1', ...})", path=source, entry=label)
    return expr.xreplace(symbol_map)
