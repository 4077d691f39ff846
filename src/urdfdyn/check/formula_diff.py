"""Term-by-term differences between a user's formula entries and the reference's.

Both sides go through :func:`~.formula_canon.terms` (exact coefficients, trig of angle sums as
atoms). Per entry: a term in both with another number is a wrong coefficient (or a sign when the
numbers are opposite); a term only in the reference is missing, one only in the user's is extra. A
missing and an extra term with the same number and non-trig part but another angle is one finding
("cos(q2) where the reference has cos(q1 + q2)"); a term missing from one entry and extra, with
the same number, in another entry of the same quantity is "in the wrong entry".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .formula_canon import describe, number_text, split_term, terms
from .formula_symbols import Names, split_name

__all__ = ["Finding", "diff_entries"]


@dataclass
class Finding:
    """One symbolic difference in one entry.

    Attributes:
        quantity: ``M``, ``C``, ``Cdq``, ``g``, ``T`` or ``V``.
        index: 0-based (row, column) of the entry.
        label: the entry's name (``M_{12} (M[0,1])``).
        kind: ``coefficient``, ``sign``, ``missing``, ``extra``, ``angle``, ``wrong entry`` or
            ``constant`` (a constant in V: harmless, it moves V's zero).
        text: the finding in the user's symbols.
    """

    quantity: str
    index: tuple[int, int]
    label: str
    kind: str
    text: str

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON."""
        return {"quantity": self.quantity, "index": list(self.index), "label": self.label,
                "kind": self.kind, "text": self.text}


def _signed(number: Any, key: Any, names: Names) -> str:
    """``2·m2·l1`` / ``−m2·l1`` / ``1/2·m2``: a term with its number, in the user's symbols."""
    body = describe(key, names)
    if key == 1:
        return number_text(number)
    if number == 1:
        return body
    if number == -1:
        return f"−{body}"
    return f"{number_text(number)}·{body}"


def diff_entries(quantity: str, labels: dict[tuple[int, int], str],
                 user: dict[tuple[int, int], Any], reference: dict[tuple[int, int], Any],
                 names: Names) -> list[Finding]:
    """The symbolic findings for every entry the user gave of one quantity.

    Args:
        quantity: the quantity's name.
        labels: index -> the entry's name.
        user: index -> the user's expression (urdfdyn symbols).
        reference: index -> the reference's expression (same symbols, same substitutions).
        names: the user's notation (for the texts).

    Returns:
        the findings, entry by entry (row-major), empty when every entry matches term by term.
    """
    missing: dict[tuple[int, int], dict[Any, Any]] = {}
    extra: dict[tuple[int, int], dict[Any, Any]] = {}
    findings: list[Finding] = []
    for index in sorted(user):
        mine, ref = terms(user[index]), terms(reference[index])
        missing[index] = {k: v for k, v in ref.items() if k not in mine}
        extra[index] = {k: v for k, v in mine.items() if k not in ref}
        whole = _whole_factor(mine, ref)
        if whole is not None:      # every term off by one factor: one finding for the entry
            text = ("the whole entry has the opposite sign (yours = −reference)" if whole == -1
                    else f"the whole entry is {number_text(whole)} × the reference")
            findings.append(Finding(quantity, index, labels[index],
                                    "sign" if whole == -1 else "coefficient", text))
            continue
        for key in sorted((k for k in mine if k in ref and mine[k] != ref[k]), key=str):
            if mine[key] == -ref[key]:
                text = (f"wrong sign: your term is {_signed(mine[key], key, names)}, the "
                        f"reference has {_signed(ref[key], key, names)}")
                kind = "sign"
            else:
                text = (f"your coefficient of {describe(key, names)} is "
                        f"{number_text(mine[key])}, the reference has {number_text(ref[key])}")
                kind = "coefficient"
            findings.append(Finding(quantity, index, labels[index], kind, text))
    offsets = _constant_offsets(quantity, labels, missing, extra, names)
    findings += _angles(quantity, labels, missing, extra, names)
    findings += _moved(quantity, labels, missing, extra, names)
    for index in sorted(user):
        for key, number in sorted(missing[index].items(), key=lambda kv: str(kv[0])):
            findings.append(Finding(quantity, index, labels[index], "missing",
                                    f"missing term {_signed(number, key, names)}"))
        for key, number in sorted(extra[index].items(), key=lambda kv: str(kv[0])):
            findings.append(Finding(quantity, index, labels[index], "extra",
                                    f"extra term {_signed(number, key, names)} (the reference "
                                    "has no such term)"))
    findings += offsets
    order = {index: k for k, index in enumerate(sorted(user))}
    findings.sort(key=lambda f: order[f.index])
    return findings


def _whole_factor(mine: dict[Any, Any], ref: dict[Any, Any]) -> Any:
    """The one factor ≠ 1 relating every term of two tables with the same terms (>= 2), or None."""
    if set(mine) != set(ref) or len(ref) < 2:
        return None
    ratios = {mine[k] / ref[k] for k in ref}
    factor = ratios.pop() if len(ratios) == 1 else None
    return factor if factor is not None and factor != 1 else None


def _depends_on_state(key: Any) -> bool:
    """Whether a term has a joint angle or rate in it (``q_i``, ``dq_i``): not a constant."""
    for symbol in getattr(key, "free_symbols", ()):
        parts = split_name(str(symbol))
        if parts is not None and parts[0] in ("q", "dq"):
            return True
    return False


def _constant_offsets(quantity: str, labels: dict[tuple[int, int], str],
                      missing: dict[tuple[int, int], dict[Any, Any]],
                      extra: dict[tuple[int, int], dict[Any, Any]], names: Names) -> list[Finding]:
    """V's terms with neither an angle nor a rate in them: one harmless offset (V's zero)."""
    import sympy

    if quantity != "V":
        return []
    found = []
    for index in sorted(extra):
        offset = sympy.S.Zero
        for table, sign in ((extra[index], 1), (missing[index], -1)):
            for key in [k for k in table if not _depends_on_state(k)]:
                offset += sign * table.pop(key) * key
        if offset != 0:
            text = sympy.sstr(offset.xreplace({s: sympy.Symbol(names.user_name(str(s)))
                                               for s in offset.free_symbols}))
            found.append(Finding(quantity, index, labels[index], "constant",
                                 f"differs by the constant {text}: harmless (only V's zero "
                                 "moves; g = ∂V/∂q is the same)"))
    return found


def _angles(quantity: str, labels: dict[tuple[int, int], str],
            missing: dict[tuple[int, int], dict[Any, Any]],
            extra: dict[tuple[int, int], dict[Any, Any]], names: Names) -> list[Finding]:
    """Pair a missing and an extra term of one entry that differ only in the trig's angle."""
    found = []
    for index in sorted(extra):
        for key in sorted(list(extra[index]), key=str):
            plain, trig = split_term(key)
            if trig == 1:
                continue
            for ref_key in sorted(missing[index], key=str):
                ref_plain, ref_trig = split_term(ref_key)
                if (ref_plain == plain and ref_trig != 1 and ref_trig.func == trig.func
                        and missing[index][ref_key] == extra[index][key]):
                    number = extra[index].pop(key)
                    del missing[index][ref_key]
                    found.append(Finding(
                        quantity, index, labels[index], "angle",
                        f"your term {_signed(number, key, names)} has {describe(trig, names)} "
                        f"where the reference has {describe(ref_trig, names)}"))
                    break
    return found


def _moved(quantity: str, labels: dict[tuple[int, int], str],
           missing: dict[tuple[int, int], dict[Any, Any]],
           extra: dict[tuple[int, int], dict[Any, Any]], names: Names) -> list[Finding]:
    """A term extra in one entry and missing, with the same number, from another."""
    found = []
    for index in sorted(extra):
        for key in sorted(list(extra[index]), key=str):
            for other in sorted(missing):
                if other != index and missing[other].get(key) == extra[index][key]:
                    number = extra[index].pop(key)
                    del missing[other][key]
                    found.append(Finding(
                        quantity, index, labels[index], "wrong entry",
                        f"the term {_signed(number, key, names)} is in the wrong entry: the "
                        f"reference has it in {labels[other]}, not here"))
                    break
    return found
