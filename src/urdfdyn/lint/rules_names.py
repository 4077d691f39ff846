"""Lint rules on names: every ``<link>`` and ``<joint>`` named, and each name used once."""

from __future__ import annotations

from .context import LintContext
from .registry import rule


@rule("missing-name", "duplicate-link", "duplicate-joint")
def unique_names(ctx: LintContext) -> None:
    """A nameless element, or a name used twice (parsers keep one of them silently)."""
    for tag, code in (("link", "duplicate-link"), ("joint", "duplicate-joint")):
        seen: dict[str, int] = {}
        for el in ctx.urdf.root.iterchildren(tag):
            name = el.get("name")
            if not name:
                ctx.add("error", "missing-name", f"a <{tag}> has no name", line=el.sourceline)
            elif name in seen:
                ctx.add("error", code, f"{tag} name {name!r} is used twice (lines "
                        f"{seen[name]} and {el.sourceline}); parsers keep one silently",
                        line=el.sourceline, **{tag: name})
            else:
                seen[name] = el.sourceline
