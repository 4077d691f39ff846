"""URDF inputs for the fuzzers: number spellings, foreign namespaces, encodings, name typos,
deep and wide trees. Every generator is deterministic (an index or a seeded generator picks the
case), so a failing case is reproduced by its label.
"""

from __future__ import annotations

from lxml import etree

from .urdfgen import RICH_URDF, VALID_URDF

# ------------------------------------------------------------------ number grammars
NUMERIC = {"origin": ("xyz", "rpy"), "mass": ("value",),
           "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"), "axis": ("xyz",),
           "limit": ("lower", "upper", "effort", "velocity"), "dynamics": ("damping", "friction"),
           "mimic": ("multiplier", "offset"), "box": ("size",), "cylinder": ("radius", "length"),
           "sphere": ("radius",), "mesh": ("scale",), "color": ("rgba",),
           "safety_controller": ("soft_lower_limit", "soft_upper_limit", "k_position",
                                 "k_velocity"),
           "calibration": ("rising", "falling")}
"""Every numeric attribute of the URDF format, by element."""

_DIGITS = {"arabic-indic": 0x0660, "fullwidth": 0xFF10, "devanagari": 0x0966}


def _digits(text: str, base: int) -> str:
    return "".join(chr(base + ord(c) - 48) if c.isdigit() else c for c in text)


def _underscore(text: str) -> str:
    for i in range(len(text) - 1):
        if text[i].isdigit() and text[i + 1].isdigit():
            return text[:i + 1] + "_" + text[i + 1:]
    return "0_" + text if text[:1].isdigit() else text.replace("0", "0_0", 1)


PLAIN_STYLES = {
    "exponent": lambda s: s + "e0" if "e" not in s.lower() else s,
    "plus": lambda s: s if s.startswith("-") else "+" + s,
    "leading-zero": lambda s: ("-0" + s[1:]) if s.startswith("-") else "0" + s,
    "leading-space": lambda s: " " + s,
    "leading-newline": lambda s: "\n" + s,
    "upper-exponent": lambda s: s + "E+00" if "e" not in s.lower() else s.upper(),
}
"""Spellings of a scalar that Python's float() and urdfdom's reader both take, to the same
value (urdfdom reads with ``std::istringstream >> double``, which skips leading whitespace)."""

FOREIGN_STYLES = {
    "trailing-space": lambda s: s + " ",
    "trailing-tab": lambda s: s + "\t",
    "trailing-newline-entity": lambda s: s + "\n",       # serialised as &#10;
    "trailing-cr-entity": lambda s: s + "\r",             # &#13;
    "trailing-nbsp": lambda s: s + "\u00a0",
    "underscore": _underscore,
    **{f"{name}-digits": (lambda s, b=b: _digits(s, b)) for name, b in _DIGITS.items()},
    "first-digit-arabic": lambda s: next((s[:i] + chr(0x0660 + int(c)) + s[i + 1:]
                                          for i, c in enumerate(s) if c.isdigit()), s),
}
"""Spellings Python's float() reads to the same value but urdfdom does not read (it drops the
element, or reads another number): whitespace inside the attribute, underscores, non-ASCII
digits."""

SEPARATOR_STYLES = {"tab-separator": "\t", "newline-entity-separator": "\n",
                    "double-space": "  ", "nbsp-separator": "\u00a0"}
"""Separators between the numbers of a vector (urdfdom splits on ' ' only; Python's split() on
any whitespace)."""

VALUE_STYLES = {"nan": "nan", "NaN": "NaN", "inf": "inf", "-Infinity": "-Infinity",
                "hex": "0x1.8p0", "hex-int": "0x10", "comma-decimal": "1,5", "empty": "",
                "d-exponent": "1.5d0", "huge": "1e309", "denormal": "4e-320"}
"""Values (not re-spellings) a reader may refuse or take: non-finite, hex, locale decimals."""

STYLES = tuple(PLAIN_STYLES) + tuple(FOREIGN_STYLES) + tuple(SEPARATOR_STYLES) + \
    tuple(VALUE_STYLES)


def numeric_sites(text: str) -> list[tuple[int, str, str]]:
    """(element index in document order, tag, attribute) of every numeric attribute present."""
    root = etree.fromstring(text.encode())
    return [(i, e.tag, a) for i, e in enumerate(root.iter())
            if isinstance(e.tag, str) for a in NUMERIC.get(e.tag, ()) if e.get(a) is not None]


def respell(text: str, site: tuple[int, str, str], style: str) -> str:
    """``text`` with the numeric attribute ``site`` re-spelled in ``style`` (one of STYLES).

    A scalar style applies to the first number of a vector. Newlines and carriage returns in a
    value are written as the character references ``&#10;`` / ``&#13;`` (lxml does so).
    """
    root = etree.fromstring(text.encode())
    element = list(root.iter())[site[0]]
    attr = site[2]
    parts = element.get(attr).split()
    if style in SEPARATOR_STYLES:
        value = SEPARATOR_STYLES[style].join(parts) if len(parts) > 1 else parts[0]
    elif style in VALUE_STYLES:
        value = " ".join([VALUE_STYLES[style]] + parts[1:])
    else:
        fn = PLAIN_STYLES.get(style) or FOREIGN_STYLES[style]
        value = " ".join([fn(parts[0])] + parts[1:]) if parts else fn("0")
    element.set(attr, value)
    return etree.tostring(root, encoding="unicode")


def number_cases(text: str = RICH_URDF, styles=STYLES):
    """Every (label, text) of one numeric attribute of ``text`` re-spelled in one style."""
    for site in numeric_sites(text):
        for style in styles:
            if style in SEPARATOR_STYLES and site[2] not in ("xyz", "rpy", "size", "scale",
                                                            "rgba"):
                continue
            yield f"<{site[1]} {site[2]}> #{site[0]} {style}", respell(text, site, style)


# ------------------------------------------------------------------ namespaces
FOREIGN = "urn:example:foreign"


def _insert_first(parent, xml: str) -> None:
    parent.insert(0, etree.fromstring(xml))


def namespace_cases(text: str = VALID_URDF):
    """(label, text): URDF elements and attributes in a foreign XML namespace."""
    def edit(fn):
        root = etree.fromstring(text.encode())
        fn(root)
        return etree.tostring(root, encoding="unicode")

    link = './/link[@name="l1"]'
    joint = './/joint[@name="j1"]'
    inert = (f'<inertial xmlns="{FOREIGN}"><mass value="-5"/><inertia ixx="1" ixy="0" ixz="0" '
             'iyy="1" iyz="0" izz="1"/></inertial>')
    yield "default-ns <inertial> (mass -5) before the real one", \
        edit(lambda r: _insert_first(r.find(link), inert))
    yield "default-ns <inertial> (mass 7) on a link without one", \
        edit(lambda r: r.find('.//link[@name="base"]').append(
            etree.fromstring(inert.replace('"-5"', '"7"'))))
    yield "prefixed <x:inertial> before the real one", \
        edit(lambda r: _insert_first(r.find(link), inert.replace(
            f'<inertial xmlns="{FOREIGN}">', f'<x:inertial xmlns:x="{FOREIGN}">')
            .replace("</inertial>", "</x:inertial>")))
    yield "default-ns <origin> before the joint's origin", \
        edit(lambda r: _insert_first(r.find(joint), f'<origin xmlns="{FOREIGN}" xyz="9 9 9"/>'))
    yield "default-ns <axis> before the joint's axis", \
        edit(lambda r: _insert_first(r.find(joint), f'<axis xmlns="{FOREIGN}" xyz="1 0 0"/>'))
    yield "default-ns <limit> before the joint's limit", \
        edit(lambda r: _insert_first(r.find(joint), f'<limit xmlns="{FOREIGN}" lower="-9" '
                                                    'upper="9" effort="1" velocity="1"/>'))
    yield "default-ns <mass> before the real mass", \
        edit(lambda r: _insert_first(r.find(link + "/inertial"),
                                     f'<mass xmlns="{FOREIGN}" value="50"/>'))
    yield "default-ns extra <link> and <joint>", edit(lambda r: (
        r.append(etree.fromstring(f'<link xmlns="{FOREIGN}" name="ghost"><inertial><mass '
                                  'value="3"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" '
                                  'izz="1"/></inertial></link>')),
        r.append(etree.fromstring(f'<joint xmlns="{FOREIGN}" name="jg" type="continuous">'
                                  '<parent link="tip"/><child link="ghost"/><axis xyz="0 0 1"/>'
                                  '</joint>'))))
    yield "foreign-ns attribute x:value beside value", edit(lambda r: r.find(
        link + "/inertial/mass").set(f"{{{FOREIGN}}}value", "9"))
    yield "default namespace on <robot>", text.replace("<robot ", f'<robot xmlns="{FOREIGN}" ', 1)
    yield "xacro namespace declared on <robot> (common, valid)", \
        text.replace("<robot ", '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" ', 1)


# ------------------------------------------------------------------ encodings
def encoding_cases(text: str = VALID_URDF):
    """(label, bytes): the URDF encoded otherwise, declared or not."""
    body = text.split("?>", 1)[1] if text.startswith("<?xml") else text
    named = body.replace('name="l1"', 'name="l1_\u00e9"').replace('link="l1"', 'link="l1_\u00e9"')

    def declared(enc: str, content: str = body) -> str:
        return f'<?xml version="1.0" encoding="{enc}"?>' + content

    yield "utf-8 with BOM", b"\xef\xbb\xbf" + text.encode()
    yield "ascii declared", declared("US-ASCII").encode("ascii")
    for enc in ("UTF-16", "UTF-16LE", "UTF-16BE", "UTF-32"):
        codec = enc.lower()
        yield f"{enc} declared", declared(enc).encode(codec)
        yield f"{enc} undeclared", body.encode(codec)
        yield f"{enc} declared, non-ASCII link name", declared(enc, named).encode(codec)
    yield "latin-1 declared, ASCII only", declared("ISO-8859-1").encode("latin-1")
    yield "latin-1 declared, non-ASCII link name", declared("ISO-8859-1", named).encode("latin-1")
    yield "latin-1 undeclared, non-ASCII link name", named.encode("latin-1")
    yield "cp1252 declared, non-ASCII link name", declared("windows-1252", named).encode("cp1252")
    seven = declared("UTF-7", '<!DOCTYPE robot [<!ENTITY m "2.5">]>' +
                     body.replace('<mass value="1.5"/>', '<mass value="&m;"/>'))
    hidden = seven.encode("utf-7")
    for marker in (b"<!DOCTYPE", b"<!ENTITY"):   # '<' as UTF-7 base64: the byte screen is blind
        hidden = hidden.replace(marker, b"+ADw-" + marker[1:])
    yield "UTF-7 with a DOCTYPE and an entity", hidden
    yield "UTF-7 declared, plain", declared("UTF-7").encode("utf-7")


# ------------------------------------------------------------------ name typos
ELEMENTS = ("robot", "link", "joint", "inertial", "origin", "mass", "inertia", "visual",
            "collision", "geometry", "box", "cylinder", "sphere", "mesh", "material", "color",
            "parent", "child", "axis", "limit", "dynamics", "mimic", "safety_controller",
            "calibration")
ATTRIBUTES = ("name", "type", "xyz", "rpy", "value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz",
              "link", "lower", "upper", "effort", "velocity", "damping", "friction", "joint",
              "multiplier", "offset", "size", "radius", "length", "filename", "scale", "rgba")


def one_letter_edits(word: str) -> list[str]:
    """Deletions, adjacent transpositions, a doubled letter and a trailing 's' of ``word``
    (the typos people make; distinct, never ``word`` itself, never another URDF name)."""
    out = [word[:i] + word[i + 1:] for i in range(len(word))]
    out += [word[:i] + word[i + 1] + word[i] + word[i + 2:] for i in range(len(word) - 1)]
    out += [word[:i] + word[i] + word[i:] for i in range(len(word))]
    out += [word + "s"]
    known = set(ELEMENTS) | set(ATTRIBUTES)
    return sorted({w for w in out if w and w != word and w not in known})


def typo_cases(text: str = RICH_URDF):
    """(label, line, text): one element or attribute name of ``text`` misspelled."""
    root = etree.fromstring(text.encode())
    elements = [e for e in root.iter() if isinstance(e.tag, str)]
    for index, element in enumerate(elements):
        if index == 0:
            continue            # a misspelled <robot> is refused as "root must be <robot>"
        for typo in one_letter_edits(element.tag):
            copy = etree.fromstring(text.encode())
            target = [e for e in copy.iter() if isinstance(e.tag, str)][index]
            target.tag = typo
            yield (f"<{element.tag}> -> <{typo}> (line {element.sourceline})",
                   element.sourceline, etree.tostring(copy, encoding="unicode"))
        for attr in element.attrib:
            for typo in one_letter_edits(attr):
                copy = etree.fromstring(text.encode())
                target = [e for e in copy.iter() if isinstance(e.tag, str)][index]
                if typo in target.attrib:
                    continue
                value = target.attrib.pop(attr)
                target.set(typo, value)
                yield (f"<{element.tag} {attr}=> -> {typo}= (line {element.sourceline})",
                       element.sourceline, etree.tostring(copy, encoding="unicode"))


# ------------------------------------------------------------------ deep and wide trees
_INERTIAL = ('<inertial><origin xyz="0.05 0 0"/><mass value="0.5"/><inertia ixx="1e-3" '
             'ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>')


def chain_urdf(n: int, kind: str = "revolute") -> str:
    """A serial chain of ``n`` moving joints (``kind``), each link 0.5 kg, 0.1 m apart."""
    links = ['<link name="base"/>'] + [f'<link name="l{i}">{_INERTIAL}</link>' for i in range(n)]
    joints = [f'<joint name="j{i}" type="{kind}"><parent link="{"base" if i == 0 else f"l{i-1}"}"/>'
              f'<child link="l{i}"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/>'
              '<limit lower="-1" upper="1" effort="10" velocity="3"/></joint>' for i in range(n)]
    return '<robot name="chain">\n' + "\n".join(links + joints) + "\n</robot>\n"


def star_urdf(n: int) -> str:
    """``n`` revolute joints all hanging from the base link."""
    links = ['<link name="base"/>'] + [f'<link name="l{i}">{_INERTIAL}</link>' for i in range(n)]
    joints = [f'<joint name="j{i}" type="revolute"><parent link="base"/><child link="l{i}"/>'
              f'<origin xyz="0 0 {0.01 * i:g}"/><axis xyz="0 0 1"/>'
              '<limit lower="-1" upper="1" effort="10" velocity="3"/></joint>' for i in range(n)]
    return '<robot name="star">\n' + "\n".join(links + joints) + "\n</robot>\n"
