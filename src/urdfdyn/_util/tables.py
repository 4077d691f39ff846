"""Tables for reports that render themselves: text (``to_text``), Markdown, HTML (Jupyter)."""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence

__all__ = ["text_table", "markdown_table", "html_table", "escape"]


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


def escape(text: object) -> str:
    """``str(text)`` with ``& < > " '`` escaped for HTML."""
    return html.escape(str(text), quote=True)


def html_table(header: Sequence[str], rows: Iterable[Sequence[object]], *,
               caption: str | None = None, css_class: str = "urdfdyn") -> str:
    """An HTML ``<table>`` (every cell escaped), for ``_repr_html_`` in notebooks.

    Args:
        header: column titles.
        rows: cells (converted with ``str``), as many per row as titles.
        caption: optional caption above the table.
        css_class: the table's ``class`` attribute.
    """
    head = "".join(f"<th>{escape(c)}</th>" for c in header)
    body = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in row) + "</tr>"
                   for row in rows)
    cap = f"<caption>{escape(caption)}</caption>" if caption else ""
    return (f'<table class="{escape(css_class)}">{cap}<thead><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>")
