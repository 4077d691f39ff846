"""The symbol names a user's formulas may use, and mapping the user's names onto them.

urdfdyn's names (the same as :func:`urdfdyn.symbolic.planar`'s): joint angles ``q1..qn`` (relative:
``q2`` is link 2 relative to link 1), velocities ``dq1..dqn``, per link ``m1`` (mass), ``l1``
(length), ``r1`` (joint-to-COM distance), ``I1`` (inertia about the COM), and ``g`` (gravity along
−z). Angles and velocities are real symbols, parameters positive ones, so they compare equal to the
reference's symbols.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

__all__ = ["PER_LINK", "Names", "canonical_symbol", "accepted_names", "split_name"]

PER_LINK = ("q", "dq", "m", "l", "r", "I")
"""urdfdyn's per-joint name stems, each followed by the 1-based joint/link number."""

_NAME = re.compile(r"^(dq|q|m|l|r|I)([1-9][0-9]*)$")


def split_name(name: str) -> tuple[str, int] | None:
    """``"dq2"`` -> ``("dq", 2)``; ``None`` when ``name`` is not an indexed urdfdyn name."""
    match = _NAME.match(name)
    return (match.group(1), int(match.group(2))) if match else None


def canonical_symbol(name: str) -> Any:
    """The sympy Symbol urdfdyn uses for ``name`` (``q1``, ``dq1``: real; parameters: positive)."""
    import sympy

    parts = split_name(name)
    if parts is not None and parts[0] in ("q", "dq"):
        return sympy.Symbol(name, real=True)
    return sympy.Symbol(name, real=True, positive=True)


def accepted_names(n: int | None) -> str:
    """The accepted urdfdyn names for ``n`` joints, as one line for error messages."""
    last = n if n is not None else "n"
    return (f"q1..q{last}, dq1..dq{last}, m1..m{last}, l1..l{last}, r1..r{last}, "
            f"I1..I{last}, g")


def is_valid_name(name: str, n: int | None) -> bool:
    """Whether ``name`` is a urdfdyn name for ``n`` joints (any index when ``n`` is None)."""
    if name == "g":
        return True
    parts = split_name(name)
    return parts is not None and (n is None or parts[1] <= n)


@dataclass
class Names:
    """How the user wrote each urdfdyn symbol, so reports speak the user's notation.

    Attributes:
        display: urdfdyn name -> the user's name for it (first seen wins), e.g. ``"l1" -> "L_1"``.
        shorthand: the LaTeX ``c_i``/``s_{ij}`` shorthand as written -> what it was read as, in
            urdfdyn's names (``"c_2" -> "cos(q2)"``), so a report can say so.
    """

    display: dict[str, str] = field(default_factory=dict)
    shorthand: dict[str, str] = field(default_factory=dict)

    def saw(self, canonical: str, user: str) -> None:
        """Record that the user wrote ``user`` for urdfdyn's ``canonical``."""
        self.display.setdefault(canonical, user)

    def user_name(self, canonical: str) -> str:
        """The user's name for ``canonical`` (urdfdyn's own name when never seen)."""
        return self.display.get(canonical, canonical)

    def uses(self, stem: str, index: int) -> bool:
        """Whether the user's formulas use the urdfdyn symbol ``{stem}{index}``."""
        return f"{stem}{index}" in self.display
