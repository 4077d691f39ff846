"""How urdfdyn runs the xacro package: :func:`session` (its rules), :func:`locate` (errors).

Private to :mod:`urdfdyn.model.xacro`, whose docstring says what the rules are and why. The size
of the expansion is bounded while it runs, against
:data:`~urdfdyn.model.limits.MAX_XACRO_ELEMENTS` and
:data:`~urdfdyn.model.limits.MAX_XACRO_TEXT_BYTES`: xacro reads elements from files (counted as
``parse`` returns each file, the main one and every include) and creates them only by copying a
macro's body (counted as the macro is pushed on xacro's macro stack, a list urdfdyn gives it for
the run) or a block (``<xacro:insert_block>``, counted as xacro's ``replace_node`` puts it in
place); it creates text only by ``eval_text``. None of these hooks is on the path of xacro's
recursion, so a file nests macros as deep with urdfdyn as with the ``xacro`` command.
"""

from __future__ import annotations

import builtins
import contextlib
import io
import os
import re
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from ..errors import InvalidUrdf
from .limits import MAX_XACRO_ELEMENTS, MAX_XACRO_TEXT_BYTES
from .urdf_text import MAX_URDF_BYTES, screen_text

__all__ = ["session", "locate"]

_LOCK = threading.RLock()
_SAFE_BUILTINS = ("abs", "all", "any", "bool", "dict", "divmod", "enumerate", "filter", "float",
                  "int", "len", "list", "map", "max", "min", "range", "repr", "reversed", "round",
                  "set", "sorted", "str", "sum", "tuple", "zip")
"""Builtins ``$(eval ...)`` may use (xacro's ``${...}`` list, without ``type`` and ``vars``)."""


@dataclass
class _Run:
    """A xacro run: the module while it runs, what it printed once done."""

    xacro: Any
    messages: tuple[str, ...] = ()
    failed_text: str | None = None   # the outermost text whose evaluation failed
    elements: int = 0                # elements evaluated so far
    text_bytes: int = 0              # characters of text evaluated so far (outermost eval_text)
    depth: int = 0                   # eval_text calls in progress


@contextmanager
def session(dirs: list[str], texts: dict[str, str], shown: str) -> Iterator[_Run]:
    """Run xacro with urdfdyn's rules (:mod:`urdfdyn.model.xacro`); restore its globals after."""
    try:
        import xacro
        from xacro import substitution_args as sa
    except ImportError as exc:   # a broken install: the package is a dependency
        raise InvalidUrdf(f"the xacro package is not importable ({exc}); reinstall urdfdyn "
                          "(`pip install urdfdyn` installs it)", path=shown) from None
    from .._util.capture import capture_stderr

    main = next(iter(texts))
    original_parse, original_eval_text = xacro.parse, xacro.eval_text
    original_replace_node = xacro.replace_node
    sizes: dict[int, int] = {}   # id(macro) -> elements in its body
    run = _Run(xacro)

    def find(package: str) -> str:
        for d in dirs:
            if os.path.isdir(os.path.join(d, package)):
                return os.path.join(d, package)
            if os.path.basename(d) == package:
                return d
        more = " ..." if len(dirs) > 4 else ""
        raise InvalidUrdf(f"$(find {package}): package {package!r} is in none of the folders "
                          f"searched ({', '.join(dirs[:4])}{more}); give the folder that "
                          "holds it with --package-dir")

    def parse(inp, filename=None):
        target = os.path.abspath(os.path.join(xacro.root_dir, filename or ""))
        if inp is None and os.path.lexists(target):   # an include, screened as the main file
            texts[target] = _read_include(target, _shown_path(target, main, shown))
            inp = texts[target]
        doc = original_parse(inp, filename)   # a missing file: xacro's error, at the include
        if getattr(doc, "documentElement", None) is not None:   # a file read: its elements
            created(_count_elements(doc.documentElement), _macro_names(xacro),
                    _shown_path(target if filename else main, main, shown))
        return doc

    def created(count: int, names: list[str], reading: str | None = None) -> None:
        run.elements += count
        if run.elements > MAX_XACRO_ELEMENTS:
            raise _too_large(xacro, texts, shown, names, f"more than {MAX_XACRO_ELEMENTS:,} "
                             "elements (MAX_XACRO_ELEMENTS; the largest example-robot-data robot "
                             "has 4,083)", reading)

    def pushed(macro) -> None:   # xacro pushes a macro as it instantiates a copy of its body
        if id(macro) not in sizes:
            sizes[id(macro)] = _count_elements(macro.body)
        created(sizes[id(macro)], _macro_names(xacro) + [macro.body.getAttribute("name")])

    def replace_node(node, by, content_only=False):
        if by is not None and getattr(node, "tagName", "") == "xacro:insert_block":
            created(_count_elements(by), _macro_names(xacro))
        return original_replace_node(node, by, content_only)

    def eval_text(text, symbols):
        run.depth += 1
        try:
            result = original_eval_text(text, symbols)
        except Exception:
            if isinstance(text, str):   # outer calls overwrite: the attribute or text as written
                run.failed_text = text
            raise
        finally:
            run.depth -= 1
        if run.depth == 0 and isinstance(result, str):   # inner calls are part of the outer's
            run.text_bytes += len(result)
            if run.text_bytes > MAX_XACRO_TEXT_BYTES:
                raise _too_large(xacro, texts, shown, _macro_names(xacro),
                                 f"more than {MAX_XACRO_TEXT_BYTES:,} characters of evaluated "
                                 "text (MAX_XACRO_TEXT_BYTES, the size of the largest URDF file "
                                 "accepted)")
        return result

    def restricted_eval(s, context):
        if "__" in s:
            raise sa.SubstitutionException("$(eval ...) may not contain '__'")
        functions = {"arg": lambda name: sa.convert_value(sa._eval_arg(name, context["arg"]),
                                                          "auto"),
                     "dirname": lambda: sa._eval_dirname(context.get("filename"))}
        functions.update(sa._eval_dict)
        functions["find"] = find
        safe = {name: getattr(builtins, name) for name in _SAFE_BUILTINS}
        return str(eval(s, {"__builtins__": safe}, sa._DictWrapper(context["arg"], functions)))

    names = ("filestack", "macrostack", "all_includes", "root_dir", "verbosity", "parse",
             "eval_text", "replace_node")
    with _LOCK:
        saved = {n: getattr(xacro, n) for n in names}
        saved_sa = (sa._eval_find, sa._eval_dict.get("find"), sa._eval)
        saved_args = dict(xacro.substitution_args_context)
        said = io.StringIO()   # xacro prints through sys.stderr; C code (none expected) to fd 2
        with capture_stderr() as captured, contextlib.redirect_stderr(said):
            try:
                xacro.init_stacks(main)
                xacro.all_includes, xacro.root_dir, xacro.verbosity = [], os.curdir, 1
                xacro.parse, xacro.eval_text = parse, eval_text
                xacro.replace_node, xacro.macrostack = replace_node, _Stack(pushed)
                sa._eval_find, sa._eval_dict["find"], sa._eval = find, find, restricted_eval
                yield run
            finally:
                for n, value in saved.items():
                    setattr(xacro, n, value)
                sa._eval_find, sa._eval = saved_sa[0], saved_sa[2]
                if saved_sa[1] is None:
                    sa._eval_dict.pop("find", None)
                else:
                    sa._eval_dict["find"] = saved_sa[1]
                xacro.substitution_args_context.clear()
                xacro.substitution_args_context.update(saved_args)
        lines = [" ".join(line.split()) for line in said.getvalue().splitlines()]
        run.messages = tuple(line for line in lines if line) + captured.messages


class _Stack(list):
    """xacro's macro stack, calling ``pushed(macro)`` before each macro is pushed."""

    def __init__(self, pushed):
        super().__init__()
        self.pushed = pushed

    def append(self, macro) -> None:
        """Push ``macro`` (after ``pushed(macro)``, which raises over a size limit)."""
        self.pushed(macro)
        super().append(macro)


def _count_elements(node: Any) -> int:
    """Elements in the DOM tree of ``node`` (itself included), counted without recursion."""
    count, todo = 0, [node]
    while todo:
        current = todo.pop()
        if current.nodeType == current.ELEMENT_NODE:
            count += 1
        todo.extend(current.childNodes)
    return count


def _call_site(name: str, files: list[str], texts: dict[str, str]) -> tuple[str, int | None]:
    """The first file of ``files`` calling macro ``name`` (``<xacro:NAME ...>``), and its line."""
    call = re.compile(r"<\s*xacro:" + re.escape(name) + r"(?![\w.:-])")
    for f in dict.fromkeys(files):
        found = call.search(texts.get(os.path.abspath(f), ""))
        if found:
            return f, texts[os.path.abspath(f)].count("\n", 0, found.start()) + 1
    return files[0], None


def _macro_names(xacro: Any) -> list[str]:
    """The names of the macros being instantiated, outermost first."""
    return [m.body.getAttribute("name") for m in (xacro.macrostack or [])]


def _too_large(xacro: Any, texts: dict[str, str], shown: str, names: list[str],
               what: str, reading: str | None = None) -> InvalidUrdf:
    """The InvalidUrdf of an expansion over a size limit: the file, the limit, the macros.

    ``names`` are the macros being instantiated, outermost first (the line is the outermost's
    call); ``reading``, the file being read when the limit was passed.
    """
    main = next(iter(texts))
    files = [main] + [f for f in (xacro.filestack or []) if f] + list(texts)
    where, line = (_call_site(names[0], files, texts) if names else (files[-1], None))
    parts = [f"reading {reading}"] if reading is not None else []
    if names:
        chain = " > ".join(n for n in dict.fromkeys(names[:-1]) if n != names[-1])
        parts.append(f"instantiating macro {names[-1]!r}, {len(names)} calls deep"
                     + (f" (called from {chain})" if chain else ""))
    place = "stopped " + (" while ".join(parts) if parts else "outside any macro")
    return InvalidUrdf(f"xacro: {shown} expands to {what}, urdfdyn's limit for a xacro "
                       f"expansion: {place}; check the macros' recursion or split the file",
                       path=_shown_path(where, main, shown), line=line)


def _too_deep(xacro: Any, texts: dict[str, str], shown: str) -> InvalidUrdf:
    """The InvalidUrdf of an expansion that reached Python's recursion limit."""
    main = next(iter(texts))
    names = _macro_names(xacro)
    macros = list(xacro.macrostack or [])
    files = [f for f in (xacro.filestack or []) if f]
    limit = (f"{sys.getrecursionlimit()} Python frames; the xacro command stops at the same "
             "depth")
    if names:
        defined = [m.history[-1][-1] for m in reversed(macros) if m.history and m.history[-1]]
        where, line = _call_site(names[-1], [f for f in defined if f] + [main], texts)
        message = (f"macros nested deeper than Python's recursion limit allows ({len(names)} "
                   f"calls deep, instantiating macro {names[-1]!r}; {limit}): nest fewer levels, "
                   "e.g. a recursive macro that adds several links per call")
    elif len(files) > 2:
        where = files[-2]
        line = _line_of(texts.get(os.path.abspath(where), ""), [os.path.basename(files[-1])])
        message = (f"includes nested deeper than Python's recursion limit allows ({len(files)} "
                   f"files deep, {_shown_path(files[-1], main, shown)} included again and again; "
                   f"{limit}): an include that includes itself?")
    else:
        where, line = main, None
        message = f"elements nested deeper than Python's recursion limit allows ({limit})"
    return InvalidUrdf(f"xacro: {message}", path=_shown_path(where, main, shown), line=line)


def _recursion(exc: BaseException) -> bool:
    """Whether ``exc`` is (or wraps) Python's RecursionError."""
    seen = 0
    current: BaseException | None = exc
    while current is not None and seen < 8:
        if isinstance(current, RecursionError):
            return True
        inner = getattr(current, "exc", None)
        current = inner if isinstance(inner, BaseException) else current.__context__
        seen += 1
    return False


def _read_include(target: str, shown: str) -> str:
    from .._util.inputs import read_regular

    data = read_regular(target, limit=MAX_URDF_BYTES, what="a xacro include",
                        error=InvalidUrdf, shown=shown)
    return screen_text(data, path=shown, what="a xacro file")


def _shown_path(path: str | None, main: str, shown: str) -> str:
    """A file for messages: the main file as the user wrote it, others relative when below ."""
    if path is None:
        return shown
    if os.path.abspath(path) == main:
        return shown
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def locate(exc: Exception, run: _Run, texts: dict[str, str], shown: str) -> InvalidUrdf:
    """One-line InvalidUrdf for a failed expansion, naming the file and line where it happened.

    xacro's DOM keeps no line numbers: the line is the first in the file being read (or, for
    an error inside a macro, the macro's file) holding the text that failed (the attribute
    value or text being evaluated, the macro call, the include).
    """
    xacro = run.xacro
    if isinstance(exc, InvalidUrdf):   # an include failed the screen, or a size limit
        return exc
    if _recursion(exc):
        return _too_deep(xacro, texts, shown)
    main = next(iter(texts))
    files = [f for f in (xacro.filestack or []) if f]
    macros = list(xacro.macrostack or [])
    current = files[-1] if files else main
    lineno = getattr(exc, "lineno", None)
    if lineno is not None:   # expat: malformed XML of the file being parsed
        message = re.sub(r":? line \d+, column \d+$", "", str(exc))
        return InvalidUrdf(f"xacro: malformed XML: {message}",
                           path=_shown_path(current, main, shown), line=lineno)
    inner = getattr(exc, "exc", None)
    if isinstance(inner, InvalidUrdf):   # raised by urdfdyn's own $(find)
        message = inner.args[0]
    elif isinstance(inner, OSError) and getattr(inner, "filename", None):   # an include
        reason = (inner.strerror or type(inner).__name__).lower()
        message = f"cannot include {_shown_path(inner.filename, main, shown)}: {reason}"
    else:
        message = _one_line(exc, inner)
    needles, macro_first = _needles(exc, inner, message)
    if run.failed_text:
        needles.insert(0, run.failed_text)
    macro_files = [m.history[-1][-1] for m in reversed(macros) if m.history and m.history[-1]]
    order = (macro_files + files[::-1]) if macro_first else (files[::-1] + macro_files)
    where, line = current, None
    for candidate in dict.fromkeys(f for f in order + [main] if f):
        line = _line_of(texts.get(os.path.abspath(candidate), ""), needles)
        if line is not None:
            where = candidate
            break
    if macros:
        name = macros[-1].body.getAttribute("name")
        message += f" (instantiating macro {name!r})"
    return InvalidUrdf(f"xacro: {message}", path=_shown_path(where, main, shown), line=line)


def _one_line(exc: Exception, inner: Any) -> str:
    """The message of xacro's exception on one line, without the repetitions of its wrapping."""
    head = str(exc.args[0]) if exc.args and exc.args[0] is not None else ""
    head = re.sub(r"<class '(?:\w+\.)*(\w+)'>", r"\1", head)
    parts = [head]
    if inner is not None and str(inner) not in head:
        parts.append(str(inner))
    suffix = getattr(exc, "suffix", None)
    if suffix:
        parts.append(str(suffix))
    text = " ".join(" ".join(parts).split())
    return text or type(exc).__name__


def _needles(exc: Exception, inner: Any, message: str) -> tuple[list[str], bool]:
    """Texts to look for in the files to find the line, and whether macro bodies come first."""
    suffix = str(getattr(exc, "suffix", "") or "")
    found = re.search(r"when evaluating expression '(.*)'", suffix, re.DOTALL)
    if found:
        return ["${" + found.group(1) + "}", found.group(1)], True
    if type(inner).__name__ == "ArgException":
        return [f"$(arg {inner})", f"arg {inner}"], True
    found = re.search(r"unknown macro name: (\S+)", message)
    if found:
        return ["<" + found.group(1)], False
    found = re.search(r"package '([^']+)'", message)
    if found:
        return [f"$(find {found.group(1)})"], False
    if isinstance(inner, OSError) and getattr(inner, "filename", None):
        return [os.path.basename(inner.filename)], False
    macros = getattr(exc, "macros", None) or []
    if macros:   # a bad call: the call site
        return ["<xacro:" + macros[-1].body.getAttribute("name")], False
    return [], False


def _line_of(text: str, needles: list[str]) -> int | None:
    for needle in needles:
        if needle:
            at = text.find(needle)
            if at >= 0:
                return text.count("\n", 0, at) + 1
    return None
