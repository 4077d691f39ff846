"""The lint rule registry: :func:`rule` registers a function, :data:`RULES` holds them in order.

A rule is ``check(ctx: LintContext) -> None``; it reports through ``ctx.add``. Rules run family
by family in the order of :data:`FAMILIES` (the element rules fill the link and joint tables that
the tree and file rules read), and within a family in definition order, whatever the order in
which the family modules (``rules_names``, ``rules_links``, ...) were imported. Adding a rule is
one decorated function in its family module.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .context import LintContext

__all__ = ["Rule", "RULES", "FAMILIES", "rule", "ordered"]

FAMILIES = ("schema", "names", "links", "joints", "tree", "plausibility", "files")
"""The rule families in run order; family ``x`` lives in ``urdfdyn.lint.rules_x``."""


@dataclass(frozen=True)
class Rule:
    """One registered rule.

    Attributes:
        name: the function's name.
        family: one of :data:`FAMILIES` (from the module name ``rules_<family>``; a rule
            defined elsewhere runs with the last family).
        codes: the finding codes it can report.
        check: the function.
        needs: ``None`` (always runs), ``"meshes"`` (skipped with ``meshes=False``) or
            ``"parsers"`` (skipped with ``parsers=False`` or when an error was found already).
    """

    name: str
    codes: tuple[str, ...]
    check: Callable[[LintContext], None]
    needs: str | None = None
    family: str = "files"


RULES: list[Rule] = []
"""Every registered rule, in run order."""


def rule(*codes: str, needs: str | None = None
         ) -> Callable[[Callable[[LintContext], None]], Callable[[LintContext], None]]:
    """Register the decorated function as a rule reporting ``codes`` (see :class:`Rule`)."""
    def register(check: Callable[[LintContext], None]) -> Callable[[LintContext], None]:
        family = check.__module__.rpartition(".rules_")[2]
        RULES.append(Rule(check.__name__, tuple(codes), check, needs,
                          family if family in FAMILIES else FAMILIES[-1]))
        return check
    return register


def ordered() -> list[Rule]:
    """:data:`RULES` in run order: by family (:data:`FAMILIES`), then definition order."""
    return sorted(RULES, key=lambda r: FAMILIES.index(r.family))  # sorted() is stable
