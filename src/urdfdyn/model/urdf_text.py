"""Safe reading of URDF text.

Every URDF urdfdyn reads passes :func:`read_urdf` first: the text is screened (size, DOCTYPE and
entity declarations are refused, so XXE and "billion laughs" never reach a parser) and parsed
strictly with lxml, so malformed XML is reported with its line number instead of being silently
"recovered" (yourdfpy falls back to ``recover=True``, which drops elements; Pinocchio's parser
gives poor messages). Only text that passed here is handed to yourdfpy or Pinocchio.
"""

from __future__ import annotations

import io
import os
import re
from dataclasses import dataclass

from lxml import etree

from ..errors import InvalidUrdf

__all__ = ["UrdfText", "read_urdf", "parse_urdf_text", "MAX_URDF_BYTES"]

MAX_URDF_BYTES = 32 * 1024 * 1024
"""Largest URDF file accepted [bytes]; real robot descriptions are far smaller."""

_FORBIDDEN = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


@dataclass(frozen=True)
class UrdfText:
    """A screened, well-formed URDF.

    Attributes:
        text: the URDF as text.
        root: the parsed ``<robot>`` element (lxml, with source line numbers).
        path: absolute path of the file, or ``None`` for text given directly.
    """

    text: str
    root: etree._Element
    path: str | None

    @property
    def where(self) -> str:
        """The file name for messages ("<string>" for text)."""
        return self.path or "<string>"

    def line_of(self, tag: str, name: str) -> int | None:
        """Source line of the ``<tag name="...">`` element, if present."""
        for element in self.root.iter(tag):
            if element.get("name") == name:
                return element.sourceline
        return None

    def to_yourdfpy(self):
        """Parse into yourdfpy's data model (no scene graph, no meshes loaded).

        yourdfpy's own fallback to a recovering parser cannot trigger: the same bytes already
        parsed strictly here.
        """
        import yourdfpy
        try:
            return yourdfpy.URDF.load(io.BytesIO(self.text.encode("utf-8")),
                                      build_scene_graph=False, load_meshes=False,
                                      build_collision_scene_graph=False,
                                      load_collision_meshes=False)
        except Exception as exc:  # yourdfpy raises bare KeyError/ValueError on missing attributes
            raise InvalidUrdf(f"yourdfpy cannot read this URDF: {type(exc).__name__}: {exc}",
                              path=self.path) from exc


def parse_urdf_text(data: bytes | str, *, path: str | None = None) -> UrdfText:
    """Screen and strictly parse URDF ``data``.

    Raises:
        InvalidUrdf: oversized, a DOCTYPE or entity declaration, malformed XML (with its line), or a
            root element other than ``<robot>``.
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    if len(data) > MAX_URDF_BYTES:
        raise InvalidUrdf(f"file is {len(data)} bytes, more than the {MAX_URDF_BYTES} accepted",
                          path=path)
    match = _FORBIDDEN.search(data)
    if match:
        line = data.count(b"\n", 0, match.start()) + 1
        kind = match.group(1).decode().upper()
        raise InvalidUrdf(f"a <!{kind}> declaration is not allowed in a URDF (entities can read "
                          "files or expand without bound); remove it", path=path, line=line)
    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False,
                             remove_comments=True, load_dtd=False, recover=False)
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        err_line = exc.lineno if exc.lineno else None
        message = exc.msg if hasattr(exc, "msg") and exc.msg else str(exc)
        message = re.sub(r",? line \d+, column \d+$", "", message)
        raise InvalidUrdf(f"malformed XML: {message}", path=path, line=err_line) from None
    if root is None or not isinstance(root.tag, str) or root.tag != "robot":
        tag = getattr(root, "tag", None)
        raise InvalidUrdf(f"the root element must be <robot>, got <{tag}>", path=path,
                          line=getattr(root, "sourceline", None))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidUrdf(f"not UTF-8 text: {exc}", path=path) from None
    return UrdfText(text=text, root=root, path=path)


def read_urdf(source: str | os.PathLike) -> UrdfText:
    """Read, screen and strictly parse the URDF file ``source``.

    Raises:
        InvalidUrdf: missing or unreadable file, not a regular file (a FIFO, device, directory
            or socket), or any problem of :func:`parse_urdf_text`.
    """
    from .._util.inputs import read_regular

    path = os.path.abspath(os.fspath(source))
    shown = os.fspath(source)
    # a FIFO, device, directory or socket is refused before it is opened (never blocks)
    data = read_regular(path, limit=MAX_URDF_BYTES, what="a URDF file", error=InvalidUrdf,
                        shown=shown)
    result = parse_urdf_text(data, path=shown)
    return result
