"""A report's Markdown as one HTML page, so that report.html holds exactly what report.md holds.

markdown-it-py parses the report's own Markdown (analysis/report.py writes it: headings, pipe tables,
paragraphs, lists, fenced blocks). Two things are the report's own: a figure `![caption](file.png)`
(its `*caption*` line below it shown once) and an animation link `- [caption](file.gif)` (or `.mp4`,
a looping video) become figures, their images inlined (a self-contained page) or linked to the files
beside the page (a committed example stays small); and a table cell's status (success / partial / abort / stood k/n,
missing) colours it as Tables 2-3 colour theirs, hatched where the policy does not run its gait.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from markdown_it import MarkdownIt

from analysis.render.tables import NOT_GAIT_MARK, NOT_GAIT_STYLE, STATUS_COLOUR

STYLE = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}
table{border-collapse:collapse;margin:0.5em 0 1em}td,th{border:1px solid #999;padding:3px 8px;text-align:center;font-size:90%}
img,video{max-width:100%}figure{margin:1.5em 0}figure.anim{display:inline-block;width:320px;margin:0.5em;vertical-align:top}
figcaption{font-size:90%;color:#333}pre{background:#f4f4f4;padding:8px;overflow:auto}code{background:#f4f4f4}"""
IMAGE = re.compile(r"^!\[(?P<cap>[^\]]*)\]\((?P<src>[^)]+)\)$")
LINKED_ANIMATION = re.compile(r"^- \[(?P<cap>[^\]]*)\]\((?P<src>[^)]+\.(?:gif|mp4))\)$")
MIME = {".gif": "image/gif", ".mp4": "video/mp4", ".png": "image/png"}
STATUS = re.compile(r"\((" + "|".join(k for k in STATUS_COLOUR if k != "missing") + r") \d+/\d+")


def _parser() -> MarkdownIt:
    return MarkdownIt("commonmark", {"html": True}).enable("table")


def _src(src: str, base: Path, inline: bool) -> str:
    path = base / src
    if inline and path.is_file():
        return f"data:{MIME.get(path.suffix.lower(), 'image/png')};base64,{base64.b64encode(path.read_bytes()).decode()}"
    return html.escape(src, quote=True)


def _figure(cap: str, src: str, css: str, parser: MarkdownIt) -> str:
    """A figure as one raw HTML block (a blank line ends it), its caption rendered as Markdown."""
    klass = f" class='{css}'" if css else ""
    alt = html.escape(cap, quote=True)
    # a video names its type in the data URI or its file's suffix; it plays on its own, silent, looping
    media = (f"<video src='{src}' title='{alt}' autoplay loop muted playsinline></video>"
             if src.startswith("data:video/") or src.lower().endswith(".mp4") else f"<img src='{src}' alt='{alt}'>")
    return (f"<figure{klass}>{media}"
            f"<figcaption>{parser.renderInline(cap)}</figcaption></figure>\n")


def _with_figures(markdown: str, base: Path, inline: bool, parser: MarkdownIt) -> str:
    """The Markdown with its figure and animation lines as HTML figures."""
    out, caption = [], None
    for line in markdown.splitlines():
        anim, image = LINKED_ANIMATION.match(line), IMAGE.match(line)
        if anim:
            out.append(_figure(anim["cap"], _src(anim["src"], base, inline), "anim", parser))
        elif image:
            caption = image["cap"]
            out.append(_figure(caption, _src(image["src"], base, inline), "", parser))
        elif caption is not None and line.strip() == f"*{caption}*":
            caption = None  # the figure's caption line: already shown under it
        else:
            out.append(line)
    return "\n".join(out)


def _cell_style(text: str) -> str | None:
    m = STATUS.search(text)
    status = m.group(1) if m else "missing" if text == "missing" else None
    if status is None:
        return None
    hatch = f";{NOT_GAIT_STYLE}" if NOT_GAIT_MARK.search(text) else ""
    return f"background-color:{STATUS_COLOUR[status]}{hatch}"


def markdown_page(markdown: str, title: str, base: Path, inline: bool = True) -> str:
    """The page for `markdown`; images relative to `base`, inlined or linked."""
    parser = _parser()
    tokens = parser.parse(_with_figures(markdown, base, inline, parser))
    for tok, content in zip(tokens, tokens[1:]):
        if tok.type == "td_open" and (style := _cell_style(content.content)):
            tok.attrSet("style", style)
    body = parser.renderer.render(tokens, parser.options, {})
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head><body>\n{body}</body></html>\n")
