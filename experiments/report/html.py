"""The report as one HTML page (report.html beside report.md): the same Markdown, turned
into HTML by a converter of exactly the subset the report writes (headings, paragraphs,
lists, tables, inline code and bold, images, video links), with every figure inlined as a
base64 PNG and every video a ``<video>`` playing the file beside the page. The page loads
nothing else, so it opens from a folder, an archive or a web server alike."""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Iterator, Sequence
from pathlib import Path

__all__ = ["STYLE", "inline", "markdown_to_html", "report_html"]

STYLE = """
body { font-family: system-ui, sans-serif; max-width: 80rem; margin: 2rem auto;
       padding: 0 1rem; line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 0.8rem 0; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: left; }
th { background: #f3f3f3; }
code { background: #f3f3f3; padding: 0 0.2rem; }
figure { margin: 0.8rem 0; }
img { max-width: 100%; }
.videos { display: grid; grid-template-columns: repeat(auto-fill, minmax(18rem, 1fr));
          gap: 1rem; }
video { width: 100%; background: #000; }
"""

_IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\((?P<src>[^)]+\.png)\)$")
_VIDEO = re.compile(r"^(?P<caption>.*?):? ?\[(?P<text>[^\]]+)\]\((?P<src>[^)]+\.(?:mp4|webm))\)$")
_CODE = re.compile(r"`([^`]+)`")
_BOLD = re.compile(r"\*\*([^*]+)\*\*")
_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")


def inline(text: str) -> str:
    """Inline Markdown as HTML: escaped text, ``code``, **bold** and [links](url).

    >>> inline("**yes** `sim.vr` < 3 [docs](docs/a.md)")
    '<strong>yes</strong> <code>sim.vr</code> &lt; 3 <a href="docs/a.md">docs</a>'
    """
    escaped = html.escape(text, quote=False).replace("\\|", "|")
    escaped = _CODE.sub(r"<code>\1</code>", escaped)
    escaped = _BOLD.sub(r"<strong>\1</strong>", escaped)
    return _LINK.sub(lambda m: f'<a href="{html.escape(m[2])}">{m[1]}</a>', escaped)


def _cells(line: str) -> list[str]:
    # Split on | not escaped as \|; drop the empty cells outside the first and last bar.
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def _table(lines: Sequence[str]) -> str:
    head = "".join(f"<th>{inline(c)}</th>" for c in _cells(lines[0]))
    body = "".join("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in _cells(row)) + "</tr>\n"
                   for row in lines[2:])
    return f"<table>\n<thead><tr>{head}</tr></thead>\n<tbody>\n{body}</tbody>\n</table>"


def _image(alt: str, src: str, root: Path) -> str:
    data = base64.b64encode((root / src).read_bytes()).decode("ascii")
    return (f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'
            f"<figcaption>{html.escape(alt)}</figcaption></figure>")


def _video(caption: str, src: str) -> str:
    kind = "video/webm" if src.endswith(".webm") else "video/mp4"
    return (f'<figure><video controls muted preload="auto" loop>'
            f'<source src="{html.escape(src)}" type="{kind}"></video>'
            f"<figcaption>{inline(caption)}</figcaption></figure>")


def _blocks(lines: Sequence[str]) -> Iterator[tuple[str, list[str]]]:
    """(kind, lines) of each block: heading, table, list, image, video or paragraph."""
    i = 0
    while i < len(lines):
        line = lines[i]
        kind = ("blank" if not line.strip() else "heading" if line.startswith("#")
                else "table" if line.startswith("|") else "list" if line.startswith("- ")
                else "image" if _IMAGE.match(line) else "video" if _VIDEO.match(line)
                else "paragraph")
        j = i + 1
        if kind in ("table", "list", "video", "paragraph"):
            while j < len(lines) and lines[j].strip() and _same_block(kind, lines[j]):
                j += 1
        yield kind, list(lines[i:j])
        i = j


def _same_block(kind: str, line: str) -> bool:
    if kind == "table":
        return line.startswith("|")
    if kind == "list":
        return line.startswith("- ")
    if kind == "video":
        return bool(_VIDEO.match(line))
    return not (line.startswith(("#", "|", "- ")) or _IMAGE.match(line) or _VIDEO.match(line))


def markdown_to_html(text: str, root: Path) -> str:
    """The body of the page for the report's Markdown; images are read from ``root``."""
    parts: list[str] = []
    for kind, lines in _blocks(text.splitlines()):
        if kind == "heading":
            level = min(len(lines[0]) - len(lines[0].lstrip("#")), 6)
            parts.append(f"<h{level}>{inline(lines[0][level:].strip())}</h{level}>")
        elif kind == "table":
            parts.append(_table(lines))
        elif kind == "list":
            parts.append("<ul>\n" + "".join(f"<li>{inline(x[2:])}</li>\n" for x in lines)
                         + "</ul>")
        elif kind == "image":
            match = _IMAGE.match(lines[0])
            assert match is not None
            parts.append(_image(match["alt"], match["src"], root))
        elif kind == "video":
            found = [m for m in map(_VIDEO.match, lines) if m is not None]
            parts.append('<div class="videos">\n' + "\n".join(
                _video(m["caption"] or m["text"], m["src"]) for m in found) + "\n</div>")
        elif kind == "paragraph":
            parts.append(f"<p>{inline(' '.join(lines))}</p>")
    return "\n".join(parts)


def report_html(markdown: str, root: Path, title: str) -> str:
    """The whole page: the report's Markdown as HTML, figures inlined from ``root``."""
    return ("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<link rel=\"icon\" href=\"data:,\">\n"
            f"<style>{STYLE}</style>\n</head>\n<body>\n{markdown_to_html(markdown, root)}\n"
            "</body>\n</html>\n")
