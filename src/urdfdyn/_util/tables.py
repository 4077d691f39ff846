"""Plain-text tables for reports that render themselves (``to_text``)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

__all__ = ["text_table", "markdown_table"]


def text_table(header: Sequence[str], rows: Iterable[Sequence[object]], *,
               align: str | None = None, indent: str = "") -> list[str]:
    """Lines of a column-aligned table: the header, a rule of dashes, then the rows.

    Args:
        header: column titles.
        rows: cells (converted with ``str``), as many per row as titles.
        align: one character per column, ``"<"`` (left, the default) or ``">"`` (right).
        indent: prefix of every line.

    Returns:
        The lines, without trailing spaces.
    """
    body = [[str(cell) for cell in row] for row in rows]
    cols = [str(c) for c in header]
    align = align or "<" * len(cols)
    widths = [max([len(c)] + [len(r[i]) for r in body]) for i, c in enumerate(cols)]

    def line(cells: Sequence[str]) -> str:
        parts = [c.rjust(w) if a == ">" else c.ljust(w)
                 for c, w, a in zip(cells, widths, align, strict=True)]
        return (indent + "  ".join(parts)).rstrip()

    return [line(cols), line(["-" * w for w in widths]), *(line(r) for r in body)]


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> list[str]:
    """Lines of a GitHub-flavoured Markdown table."""
    out = ["| " + " | ".join(str(c) for c in header) + " |",
           "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out
