r"""urdfdom's number grammar: which attribute text urdfdom (hence Pinocchio) reads as a number.

urdfdom reads a scalar with ``std::istringstream >> double`` in the C locale and then requires the
stream to be at its end; it reads a vector (``xyz``, ``rpy``, ``size``, ``scale``) by splitting
the text on the space character U+0020 only, skipping empty pieces, and reading each piece as a
scalar. Python's ``float()`` is far more lenient, so urdfdyn never uses it on URDF text directly:
:func:`read_numbers` is the one reader that lint and the fidelity check share.

Measured with Pinocchio 4.1 (``pinocchio.buildModelFromXML`` on tiny URDFs, see
``tests/test_number_grammar.py``), a scalar is read when it is

* optional leading C whitespace (space, ``\t``, ``\n``, ``\v``, ``\f``, ``\r``), then
* ``[+-]?`` then ASCII digits with an optional ``.`` (``1``, ``1.``, ``.5``, ``0001.5``), then
* an optional exponent ``[eE][+-]?digits``, and **nothing after it** (no trailing whitespace),
* and finite as a double (``1e400`` and ``1.8e308`` are refused; ``1e-400`` reads as 0).

Refused (urdfdom prints ``Error: ... is not a float`` and drops the element, see
:func:`consequence`): trailing whitespace (``"1.0 "``, ``"1.0&#10;"``), underscores
(``1.00_0``), non-ASCII digits or spaces (``１.0``, ``١.0``, U+00A0), ``nan``/``inf``/``Infinity``
in any case, hex floats (``0x1p0``), ``1d0``, ``1,0``, ``1e``, ``.``, ``+``, ``+-1`` and the
empty string. In a vector a tab or newline *between* numbers joins two pieces into one unreadable
piece (``"0.1&#10;0.2 0.3"``), while one before a number is skipped (``"0.1 &#10;0.2 0.3"``).
"""

from __future__ import annotations

import math
import re

__all__ = ["read_numbers", "consequence"]

_SCALAR = re.compile(r"[ \t\n\v\f\r]*([+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)")


def _scalar(text: str) -> float | str:
    """The number, or why urdfdom refuses ``text`` (a phrase)."""
    match = _SCALAR.fullmatch(text)
    if match is None:
        return f"{text!r} is not a number urdfdom reads" + _hint(text)
    value = float(match.group(1))
    if not math.isfinite(value):
        return f"{text!r} overflows a double (urdfdom refuses it)"
    return value


def _hint(text: str) -> str:
    stripped = text.strip()
    if text != text.rstrip():
        return " (trailing whitespace)"
    if "_" in text:
        return " (underscores are not allowed)"
    if any(not c.isascii() for c in text):
        return " (only ASCII digits and spaces are allowed)"
    if stripped.lower().lstrip("+-") in ("nan", "inf", "infinity"):
        return " (NaN and infinity are not numbers to urdfdom)"
    return ""


def read_numbers(text: str, count: int, *,
                 vector: bool | None = None) -> tuple[list[float] | None, str]:
    """Read ``text`` as urdfdom reads an attribute of ``count`` numbers.

    Args:
        text: the attribute value as urdfdom sees it (character references decoded, literal tabs
            and newlines kept: see :meth:`~urdfdyn.model.urdf_text.UrdfText.raw_value`).
        count: how many numbers the attribute holds (3 for ``xyz``, 1 for ``value``).
        vector: read as a vector (split on spaces); default: ``count > 1``.

    Returns:
        ``(numbers, "")`` with ``count`` numbers, or ``(None, reason)`` for text urdfdom would
        not read (``reason`` says why, e.g. ``"'1.0 ' is not a number urdfdom reads (trailing
        whitespace)"``).
    """
    pieces = [piece for piece in text.split(" ") if piece] if (
        count > 1 if vector is None else vector) else [text]
    values = []
    for piece in pieces:
        value = _scalar(piece)
        if isinstance(value, str):
            return None, value
        values.append(value)
    if len(values) != count:
        return None, f"{text!r} has {len(values)} numbers, expected {count}"
    return values, ""


def consequence(element) -> str:
    """What urdfdom does when a number of ``element`` (an lxml element) is unreadable."""
    chain = [element.tag]
    parent = element.getparent()
    while parent is not None:
        chain.append(parent.tag)
        parent = parent.getparent()
    if "inertial" in chain:
        return "urdfdom drops the whole <inertial> (the link gets mass 0)"
    for kind in ("visual", "collision"):
        if kind in chain:
            return f"urdfdom drops the <{kind}>"
    if "joint" in chain:
        return "urdfdom refuses the joint, so Pinocchio cannot build the model"
    return "urdfdom cannot read it"
