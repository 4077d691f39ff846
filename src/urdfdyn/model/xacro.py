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
* the expansion is bounded while it runs (:data:`~urdfdyn.model.limits.MAX_XACRO_ELEMENTS`
  elements created, :data:`~urdfdyn.model.limits.MAX_XACRO_TEXT_BYTES` of evaluated text), and its
  text by :data:`~urdfdyn.model.urdf_text.MAX_URDF_BYTES`: over a limit, one InvalidUrdf line names
  the file, the limit and the macro being instantiated (nested macros multiply: ten lines can ask
  for millions of links, and xacro's time grows faster than the size).
* macros nested deeper than Python's recursion limit allows (a recursive macro ~245 calls deep,
  the same depth as the ``xacro`` command) are one InvalidUrdf line naming the macro and its
  recursive call's line. urdfdyn does not raise the limit: it is process-wide in every Python
  version, so raising it "for the duration" would change it for every other thread meanwhile.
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

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import cast

from ..errors import InvalidInput, InvalidUrdf
from .urdf_text import MAX_URDF_BYTES, UrdfText, parse_urdf_text, screen_text

__all__ = ["XacroExpansion", "expand_xacro", "read_xacro", "parse_xacro_args", "wants_xacro",
           "expanded_name"]

_ARG_FORM = "NAME:=VALUE (e.g. prefix:=left_)"
_NAME = re.compile(r"^[A-Za-z_][\w.-]*$")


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
    """The xacro arguments as a dict: from a mapping, or from ``["NAME:=VALUE", ...]``.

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


def read_xacro(source: str | os.PathLike | None, xacro_args=None, *, package_dirs=None,
               text: str | bytes | None = None) -> tuple[UrdfText, XacroExpansion]:
    """Expand the xacro file ``source`` (or ``text``) and screen and parse it like a URDF file.

    Returns:
        The screened URDF (named ``"FILE (expanded)"``; its ``path``'s folder is the xacro
        file's, so relative mesh paths resolve as in the xacro file) and the expansion.

    Raises:
        InvalidUrdf: see :func:`expand_xacro`, then any problem of
            :func:`~urdfdyn.model.urdf_text.parse_urdf_text`, its line in the expanded text.
        InvalidInput: malformed xacro arguments.
    """
    expansion = expand_xacro(source, xacro_args, package_dirs=package_dirs, text=text)
    return parse_urdf_text(expansion.text, path=expansion.name), expansion


def expand_xacro(source: str | os.PathLike | None, xacro_args=None, *, package_dirs=None,
                 text: str | bytes | None = None) -> XacroExpansion:
    """Expand the xacro file ``source`` with arguments ``xacro_args``.

    Args:
        source: the xacro file (``None`` with ``text``).
        text: xacro text to expand instead of a file (its relative includes are relative to the
            current folder, and only ``package_dirs`` are searched for packages; messages call
            it ``"<string>"``).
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
    from ._xacro_run import locate, session  # only xacro input needs the expansion machinery
    from .meshes import package_dirs_for

    args = parse_xacro_args(xacro_args)
    if text is not None:
        shown, path = "<string>", os.path.join(os.getcwd(), "<string>")
        data = text.encode("utf-8") if isinstance(text, str) else text
        dirs = package_dirs_for(None, package_dirs)
    else:
        shown = os.fspath(cast(str, source))
        path = os.path.abspath(shown)
        data = read_regular(path, limit=MAX_URDF_BYTES, what="a xacro file", error=InvalidUrdf,
                            shown=shown)
        dirs = package_dirs_for(path, package_dirs)
    texts = {path: screen_text(data, path=shown, what="a xacro file")}
    located: InvalidUrdf | None = None
    with session(dirs, texts, shown) as run:
        try:
            doc = run.xacro.parse(texts[path])
            run.xacro.process_doc(doc, mappings=dict(args))
        except Exception as exc:  # xacro raises XacroException, ExpatError, or its own bugs
            located = locate(exc, run, texts, shown)
    if located is not None:
        raise located from None
    _check_args_used(args, texts, shown)
    comment = doc.createComment(_banner(shown, args))
    doc.insertBefore(comment, doc.documentElement)
    expanded = doc.toprettyxml(indent="  ")
    if len(expanded.encode("utf-8")) > MAX_URDF_BYTES:
        raise InvalidUrdf(f"xacro: {shown} expands to {len(expanded.encode('utf-8')):,} bytes, "
                          f"more than the {MAX_URDF_BYTES:,} accepted for a URDF", path=shown)
    files = tuple(f for f in texts if text is None or f != path)   # text: no file of its own
    return XacroExpansion(text=expanded, source=shown, name=expanded_name(shown), args=args,
                          files=files, messages=run.messages)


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
