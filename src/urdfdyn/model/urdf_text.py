"""Safe reading of URDF text.

Every URDF urdfdyn reads passes :func:`read_urdf` first: the text is screened (size, DOCTYPE and
entity declarations are refused, so XXE and "billion laughs" never reach a parser) and parsed
strictly with lxml, so malformed XML is reported with its line number instead of being silently
"recovered" (yourdfpy falls back to ``recover=True``, which drops elements; Pinocchio's parser
gives poor messages). Only text that passed here is handed to yourdfpy or Pinocchio. A xacro
file is refused here with how to expand it; :mod:`urdfdyn.model.xacro` expands it (each file it
reads passes :func:`screen_text`) and hands the expanded text back to :func:`parse_urdf_text`.
"""

from __future__ import annotations

import io
import os
import re
from dataclasses import dataclass, field

from lxml import etree

from ..errors import InvalidUrdf

__all__ = ["UrdfText", "read_urdf", "parse_urdf_text", "screen_text", "raw_whitespace_values",
           "MAX_URDF_BYTES", "XACRO_MESSAGE"]

MAX_URDF_BYTES = 32 * 1024 * 1024
"""Largest URDF file accepted [bytes]; real robot descriptions are far smaller."""

_FORBIDDEN = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)
_UNPARSED = re.compile(r"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>", re.DOTALL)
_TAG = re.compile(r"<[A-Za-z_][^<>]*>")
_ATTR = re.compile(r"""([\w:.-]+)\s*=\s*(?:"([^"]*)"|'([^']*)')""")
_SPACED_VALUE = re.compile(r"""=\s*(?:"[^"<]*[\t\n\r][^"<]*"|'[^'<]*[\t\n\r][^'<]*')""")
_REF = re.compile(r"&(#[0-9]+|#x[0-9a-fA-F]+|lt|gt|amp|quot|apos);")
_NAMED = {"lt": "<", "gt": ">", "amp": "&", "quot": '"', "apos": "'"}
_ENCODING = re.compile(rb"""^(?:\xef\xbb\xbf)?\s*<\?xml[^>]*?\bencoding\s*=\s*["']([^"']*)["']""")
_ACCEPTED_ENCODINGS = ("utf-8", "utf8", "ascii", "us-ascii")
_BOMS = {b"\xff\xfe\x00\x00": "UTF-32", b"\x00\x00\xfe\xff": "UTF-32", b"\xff\xfe": "UTF-16",
         b"\xfe\xff": "UTF-16", b"+/v": "UTF-7"}
XACRO_MESSAGE = ("this is a xacro file: expand it first: give --xacro (Python: "
                 "`load(..., xacro=True)`) to expand it in-process, or write the URDF with "
                 "`urdfdyn expand my.urdf.xacro -o my.urdf` (as `xacro my.urdf.xacro > my.urdf` "
                 "does)")


def _decode_refs(text: str) -> str:
    def one(match: re.Match[str]) -> str:
        ref = match.group(1)
        if ref.startswith("#x"):
            return chr(int(ref[2:], 16))
        if ref.startswith("#"):
            return chr(int(ref[1:]))
        return _NAMED[ref]
    return _REF.sub(one, text)


def raw_whitespace_values(text: str) -> dict[tuple[str, str], str]:
    """Attribute values holding a literal tab, newline or carriage return.

    Args:
        text: well-formed XML text.

    Returns:
        ``{(attribute name, value as lxml reads it): value as urdfdom reads it}``, for the
        values where the two differ (lxml normalises each such character to a space).
    """
    out: dict[tuple[str, str], str] = {}
    if not _SPACED_VALUE.search(text):   # fast path: no quoted value holds such a character
        return out
    for tag in _TAG.finditer(_UNPARSED.sub("", text)):
        for match in _ATTR.finditer(tag.group(0)):
            raw = match.group(2) if match.group(2) is not None else match.group(3)
            if not any(c in raw for c in "\t\n\r"):
                continue
            raw = raw.replace("\r\n", "\n")
            normalised = _decode_refs(re.sub(r"[\t\n\r]", " ", raw))
            out[(match.group(1), normalised)] = _decode_refs(raw)
    return out


def _check_encoding(data: bytes, path: str | None) -> str:
    """The text of ``data`` when it is UTF-8 (or ASCII); otherwise InvalidUrdf."""
    for bom, name in _BOMS.items():
        if data.startswith(bom):
            raise InvalidUrdf(f"the file is {name} (byte-order mark); urdfdyn reads UTF-8 or ASCII "
                              "URDFs only: convert it (e.g. `iconv -t UTF-8`)", path=path, line=1)
    match = _ENCODING.match(data)
    if match and match.group(1).decode("ascii", "replace").lower() not in _ACCEPTED_ENCODINGS:
        declared = match.group(1).decode("ascii", "replace")
        raise InvalidUrdf(f"the XML declaration says encoding={declared!r}; urdfdyn reads UTF-8 "
                          "or ASCII URDFs only (urdfdom does not decode other encodings): convert "
                          "it (e.g. `iconv -t UTF-8`) and declare UTF-8", path=path, line=1)
    if data.startswith(b"PK\x03\x04") and str(path or "").endswith(".npz"):
        raise InvalidUrdf("the file is a NumPy .npz archive (a saved trajectory?), not a URDF; "
                          "give the robot's URDF file or name", path=path, line=1)
    if b"\x00" in data:
        line = data.count(b"\n", 0, data.index(b"\x00")) + 1
        raise InvalidUrdf("the file has NUL bytes: it is UTF-16 or UTF-32, or binary; urdfdyn "
                          "reads UTF-8 or ASCII URDFs only", path=path, line=line)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InvalidUrdf(f"not UTF-8 text (byte {exc.start}: {exc.reason}); urdfdyn reads "
                          "UTF-8 or ASCII URDFs only", path=path, line=line) from None


def _check_namespaces(root: etree._Element, path: str | None) -> None:
    """Refuse xacro elements and URDF-looking elements in a foreign default namespace.

    urdfdom ignores namespaces: an ``<inertial xmlns="urn:x">`` is an ``<inertial>`` to it, but
    not to lxml (and so not to lint). A prefixed element (``<sensor:camera>``, as in old
    Gazebo extensions) is ``sensor:camera`` to urdfdom, which ignores it: those are kept.
    """
    for el in root.iter():
        if not isinstance(el.tag, str):
            continue
        ns = etree.QName(el).namespace
        if ns is None:
            continue
        if "xacro" in ns or el.prefix == "xacro":
            raise InvalidUrdf(f"<{el.prefix or ''}{':' if el.prefix else ''}"
                              f"{etree.QName(el).localname}> is a xacro element: "
                              + XACRO_MESSAGE, path=path, line=el.sourceline)
        if el.prefix is None:
            owner = {"link": None, "joint": None}
            for up in el.iterancestors():
                if up.tag in owner and owner[up.tag] is None:
                    owner[up.tag] = up.get("name")
            inside = "".join(f" in {k} {v!r}" for k, v in owner.items() if v)
            raise InvalidUrdf(f"<{etree.QName(el).localname}>{inside} is in the XML namespace "
                              f"{ns!r}; URDF elements must be in no namespace (urdfdom ignores "
                              "namespaces and would read it as a URDF element, lint would not)",
                              path=path, line=el.sourceline, link=owner["link"],
                              joint=owner["joint"])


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
    _raw: dict[tuple[str, str], str] | None = field(default=None, compare=False, repr=False)

    def raw_value(self, attr: str, value: str) -> str:
        r"""The value of attribute ``attr`` as urdfdom sees it, given lxml's ``value``.

        XML parsers (lxml) turn a literal tab, newline or carriage return inside an attribute
        value into a space; urdfdom's TinyXML keeps it, and then refuses ``"0\n0 0"`` as an
        ``rpy``. Character references (``&#10;``) are decoded by both alike.

        Args:
            attr: the attribute name.
            value: its value as lxml gives it.

        Returns:
            The value with its literal whitespace restored (``value`` itself when it had none).
        """
        raw = self._raw
        if raw is None:
            raw = raw_whitespace_values(self.text)
            object.__setattr__(self, "_raw", raw)
        return raw.get((attr, value), value)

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


def screen_text(data: bytes, *, path: str | None = None, what: str = "a URDF") -> str:
    """The text of ``data`` after the byte-level screen every URDF (and xacro file) passes.

    Args:
        data: the file's bytes.
        path: the file, for messages.
        what: what the file is, for messages (``"a URDF"``, ``"a xacro file"``).

    Raises:
        InvalidUrdf: oversized, not UTF-8 or ASCII, or a DOCTYPE or entity declaration.
    """
    if len(data) > MAX_URDF_BYTES:
        raise InvalidUrdf(f"file is {len(data)} bytes, more than the {MAX_URDF_BYTES} accepted",
                          path=path)
    text = _check_encoding(data, path)  # before the byte screen: UTF-7 hides "<!DOCTYPE"
    match = _FORBIDDEN.search(data)
    if match:
        line = data.count(b"\n", 0, match.start()) + 1
        kind = match.group(1).decode().upper()
        raise InvalidUrdf(f"a <!{kind}> declaration is not allowed in {what} (entities can "
                          "read files or expand without bound); remove it", path=path, line=line)
    return text


def parse_urdf_text(data: bytes | str, *, path: str | None = None) -> UrdfText:
    """Screen and strictly parse URDF ``data``.

    Raises:
        InvalidUrdf: oversized, not UTF-8 or ASCII (a byte-order mark, an ``encoding=`` other
            than UTF-8/ASCII, NUL bytes, invalid UTF-8), a DOCTYPE or entity declaration,
            malformed XML (with its line), an element in a foreign default namespace, a xacro
            file (to be expanded first), or a root element other than ``<robot>``.
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    text = screen_text(data, path=path)
    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False,
                             remove_comments=True, load_dtd=False, recover=False)
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        err_line = exc.lineno if exc.lineno else None
        message = exc.msg if hasattr(exc, "msg") and exc.msg else str(exc)
        message = re.sub(r",? line \d+, column \d+$", "", message)
        if "xacro" in message or (path or "").endswith(".xacro"):
            raise InvalidUrdf(XACRO_MESSAGE, path=path, line=err_line) from None
        raise InvalidUrdf(f"malformed XML: {message}", path=path, line=err_line) from None
    if root is not None and isinstance(root.tag, str):
        _check_namespaces(root, path)
    if root is None or not isinstance(root.tag, str) or root.tag != "robot":
        tag = getattr(root, "tag", None)
        raise InvalidUrdf(f"the root element must be <robot>, got <{tag}>", path=path,
                          line=getattr(root, "sourceline", None))
    if (path or "").endswith(".xacro") and "${" in text:
        raise InvalidUrdf(XACRO_MESSAGE, path=path)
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
