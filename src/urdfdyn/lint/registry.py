"""The lint rule registry: :func:`rule` registers a function, :data:`RULES` holds them in order.

A rule is ``check(ctx: LintContext) -> None``; it reports through ``ctx.add``. Rules run in
registration order; the family modules (``rules_names``, ``rules_links``, ``rules_joints``,
``rules_tree``, ``rules_files``) are imported in that order by :mod:`urdfdyn.lint.inspect`. Adding a
rule is one decorated function in its family module.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .context import LintContext

__all__ = ["Rule", "RULES", "rule"]


@dataclass(frozen=True)
class Rule:
    """One registered rule.

    Attributes:
        name: the function's name.
        codes: the finding codes it can report.
        check: the function.
        needs: ``None`` (always runs), ``"meshes"`` (skipped with ``meshes=False``) or
            ``"parsers"`` (skipped with ``parsers=False`` or when an error was found already).
    """

    name: str
    codes: tuple[str, ...]
    check: Callable[[LintContext], None]
    needs: str | None = None


RULES: list[Rule] = []
"""Every registered rule, in run order."""


def rule(*codes: str, needs: str | None = None
         ) -> Callable[[Callable[[LintContext], None]], Callable[[LintContext], None]]:
    """Register the decorated function as a rule reporting ``codes`` (see :class:`Rule`)."""
    def register(check: Callable[[LintContext], None]) -> Callable[[LintContext], None]:
        RULES.append(Rule(check.__name__, tuple(codes), check, needs))
        return check
    return register
