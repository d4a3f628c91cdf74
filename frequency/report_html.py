"""Self-contained HTML reports from a small markdown subset, with the figures embedded.

Every report of the project (``railmbs validate``, ``frf``, ``ground``) is first written as a
markdown text (``report.md``) and rendered here into ``report.html``: headings, paragraphs,
``- `` lists, pipe tables, fenced code blocks, ``**bold**`` and ```code``` inline, and images
``![caption](file.png)``. Images are read from the report's folder and embedded as base64
``data:image/png`` URIs (RFC 2397), so the HTML file can be copied or mailed alone; the PNG files
stay beside it. A line ``**Verdict: ...**`` or ``**acceptance: ...**`` at the top is rendered as a
coloured verdict box (class ``verdict``).

This module holds no plotting (figures are made by the ``plotting`` modules and saved as PNG
first) and no physics.
"""
from __future__ import annotations

import base64
import html
import re
import shlex
import sys
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

__all__ = [
    "PNG_MAGIC", "png_data_uri", "markdown_to_html", "provenance_markdown", "write_report",
    "command_line", "md_table",
]

#: the first eight bytes of every PNG file (ISO/IEC 15948, section 5.2)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

_STYLE = (
    "body{font-family:sans-serif;max-width:1200px;margin:auto;padding:0 1em;line-height:1.35}"
    "table{border-collapse:collapse;margin:0.5em 0}"
    "td,th{border:1px solid #bbb;padding:2px 6px;font-size:90%;text-align:left}"
    "td.num{text-align:right;white-space:nowrap;font-variant-numeric:tabular-nums}"
    "th{background:#eee}"
    "img{max-width:100%}figure{margin:1em 0}figcaption{font-size:90%;color:#333}"
    "pre{background:#f4f4f4;padding:6px;overflow-x:auto;font-size:85%}"
    ".verdict{font-size:130%;font-weight:bold;padding:0.5em 0.8em;border-radius:4px;"
    "border:2px solid #888;background:#f4f4f4}"
    ".verdict.pass{border-color:#2a7d2a;background:#e6f4e6}"
    ".verdict.fail{border-color:#b22222;background:#fbe7e7}"
    ".verdict.unresolved{border-color:#b8860b;background:#fdf5e0}"
)

_NUMBER = re.compile(r"^[-+]?\d[\d.]*(e[-+]?\d+)?( \.\. [-+]?\d[\d.]*(e[-+]?\d+)?)?$")
_VERDICT = re.compile(r"^\*\*((?:verdict|acceptance)[^*]*?):\s*([A-Z]+)(.*?)\*\*\s*$", re.I)


def png_data_uri(data: bytes) -> str:
    """``data:image/png;base64,...`` URI of PNG bytes (RFC 2397).

    Raises
    ------
    ValueError
        ``data`` does not start with the PNG signature.
    """
    if not data.startswith(PNG_MAGIC):
        raise ValueError("not a PNG file (the first 8 bytes are not the PNG signature)")
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def command_line(argv: Sequence[str] | None = None) -> str:
    """The command line of this process, shell-quoted (``railmbs frf -o out``)."""
    args = list(sys.argv if argv is None else argv)
    if args:
        args[0] = Path(args[0]).name
    return " ".join(shlex.quote(a) for a in args)


def md_table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> list[str]:
    """Lines of a markdown pipe table (cells converted with ``str``)."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


def provenance_markdown(*, code_version: str, scenario: str | None = None,
                        source: str | None = None, overrides: Sequence[str] = (),
                        argv: Sequence[str] | None = None, extra: dict[str, str] | None = None,
                        ) -> list[str]:
    """The provenance section of a report: code version, scenario, overrides, command line.

    Parameters
    ----------
    code_version : str
        :func:`frequency.results.code_version`.
    scenario, source : str, optional
        Scenario name and where it was read from (file or bundled name).
    overrides : sequence of str
        The ``--set path=value`` overrides applied.
    argv : sequence of str, optional
        Command line (default ``sys.argv``).
    extra : dict, optional
        Further rows (label -> text).
    """
    rows = [("code version", f"`{code_version}`")]
    if scenario is not None:
        rows.append(("scenario", f"`{scenario}`" + (f" (from `{source}`)" if source else "")))
    rows.append(("overrides (--set)",
                 ", ".join(f"`{o}`" for o in overrides) if overrides else "none"))
    rows.append(("command line", f"`{command_line(argv)}`"))
    rows.append(("written (UTC)", time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())))
    rows += list((extra or {}).items())
    return ["## Provenance", "", *md_table(("item", "value"), rows), ""]


def markdown_to_html(md: str, title: str, image_dir: str | Path | None = None) -> str:
    """Render the markdown subset of the reports as one self-contained HTML page.

    Parameters
    ----------
    md : str
        Report text (see the module docstring for the subset).
    title : str
        Page title.
    image_dir : path, optional
        Folder the images' file names are relative to; each is embedded as a data URI. Without
        it (or for a file that does not exist) the image keeps its relative link.
    """
    out = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
           f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>"]
    in_table = in_pre = in_list = False
    for line in md.splitlines():
        if line.startswith("```"):
            out.append("</pre>" if in_pre else "<pre>")
            in_pre = not in_pre
            continue
        if in_pre:
            out.append(html.escape(line))
            continue
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if all(set(c) <= {"-", ":"} and c for c in cells):
                continue
            if not in_table:
                out.append("<table>")
                in_table = True
                out.append("<tr>" + "".join(f"<th>{_inline(c)}</th>" for c in cells) + "</tr>")
            else:
                out.append("<tr>" + "".join(
                    f"<td class='num'>{_inline(c)}</td>" if _NUMBER.match(c)
                    else f"<td>{_inline(c)}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if line.lstrip().startswith("- "):
            if not in_list:
                out.append("<ul>")
                in_list = True
            out.append(f"<li>{_inline(line.lstrip()[2:])}</li>")
            continue
        if in_list:
            out.append("</ul>")
            in_list = False
        m = _VERDICT.match(line.strip())
        if line.startswith("!["):
            out.append(_figure(line, image_dir))
        elif m:
            cls = m.group(2).lower()
            out.append(f"<p class='verdict {html.escape(cls)}' id='verdict'>"
                       f"{_inline(m.group(1))}: {html.escape(m.group(2))}"
                       f"{_inline(m.group(3))}</p>")
        elif line.startswith("#"):
            lvl = min(len(line) - len(line.lstrip("#")), 6)
            out.append(f"<h{lvl}>{_inline(line[lvl:].strip())}</h{lvl}>")
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
    if in_pre:
        out.append("</pre>")
    if in_table:
        out.append("</table>")
    if in_list:
        out.append("</ul>")
    out.append("</body></html>")
    return "\n".join(out)


def _figure(line: str, image_dir: str | Path | None) -> str:
    """``![caption](file)`` as a ``<figure>`` with the image embedded when it can be read."""
    caption = line[2:line.index("](")]
    src = line[line.index("](") + 2:line.rindex(")")]
    uri = src
    if image_dir is not None:
        path = Path(image_dir) / src
        if path.is_file():
            uri = png_data_uri(path.read_bytes())
    return (f"<figure><img src='{html.escape(uri)}' alt='{html.escape(caption or src)}'>"
            f"<figcaption>{_inline(caption)} (<code>{html.escape(src)}</code>)</figcaption>"
            "</figure>")


def _inline(text: str) -> str:
    t = html.escape(text)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    t = re.sub(r"`(.+?)`", r"<code>\1</code>", t)
    return t


def write_report(md: str, out: str | Path, title: str) -> list[Path]:
    """Write ``report.md`` and the self-contained ``report.html`` into the folder ``out``."""
    folder = Path(out)
    (folder / "report.md").write_text(md)
    (folder / "report.html").write_text(markdown_to_html(md, title, folder))
    return [folder / "report.md", folder / "report.html"]
