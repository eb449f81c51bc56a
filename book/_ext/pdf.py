"""``make pdf``: the whole book as one PDF, printed by headless Chromium from the built HTML (no TeX needed).

The pages are read in the order of ``_toc.yml``; their article bodies go
into one document, after a title page and a table of contents. Every id
gets its page's prefix, so that links between chapters become links inside
the PDF; images are referred to by absolute path. Scripts are left out:
MathJax (shipped with the book) typesets the document once, animations
print as the strip of frames that :func:`quadgait.figures.drawing.animation_html`
puts after each player, and the interactive atlas gives way to the static
figure. Chromium prints A4 pages with page numbers and PDF bookmarks from
the headings::

    python book/_ext/pdf.py [--html _build/html] [--out _build/pdf/quadgait.pdf]
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path
from urllib.parse import urljoin, urlsplit

import yaml
from bs4 import BeautifulSoup

sys.path.insert(0, str(Path(__file__).resolve().parent))
import headless  # noqa: E402  (beside this file)

ROOT = Path(__file__).resolve().parents[2]

STYLE = """
@page { size: A4; margin: 16mm 15mm 18mm 15mm; }
html { font-size: 10.5pt; }
body { background: white; }
main.qg-pdf, section.qg-pdf-page, section.qg-pdf-page > article { display: block; width: 100%; max-width: none; }
section.qg-pdf-page { break-before: page; }
.qg-pdf-title { text-align: center; padding-top: 30vh; }
.qg-pdf-title h1 { font-size: 2.2em; }
.qg-pdf-toc { list-style: none; padding-left: 0; }
.qg-pdf-toc li { margin: 0.15em 0; }
.qg-pdf-toc .part { font-weight: bold; margin-top: 0.8em; list-style: none; }
pre, .highlight pre { white-space: pre-wrap; word-break: break-word; }
img { max-width: 100% !important; break-inside: avoid; }
figure, .cell_output { break-inside: avoid; }
a.headerlink, .qg-explorer, .animation, button { display: none !important; }
.qg-print-only { display: block !important; }
"""


def toc_pages(root: Path = ROOT) -> list:
    """``[(part caption or None, file), ...]`` in the book's order (``_toc.yml``)."""
    toc = yaml.safe_load((root / "_toc.yml").read_text())
    out = [(None, toc["root"])]

    def walk(caption, entries):
        for e in entries:
            if "file" in e:
                out.append((caption, e["file"]))
            walk(caption, e.get("sections", []))

    for part in toc.get("parts", []):
        walk(part.get("caption"), part.get("chapters", []))
    return out


def _slug(name: str) -> str:
    return "p-" + re.sub(r"[^A-Za-z0-9]+", "-", name)


def _page_body(html: Path, name: str, pages: set):
    """The article of one built page, with prefixed ids, links inside the PDF, absolute images; and its title."""
    path = html / f"{name}.html"
    soup = BeautifulSoup(path.read_text(encoding="utf-8"), "html.parser")
    article = soup.select_one("article.bd-article") or soup.body
    for tag in article.select("script, a.headerlink, .qg-explorer, .animation, .prev-next-area, noscript"):
        tag.decompose()
    base = path.as_uri()
    prefix = _slug(name)
    for tag in article.find_all(id=True):
        tag["id"] = f"{prefix}--{tag['id']}"
    for tag in article.find_all(["img", "source"], src=True):
        if not tag["src"].startswith("data:"):
            tag["src"] = urljoin(base, tag["src"])
    for tag in article.find_all("a", href=True):
        url = urlsplit(urljoin(base, tag["href"]))
        if url.scheme != "file":
            continue
        target = Path(url.path)
        try:
            rel = target.relative_to(html).with_suffix("").as_posix()
        except ValueError:
            continue
        if rel in pages:
            tag["href"] = f"#{_slug(rel)}" + (f"--{url.fragment}" if url.fragment else "")
        else:
            tag["href"] = url.geturl()
    for tag in article.find_all("details"):
        tag["open"] = ""
    title = article.find("h1")
    return article, (title.get_text(" ", strip=True).rstrip("#").strip() if title else name)


def combined(html: Path, root: Path = ROOT) -> str:
    """The whole book as one HTML document (see the module's docstring)."""
    order = toc_pages(root)
    names = {name for _, name in order}
    config = yaml.safe_load((root / "_config.yml").read_text())
    static = (html / "_static").as_uri()
    head = [
        '<meta charset="utf-8">',
        f"<title>{config.get('title', 'book')}</title>",
        *(
            f'<link rel="stylesheet" href="{static}/{css}">'
            for css in (
                "styles/theme.css",
                "styles/pydata-sphinx-theme.css",
                "pygments.css",
                "styles/sphinx-book-theme.css",
                "exercise.css",
                "sphinx-design.min.css",
                "quadgait.css",
            )
            if (html / "_static" / css).exists()
        ),
        *(f'<link rel="stylesheet" href="{p.as_uri()}">' for p in sorted((html / "_static").glob("mystnb.*.css"))),
        f"<style>{STYLE}</style>",
        '<script>window.MathJax = {"options": {"processHtmlClass": "tex2jax_process|mathjax_process|math|output_area"}}'
        "</script>",
        f'<script defer src="{static}/mathjax/tex-chtml.js"></script>',
    ]
    bodies, toc, last_part = [], ['<ul class="qg-pdf-toc">'], None
    for part, name in order:
        article, title = _page_body(html, name, names)
        if part != last_part and part:
            toc.append(f'<li class="part">{part}</li>')
            last_part = part
        toc.append(f'<li><a href="#{_slug(name)}">{title}</a></li>')
        bodies.append(
            f'<section class="qg-pdf-page" id="{_slug(name)}"><article class="bd-article">{article}</article></section>'
        )
    toc.append("</ul>")
    title_page = (
        f'<div class="qg-pdf-title"><h1>{config.get("title", "")}</h1><p>{config.get("author", "")}</p>'
        f"<p>{config.get('copyright', '')}</p></div>"
    )
    contents = f'<section class="qg-pdf-page"><h1>Contents</h1>{"".join(toc)}</section>'
    return (
        f"<!DOCTYPE html><html lang='en' data-theme='light'><head>{''.join(head)}</head>"
        f'<body><main class="qg-pdf">{title_page}{contents}{"".join(bodies)}</main></body></html>'
    )


_REPORT = """() => {
  const bad = [...document.querySelectorAll('.math')].filter(m => !m.querySelector('mjx-container'));
  return {
    formulas: document.querySelectorAll('mjx-container').length,
    untypeset: bad.length,
    example: bad.length ? bad[0].textContent.slice(0, 80) : '',
    images: document.images.length,
    broken_images: [...document.images].filter(i => !i.complete || !i.naturalWidth).length,
    strips: document.querySelectorAll('.qg-print-only img').length,
    pages: document.querySelectorAll('section.qg-pdf-page[id^="p-"]').length,  // not the contents
  };
}"""


def print_pdf(document: Path, out: Path, timeout_s: float = 600) -> dict:
    """Print ``document`` (an HTML file) to ``out`` with the system Chromium, after MathJax has typeset it.

    Returns what the printed document holds (formulas, images, frame strips, pages of the book); stops with
    an error, and writes nothing, if a formula was left untypeset.
    """
    if headless.CHROMIUM is None:
        sys.exit("make pdf needs Chromium: apt-get install chromium")
    with headless.browser() as browser:
        page = browser.new_page()
        headless.stay_offline(page)
        page.goto(document.as_uri(), wait_until="load", timeout=timeout_s * 1000)
        headless.wait_for_math(page, timeout=timeout_s * 1000)
        page.emulate_media(media="print")
        report = page.evaluate(_REPORT)
        if report["untypeset"]:
            sys.exit(f"make pdf: {report['untypeset']} formulas were not typeset, e.g. {report['example']!r}")
        footer = (
            '<div style="font-size: 8px; width: 100%; text-align: center; color: #555">'
            '<span class="pageNumber"></span> / <span class="totalPages"></span></div>'
        )
        tmp = out.with_suffix(".pdf.part")
        page.pdf(
            path=str(tmp),
            format="A4",
            print_background=True,
            outline=True,
            tagged=True,
            display_header_footer=True,
            header_template="<span></span>",
            footer_template=footer,
            margin={"top": "16mm", "bottom": "18mm", "left": "15mm", "right": "15mm"},
        )
        tmp.replace(out)  # never a half-written PDF under the final name
        return report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--html", type=Path, default=ROOT / "_build" / "html", help="the built HTML book")
    ap.add_argument("--out", type=Path, default=ROOT / "_build" / "pdf" / "quadgait.pdf", help="the PDF to write")
    args = ap.parse_args(argv)
    html = args.html.resolve()
    if not (html / "index.html").exists():
        sys.exit(f"no built book in {html}: run make book first")
    t0 = time.perf_counter()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    document = args.out.resolve().with_suffix(".html")
    document.write_text(combined(html), encoding="utf-8")
    report = print_pdf(document, args.out.resolve())
    report["bytes"] = args.out.stat().st_size
    args.out.with_suffix(".json").write_text(json.dumps(report, indent=1) + "\n")
    print(
        f"{args.out}: {report['bytes'] / 2**20:.1f} MiB in {time.perf_counter() - t0:.0f} s; "
        f"{report['pages']} pages of the book, {report['formulas']} formulas, {report['images']} images "
        f"({report['strips']} animation strips)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
