"""Self-contained HTML pages: one style sheet inline, figures embedded as PNG data, no
script from elsewhere. Strings only; the caller writes them (atomically)."""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 72em;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #f2f2f2; }
tr.error td { background: #fde8e8; } tr.atypical td { background: #fff4d6; }
.synthetic { background: #fff4d6; border: 1px solid #e0b000; padding: 0.4em 0.8em; }
pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; }
.missing { color: #a00; }
"""

IMAGES_CHECK = """
window.addEventListener("load", function () {
  var imgs = document.querySelectorAll("figure img"), shown = 0;
  imgs.forEach(function (img) {
    if (img.complete && img.naturalWidth > 0) { shown += 1; return; }
    var note = document.createElement("p");
    note.className = "missing";
    note.textContent = "this figure could not be shown: " + img.alt;
    img.parentNode.appendChild(note);
  });
  document.body.dataset.figuresShown = shown + " of " + imgs.length;
});
"""
"""Marks each figure the browser could not decode, and records on ``<body>`` how many were
shown (``data-figures-shown="2 of 2"``), for a reader and for the headless-browser test."""


def esc(text: object) -> str:
    """Text for HTML content or an attribute value."""
    return html.escape(str(text), quote=True)


def page(title: str, body: str) -> str:
    """A whole page: title, the inline style sheet and the figures check."""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(title)}</title><style>{STYLE}</style></head>\n<body>\n{body}\n"
            f"<script>{IMAGES_CHECK}</script>\n</body></html>\n")


def table(header: Sequence[str], rows: Sequence[Sequence[str]],
          row_classes: Sequence[str] | None = None) -> str:
    """A table of cells that are already HTML (escape text with `esc` first); a cell that
    starts with a digit, a sign or a dot is right-aligned."""
    head = "".join(f"<th>{h}</th>" for h in header)
    lines = [f"<table><thead><tr>{head}</tr></thead><tbody>"]
    for i, row in enumerate(rows):
        cls = f" class=\"{row_classes[i]}\"" if row_classes and row_classes[i] else ""
        cells = "".join(f"<td class=\"num\">{c}</td>" if c[:1] in "0123456789-+−." and c
                        else f"<td>{c}</td>" for c in row)
        lines.append(f"<tr{cls}>{cells}</tr>")
    lines.append("</tbody></table>")
    return "\n".join(lines)


def figure(png: bytes, caption: str) -> str:
    """A PNG embedded in the page, with its caption (also its alt text)."""
    data = base64.b64encode(png).decode("ascii")
    return (f"<figure><img src=\"data:image/png;base64,{data}\" alt=\"{esc(caption)}\">"
            f"<figcaption>{esc(caption)}</figcaption></figure>")


def num(x: float | None, fmt: str = ".4g") -> str:
    """A number for a table cell; an en dash where unknown."""
    return "–" if x is None else format(x, fmt)
