"""xacro files expanded in-process: :func:`expand_xacro`, :func:`read_xacro`.

The expansion is the ROS ``xacro`` package's own (the PyPI package ``xacro``, the upstream of
ROS's ``xacro`` command), run in this process with urdfdyn's rules around it:

* ``$(find pkg)`` is resolved like ``package://pkg`` in a URDF: in the ``--package-dir`` folders,
  then in the folders above the xacro file (see :func:`urdfdyn.model.meshes.package_dirs_for`);
  no ROS installation is needed or consulted.
* every file xacro reads (the file itself and each ``<xacro:include>``) is screened like a URDF:
  a regular file, UTF-8 or ASCII, at most :data:`~urdfdyn.model.urdf_text.MAX_URDF_BYTES`, no
  DOCTYPE or entity declaration.
* an error of the expansion (an undefined property, a missing include, an unknown macro or a bad
  macro call, an undefined ``$(arg)``, malformed XML) is one :class:`~urdfdyn.errors.InvalidUrdf`
  line naming the xacro file and its line; a ``--xacro-arg`` that no file declares or uses is an
  error too (xacro itself ignores it).
* what xacro prints (warnings) is kept as messages, never printed.

xacro evaluates the Python expressions written in ``${...}`` and ``$(eval ...)``: a xacro file is
a program. xacro evaluates ``${...}`` without Python's builtins (it offers a short list: math,
``len``, ``str``, ``range``...) and refuses names with ``__``; it evaluates ``$(eval ...)`` with
all of Python's builtins (``open``, ``exec``...), so such a file could run any code. urdfdyn
evaluates ``$(eval ...)`` with the same short list as ``${...}``. That narrows what a file can do;
it is not a sandbox: ``xacro.load_yaml`` still reads a YAML file, ``$(env NAME)`` an environment
variable. Expand only xacro files you would run ``xacro`` on.

The expanded text is what ``xacro FILE`` prints (plus a one-line comment naming the source and the
arguments); :func:`read_xacro` screens and parses it like any URDF, naming it ``"FILE
(expanded)"`` so every message with a line number says that the line is in the expanded text
(``urdfdyn expand FILE -o FILE.urdf`` writes that text).

xacro keeps its state in module globals (the file and macro stacks, the arguments); while it
runs, urdfdyn holds a lock and sets them, and puts everything back afterwards.
"""

from __future__ import annotations

import builtins
import os
import re
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from ..errors import InvalidInput, InvalidUrdf
from .urdf_text import MAX_URDF_BYTES, UrdfText, parse_urdf_text, screen_text

__all__ = ["XacroExpansion", "expand_xacro", "read_xacro", "parse_xacro_args", "wants_xacro",
           "expanded_name"]

_LOCK = threading.RLock()
_ARG_FORM = "NAME:=VALUE (e.g. prefix:=left_)"
_NAME = re.compile(r"^[A-Za-z_][\w.-]*$")
_SAFE_BUILTINS = ("abs", "all", "any", "bool", "dict", "divmod", "enumerate", "filter", "float",
                  "int", "len", "list", "map", "max", "min", "range", "repr", "reversed", "round",
                  "set", "sorted", "str", "sum", "tuple", "zip")
"""Builtins ``$(eval ...)`` may use (xacro's ``${...}`` list, without ``type`` and ``vars``)."""


def expanded_name(shown: str) -> str:
    """The name messages give the expanded text of xacro file ``shown``: ``"FILE (expanded)"``."""
    return f"{shown} (expanded)"


@dataclass(frozen=True)
class XacroExpansion:
    """A xacro file, expanded.

    Attributes:
        text: the URDF text (what ``xacro FILE`` prints, after a one-line comment).
        source: the xacro file as given.
        name: what messages call the text, ``"FILE (expanded)"``; line numbers refer to ``text``.
        args: the xacro arguments given (name -> value).
        files: every file read (the xacro file, then its includes), absolute paths.
        messages: what xacro printed (warnings), one a line.
    """

    text: str
    source: str
    name: str
    args: dict[str, str]
    files: tuple[str, ...]
    messages: tuple[str, ...] = ()


def parse_xacro_args(xacro_args) -> dict[str, str]:
    """xacro arguments as a dict: from a mapping, or from ``["NAME:=VALUE", ...]``.

    Raises:
        InvalidInput: an item not of the form ``NAME:=VALUE``, a bad name, or a name given twice.
    """
    if xacro_args is None:
        return {}
    if isinstance(xacro_args, Mapping):
        items = [(str(k), v) for k, v in xacro_args.items()]
    else:
        if isinstance(xacro_args, str):
            xacro_args = [xacro_args]
        items = []
        for item in xacro_args:
            if not isinstance(item, str) or ":=" not in item:
                raise InvalidInput(f"--xacro-arg {item!r}: expected {_ARG_FORM}")
            name, _, value = item.partition(":=")
            if name.strip() != name:
                raise InvalidInput(f"--xacro-arg {item!r}: no space before ':=' (expected "
                                   f"{_ARG_FORM})")
            items.append((name, value))
    out: dict[str, str] = {}
    for name, value in items:
        if not _NAME.match(name):
            raise InvalidInput(f"--xacro-arg {name!r}: a xacro argument name is letters, digits "
                               f"and _ (not starting with a digit); expected {_ARG_FORM}")
        if not isinstance(value, (str, int, float, bool)):
            raise InvalidInput(f"--xacro-arg {name}: its value must be text or a number, got "
                               f"{type(value).__name__}")
        if name in out:
            raise InvalidInput(f"--xacro-arg {name} is given twice; give each argument once")
        out[name] = str(value).lower() if isinstance(value, bool) else str(value)
    return out


def wants_xacro(source, xacro: bool | None, xacro_args=None) -> bool:
    """Whether :func:`urdfdyn.load` reads ``source`` as a xacro file.

    ``xacro=None`` means: when the file name ends in ``.xacro``.

    Raises:
        InvalidInput: xacro arguments for a source that is not read as xacro.
    """
    if isinstance(source, (str, os.PathLike)):
        suffix = os.fspath(source).lower().endswith(".xacro")
    else:
        suffix = False
    use = suffix if xacro is None else bool(xacro)
    if xacro_args and not use:
        raise InvalidInput(f"xacro arguments (--xacro-arg) were given but {os.fspath(source)!r} "
                           "is not read as a xacro file; add --xacro (xacro=True) if it is one")
    return use


def read_xacro(source: str | os.PathLike, xacro_args=None, *,
               package_dirs=None) -> tuple[UrdfText, XacroExpansion]:
    """Expand the xacro file ``source`` and screen and parse the result like a URDF file.

    Returns:
        The screened URDF (named ``"FILE (expanded)"``; its ``path``'s folder is the xacro
        file's, so relative mesh paths resolve as in the xacro file) and the expansion.

    Raises:
        InvalidUrdf: see :func:`expand_xacro`, then any problem of
            :func:`~urdfdyn.model.urdf_text.parse_urdf_text`, its line in the expanded text.
        InvalidInput: malformed xacro arguments.
    """
    expansion = expand_xacro(source, xacro_args, package_dirs=package_dirs)
    return parse_urdf_text(expansion.text, path=expansion.name), expansion


def expand_xacro(source: str | os.PathLike, xacro_args=None, *,
                 package_dirs=None) -> XacroExpansion:
    """Expand the xacro file ``source`` with arguments ``xacro_args``.

    Args:
        source: the xacro file.
        xacro_args: ``{"prefix": "left_"}`` or ``["prefix:=left_"]`` (see
            :func:`parse_xacro_args`).
        package_dirs: folders containing the packages of ``$(find pkg)`` (the folders above the
            xacro file are searched after them).

    Raises:
        InvalidUrdf: a file that cannot be read or fails the screen, or an error of the expansion
            (named by file and line; see the module docstring).
        InvalidInput: malformed xacro arguments, or one that no file declares or uses.
    """
    from .._util.inputs import read_regular
    from .meshes import package_dirs_for

    args = parse_xacro_args(xacro_args)
    shown = os.fspath(source)
    path = os.path.abspath(shown)
    data = read_regular(path, limit=MAX_URDF_BYTES, what="a xacro file", error=InvalidUrdf,
                        shown=shown)
    texts = {path: screen_text(data, path=shown, what="a xacro file")}
    dirs = package_dirs_for(path, package_dirs)
    located: InvalidUrdf | None = None
    with _session(dirs, texts, shown) as run:
        try:
            doc = run.xacro.parse(texts[path])
            run.xacro.process_doc(doc, mappings=dict(args))
        except Exception as exc:  # xacro raises XacroException, ExpatError, or its own bugs
            located = _locate(exc, run.xacro, texts, shown)
    if located is not None:
        raise located from None
    _check_args_used(args, texts, shown)
    comment = doc.createComment(_banner(shown, args))
    doc.insertBefore(comment, doc.documentElement)
    text = doc.toprettyxml(indent="  ")
    return XacroExpansion(text=text, source=shown, name=expanded_name(shown), args=args,
                          files=tuple(texts), messages=run.messages)


def _banner(shown: str, args: dict[str, str]) -> str:
    given = " ".join(f"{k}:={v}" for k, v in args.items())
    words = f" expanded by urdfdyn from {os.path.basename(shown)}" + (f" with {given}" if given
                                                                      else "") + " "
    return re.sub(r"-+", "-", words)   # "--" cannot be in an XML comment


def _check_args_used(args: dict[str, str], texts: dict[str, str], shown: str) -> None:
    """Refuse an argument that no file declares (``<xacro:arg>``) or uses (``$(arg NAME)``)."""
    known: set[str] = set()
    for text in texts.values():
        known.update(re.findall(r"<\s*xacro:arg\b[^>]*?\bname\s*=\s*[\"']([^\"']+)", text))
        known.update(re.findall(r"\$\(\s*arg\s+([^)\s]+)", text))
        known.update(re.findall(r"\barg\(\s*[\"']([^\"']+)", text))
    unknown = [n for n in args if n not in known]
    if unknown:
        declared = ", ".join(sorted(known)) or "none"
        raise InvalidInput(f"--xacro-arg {unknown[0]}: {shown} (and its includes) declare no "
                           f"such xacro argument (they declare: {declared})")


def _shown_path(path: str | None, main: str, shown: str) -> str:
    """A file for messages: the main file as the user wrote it, others relative when below ."""
    if path is None:
        return shown
    if os.path.abspath(path) == main:
        return shown
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def _locate(exc: Exception, xacro, texts: dict[str, str], shown: str) -> InvalidUrdf:
    """One-line InvalidUrdf for a failed expansion, naming the file and line where it happened."""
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
    else:
        message = " ".join(str(exc).split()) or type(exc).__name__
    needles, macro_first = _needles(exc, inner, message)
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
        message += f" (in macro {name!r})"
    return InvalidUrdf(f"xacro: {message}", path=_shown_path(where, main, shown), line=line)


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


@dataclass
class _Run:
    """A xacro run: the module while it runs, what it printed once done."""

    xacro: Any
    messages: tuple[str, ...] = ()


@contextmanager
def _session(dirs: list[str], texts: dict[str, str], shown: str) -> Iterator[_Run]:
    """Run xacro with urdfdyn's rules (see the module docstring); restore its globals after."""
    try:
        import xacro
        from xacro import substitution_args as sa
    except ImportError as exc:   # a broken install: the package is a dependency
        raise InvalidUrdf(f"the xacro package is not importable ({exc}); reinstall urdfdyn "
                          "(`pip install urdfdyn` installs it)", path=shown) from None
    from .._util.capture import capture_stderr

    main = next(iter(texts))
    original_parse = xacro.parse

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
        if inp is None:   # an include: screened as the main file was
            target = os.path.abspath(os.path.join(xacro.root_dir, filename))
            try:
                texts[target] = _read_include(target, _shown_path(target, main, shown))
            except InvalidUrdf as exc:
                xacro.filestack.pop()   # as xacro does: reported in the including file
                raise xacro.XacroException(exc.args[0]) from None
            inp = texts[target]
        return original_parse(inp, filename)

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

    names = ("filestack", "macrostack", "all_includes", "root_dir", "verbosity", "parse")
    run = _Run(xacro)
    with _LOCK:
        saved = {n: getattr(xacro, n) for n in names}
        saved_sa = (sa._eval_find, sa._eval_dict.get("find"), sa._eval)
        saved_args = dict(xacro.substitution_args_context)
        with capture_stderr() as captured:
            try:
                xacro.init_stacks(main)
                xacro.all_includes, xacro.root_dir, xacro.verbosity = [], os.curdir, 1
                xacro.parse = parse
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
        run.messages = captured.messages


def _read_include(target: str, shown: str) -> str:
    from .._util.inputs import read_regular

    data = read_regular(target, limit=MAX_URDF_BYTES, what="a xacro include",
                        error=InvalidUrdf, shown=shown)
    return screen_text(data, path=shown, what="a xacro file")
