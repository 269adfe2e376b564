"""A report's Markdown as one HTML page, so that report.html holds exactly what report.md holds.

The Markdown is the report's own (analysis/report.py writes it): headings, pipe tables, paragraphs,
bullet lists, fenced blocks, figures `![caption](file.png)` and animation links `- [caption](file.gif)`.
Images are inlined (a self-contained page) or linked to the files beside the page (a committed
example stays small). A table cell's status (success / partial / abort k/n, missing) colours it as
Tables 2-3 colour theirs.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from analysis.render import markdown as md
from analysis.render.tables import NOT_GAIT_MARK, NOT_GAIT_STYLE, STATUS_COLOUR

STYLE = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}
table{border-collapse:collapse;margin:0.5em 0 1em}td,th{border:1px solid #999;padding:3px 8px;text-align:center;font-size:90%}
img{max-width:100%}figure{margin:1.5em 0}figure.anim{display:inline-block;width:320px;margin:0.5em;vertical-align:top}
figcaption{font-size:90%;color:#333}pre{background:#f4f4f4;padding:8px;overflow:auto}code{background:#f4f4f4}"""
IMAGE = re.compile(r"^!\[(?P<cap>[^\]]*)\]\((?P<src>[^)]+)\)$")
LINKED_GIF = re.compile(r"^- \[(?P<cap>[^\]]*)\]\((?P<src>[^)]+\.gif)\)$")
STATUS = re.compile(r"\((" + "|".join(k for k in STATUS_COLOUR if k != "missing") + r") \d+/\d+")


def _inline(text: str) -> str:
    """Escaped text with `code`, **bold** and [text](link) marked up."""
    out = html.escape(text)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)
    return re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r"<a href='\2'>\1</a>", out)


def _src(src: str, base: Path, inline: bool) -> str:
    path = base / src
    if inline and path.is_file():
        mime = "image/gif" if path.suffix == ".gif" else "image/png"
        return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode()}"
    return html.escape(src, quote=True)


def _cell(text: str, head: bool) -> str:
    if head:
        return f"<th>{_inline(text)}</th>"
    m = STATUS.search(text)
    status = m.group(1) if m else "missing" if text == "missing" else None
    hatch = f";{NOT_GAIT_STYLE}" if NOT_GAIT_MARK.search(text) else ""
    style = f" style='background-color:{STATUS_COLOUR[status]}{hatch}'" if status else ""
    return f"<td{style}>{_inline(text)}</td>"


def markdown_page(markdown: str, title: str, base: Path, inline: bool = True) -> str:
    """The page for `markdown`; images relative to `base`, inlined or linked."""
    out: list[str] = []
    table: list[list[str]] = []
    items: list[str] = []
    block: list[str] | None = None
    last_caption = None

    def flush() -> None:
        if table:
            head, *body = table
            out.append("<table><tr>" + "".join(_cell(c, True) for c in head) + "</tr>" + "".join(
                "<tr>" + "".join(_cell(c, False) for c in row) + "</tr>" for row in body) + "</table>")
            table.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>")
            items.clear()

    for line in markdown.splitlines():
        if block is not None:
            if line.startswith("```"):
                out.append(f"<pre>{html.escape(chr(10).join(block))}</pre>")
                block = None
            else:
                block.append(line)
            continue
        if line.startswith("```"):
            flush()
            block = []
            continue
        if line.startswith("|"):
            if items:
                flush()
            if not set(line) <= set("|-: "):
                table.append(md.cells(line))
            continue
        gif, image = LINKED_GIF.match(line), IMAGE.match(line)
        if gif:
            if table:
                flush()
            out.append(f"<figure class='anim'><img src='{_src(gif['src'], base, inline)}' "
                       f"alt='{html.escape(gif['cap'], quote=True)}'><figcaption>{_inline(gif['cap'])}</figcaption></figure>")
            continue
        if line.startswith("- "):
            if table:
                flush()
            items.append(_inline(line[2:]))
            continue
        flush()
        if image:
            last_caption = image["cap"]
            out.append(f"<figure><img src='{_src(image['src'], base, inline)}' alt='{html.escape(last_caption, quote=True)}'>"
                       f"<figcaption>{_inline(last_caption)}</figcaption></figure>")
        elif line.startswith("#"):
            level = min(len(line) - len(line.lstrip("#")), 4)
            out.append(f"<h{level}>{_inline(line.lstrip('#').strip())}</h{level}>")
        elif line.strip() and line.strip() != f"*{last_caption}*":  # a figure's caption line: already shown
            out.append(f"<p>{_inline(line.strip())}</p>")
    flush()
    if block is not None:
        out.append(f"<pre>{html.escape(chr(10).join(block))}</pre>")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head><body>\n" + "\n".join(out) + "\n</body></html>\n")
