"""What a reader's browser shows of a built page: Playwright driving the system Chromium (no browser download).

:func:`inspect` opens one page at one window width and returns its problems,
by kind (:data:`CHECKS`). ``tests/test_book.py`` runs it on every page of the
built book and, on a page made with every defect, shows that each kind of
check fails. Run as a script to print the problems of some pages::

    .venv/bin/python tests/browser.py _build/html/notebooks/04_poincare.html
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "book" / "_ext"))
from headless import CHROMIUM, browser, stay_offline, wait_for_math  # noqa: E402  (the book's own tooling)

__all__ = [
    "CHROMIUM",
    "CHECKS",
    "browser",
    "explorer_problems",
    "inspect",
    "open_page",
    "phone_figure_problems",
    "wait_for_math",
]
WIDE, NARROW = 1280, 400  # the widths of a laptop window and a phone

#: Every kind of problem :func:`inspect` reports, and what it means.
CHECKS = {
    "network": "a request left the computer (the book must work offline)",
    "javascript": "a JavaScript error or a console error",
    "raw_tex": "TeX source shown as text (outside MathJax's output, code and scripts)",
    "wide_equation": "a display equation wider than the text column, or over its number (at 1280 px)",
    "overflow": "the page is wider than a 400 px window outside a scroll container",
    "image": "an image that did not load",
    "alt_text": "an image whose alt text is missing or only a file name",
    "glyph": "an animation button without its drawn icon, or with a symbol a font may lack",
    "clipped_line": "a line of code or output wider than its box (cut off or behind a scroll bar, at 1280 px)",
}

_RAW_TEX = r"/\\(?:[a-zA-Z]{2,}|[()\[\]])|\$[^$\s][^$]*\$/"

_JS_RAW_TEX = (
    """() => {
  const skip = 'mjx-container, mjx-assistive-mml, pre, code, script, style, textarea, .highlight, svg';
  const found = [];
  const walk = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = walk.nextNode(); n; n = walk.nextNode()) {
    const el = n.parentElement;
    if (!el || el.closest(skip) || !el.getClientRects().length) continue;
    const m = n.textContent.match("""
    + _RAW_TEX
    + """);
    if (m) found.push(n.textContent.trim().slice(0, 80));
  }
  return found;
}"""
)

_JS_WIDE = """() => {
  const found = [];
  const col = (document.querySelector('article.bd-article') || document.body).getBoundingClientRect();
  for (const m of document.querySelectorAll('mjx-container[display="true"]')) {
    const math = (m.querySelector('mjx-math') || m).getBoundingClientRect();
    const what = m.textContent.slice(0, 50) || (m.closest('[id]') || {}).id;
    if (math.right > col.right + 1 || math.left < col.left - 1 || m.scrollWidth > m.clientWidth + 1)
      found.push(`${Math.round(math.width)} px in a ${Math.round(col.width)} px column: ${what}`);
    const box = m.closest('div.math');
    const no = box && box.querySelector('.eqno');
    if (no) {
      const r = no.getBoundingClientRect();
      const sameLine = r.top < math.bottom && r.bottom > math.top;
      if (sameLine && r.left < math.right - 1) found.push(`equation over its number ${no.textContent.trim()}`);
    }
  }
  return found;
}"""

_JS_OVERFLOW = """() => {
  const vw = document.documentElement.clientWidth, found = [];
  const scrolls = el => {
    for (let a = el.parentElement; a && a !== document.body; a = a.parentElement) {
      const o = getComputedStyle(a).overflowX;  // a box that clips ('hidden', 'clip') hides what it cuts off
      if (o === 'auto' || o === 'scroll') return true;
    }
    return false;
  };
  for (const el of document.body.querySelectorAll('*')) {
    const r = el.getBoundingClientRect();
    if (!r.width || r.right <= vw + 1 || getComputedStyle(el).visibility === 'hidden') continue;
    // off-screen drawers, dialogs and MathJax's clipped copy for screen readers are not on the page
    const away = '[aria-hidden="true"], .bd-sidebar-primary, .bd-sidebar-secondary, dialog, mjx-assistive-mml';
    if (el.closest(away)) continue;
    if (scrolls(el)) continue;
    found.push(`${el.tagName.toLowerCase()}.${[...el.classList].join('.')} reaches ${Math.round(r.right)} px`);
    if (found.length > 4) break;
  }
  if (document.documentElement.scrollWidth > vw + 1 && !found.length)
    found.push(`the page is ${document.documentElement.scrollWidth} px wide`);
  return found;
}"""

_JS_IMAGES = """async () => {
  const imgs = [...document.images];
  imgs.forEach(i => { i.loading = 'eager'; });
  await Promise.all(imgs.map(i => i.decode().catch(() => null)));
  const name = /^[^ ]*\\.(png|jpe?g|svg|gif)$/i;
  return {
    image: imgs.filter(i => !i.complete || !i.naturalWidth).map(i => i.src.slice(-70)),
    alt_text: imgs.filter(i => i.closest('article') && !i.closest('.animation'))
                  .filter(i => !(i.alt || '').trim() || name.test(i.alt.trim())).map(i => i.src.slice(-70)),
  };
}"""

_JS_CLIPPED = """() => [...document.querySelectorAll('article pre')]
  .filter(e => e.getClientRects().length && e.scrollWidth > e.clientWidth + 1)
  .map(e => e.textContent.split('\\n').reduce((a, l) => (l.length > a.length ? l : a), '').trim().slice(0, 70))"""

_JS_GLYPHS = """() => {
  const found = [];
  for (const b of document.querySelectorAll('.animation button, .anim-buttons button')) {
    const svg = b.querySelector('svg'), r = svg && svg.getBoundingClientRect();
    if (!svg || r.width < 4 || r.height < 4) found.push(`a button without a drawn icon: ${b.outerHTML.slice(0, 60)}`);
    const symbol = /[\\u2300-\\u23ff\\u25a0-\\u25ff\\ue000-\\uf8ff]/;
    if (symbol.test(b.textContent)) found.push(`a symbol glyph: ${b.textContent}`);
  }
  return found;
}"""


def open_page(b, url, width):
    """Open ``url`` in a new window ``width`` px wide; returns the page and its network/JavaScript problems."""
    context = b.new_context(viewport={"width": width, "height": 900})
    page = context.new_page()
    problems = {"network": [], "javascript": []}
    page.on("pageerror", lambda e: problems["javascript"].append(f"uncaught: {e}"))
    page.on("console", lambda m: m.type == "error" and problems["javascript"].append(m.text[:200]))
    stay_offline(page, problems["network"].append)
    page.goto(url, wait_until="load")
    wait_for_math(page)
    return page, problems


def inspect(b, path, width) -> dict:
    """The problems of the page at ``path`` in a window ``width`` px wide: ``{kind: [what, ...]}`` (see CHECKS)."""
    page, problems = open_page(b, Path(path).resolve().as_uri(), width)
    try:
        problems["raw_tex"] = page.evaluate(_JS_RAW_TEX)
        problems.update(page.evaluate(_JS_IMAGES))
        problems["glyph"] = page.evaluate(_JS_GLYPHS)
        problems["wide_equation"] = page.evaluate(_JS_WIDE) if width >= WIDE else []
        problems["clipped_line"] = page.evaluate(_JS_CLIPPED) if width >= WIDE else []
        problems["overflow"] = page.evaluate(_JS_OVERFLOW) if width <= NARROW else []
    finally:
        page.context.close()
    return problems


_JS_PHONE_FIGURES = """async () => {
  const article = document.querySelector('article.bd-article') || document.body;
  const found = [];
  const boxes = 'div.cell_output, div.cell_output div.output, figure, .animation, div.cell_output > div';
  for (const el of article.querySelectorAll(boxes)) {
    if (el.getClientRects().length && el.scrollWidth > el.clientWidth + 1) {
      const what = `${el.tagName.toLowerCase()}.${[...el.classList].join('.')}`;
      found.push(`${what} scrolls sideways: ${el.scrollWidth} px of content in ${el.clientWidth} px`);
    }
  }
  const doc = document.documentElement;
  if (doc.scrollWidth > doc.clientWidth + 1) found.push(`the page scrolls sideways: ${doc.scrollWidth} px wide`);
  const imgs = [...article.querySelectorAll('div.cell_output img, figure img')].filter(i => /\\.png$/i.test(i.src));
  imgs.forEach(i => { i.loading = 'eager'; });
  await Promise.all(imgs.map(i => i.decode().catch(() => null)));
  const shown = imgs.filter(i => i.getClientRects().length && !i.closest('.qg-print-only'))
    .map(i => ({src: i.src, width: i.getBoundingClientRect().width, natural: i.naturalWidth}));
  return {found, shown};
}"""


def phone_figure_problems(b, path, width=NARROW) -> list:
    """What a phone shows badly of the figures on the page at ``path`` (a window ``width`` px wide).

    An output box, figure or animation that scrolls sideways, a page wider
    than the window, and every PNG of a cell whose smallest text, shown at
    its width on the page, is below
    :data:`quadgait.figures.display.MIN_TEXT_PX`: the text size comes from
    the PNG's own record of its smallest font and dpi, written by the
    book's figure check (an image without that record is a problem too).
    """
    from urllib.parse import unquote, urlparse

    from quadgait.figures import display  # start-up: only the figure checks need it

    page, problems = open_page(b, Path(path).resolve().as_uri(), width)
    try:
        seen = page.evaluate(_JS_PHONE_FIGURES)
    finally:
        page.context.close()
    found = list(seen["found"])
    for img in seen["shown"]:
        name = Path(unquote(urlparse(img["src"]).path))
        if not name.exists() or not img["natural"]:
            found.append(f"{name.name}: not loaded")
            continue
        meta = display.png_metadata(name.read_bytes())
        if display.META_MIN_TEXT not in meta or display.META_DPI not in meta:
            found.append(f"{name.name}: no record of its text size (not drawn through quadgait.figures.display)")
            continue
        pt, dpi = float(meta[display.META_MIN_TEXT]), float(meta[display.META_DPI])
        px = pt / 72 * dpi * img["width"] / img["natural"]
        if px < display.MIN_TEXT_PX:
            found.append(
                f"{name.name}: smallest text {pt:g} pt shows at {px:.1f} px ({img['natural']} px wide PNG shown "
                f"{img['width']:.0f} px wide)"
            )
    return found


def explorer_problems(b, path, width=WIDE) -> list:
    """What is wrong with the interactive atlas on the page at ``path``: it must answer a hover and a click."""
    page, problems = open_page(b, Path(path).resolve().as_uri(), width)
    found = [f"JavaScript: {m}" for m in problems["javascript"]]
    try:
        points = page.locator(".qg-explorer circle.qg-pt")
        if points.count() < 100:
            return found + [f"only {points.count()} gaits in the interactive atlas"]
        point = points.nth(points.count() // 2)
        point.scroll_into_view_if_needed()
        # families that share a curve (pronking, P2 and the pace all lie at zero pitch rate) overlap: the hover
        # goes to whichever gait is drawn on top there, as a reader's pointer would
        point.hover(force=True)
        tip = page.locator(".qg-explorer .qg-tip")
        text = tip.inner_text(timeout=2000) if tip.is_visible() else ""
        for word in ("apex speed", "period", "duty factors", "largest multiplier"):
            if word not in text:
                found.append(f"hovering a gait does not show its {word} (the tip reads {text[:60]!r})")
        point.click(force=True)
        drawn = page.locator(".qg-explorer svg.qg-keyframes line").count()
        caption = page.locator(".qg-explorer .qg-caption").inner_text()
        if drawn < 10 or "apex speed" not in caption:
            found.append(f"clicking a gait draws {drawn} lines of keyframes (caption {caption[:50]!r})")
    finally:
        page.context.close()
    return found


if __name__ == "__main__":
    with browser() as b:
        for arg in sys.argv[1:]:
            for width in (WIDE, NARROW):
                found = {k: v for k, v in inspect(b, arg, width).items() if v}
                print(arg, width, found or "no problems")
