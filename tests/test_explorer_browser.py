"""The interactive atlas in a reader's Chromium (tests/browser.py), without the built book.

The widget's HTML for the default atlas is written to a file and opened at
1280 px and at 400 px, in one browser. Pointing at a gait must name that
gait, whichever family lies close to it; the legend's buttons must show and
hide families, for the pointer too; at 400 px the text must stay readable
and the page must not scroll sideways. Where each gait is drawn is read
from the page (its dot and the SVG's own transform to the screen), and
checked against the gait's numbers. Skipped with a reason when Chromium or
Playwright is missing, like tests/test_book.py.
"""

import importlib.util
import re

import numpy as np
import pytest

import browser
from quadgait.figures.explorer import atlas_explorer
from quadgait.figures.plotting import FAMILY_COLORS
from quadgait.gaits.families import FAMILIES
from quadgait.model.layout import DPHI, DX

pytestmark = pytest.mark.skipif(
    browser.CHROMIUM is None or importlib.util.find_spec("playwright") is None,
    reason="Chromium or Playwright is not installed (apt-get install chromium; pip install -r requirements.txt)",
)

PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>interactive atlas</title></head><body>
{}
</body></html>
"""
SMALLEST_TEXT = 11  # CSS px
UNAMBIGUOUS = 2.0  # CSS px: a gait this close to one of another family could be either under a pointer

# Every gait's dot, where the page draws its centre (client coordinates, through the SVG's transform to the screen)
_JS_DOTS = """() => {
  const plot = document.querySelector('.qg-explorer svg.qg-plot'), m = plot.getScreenCTM();
  const data = JSON.parse(document.querySelector('.qg-explorer script[type="application/json"]').textContent);
  return {points: data.points.map(p => [p.f, p.dx, p.dphi]), dots: [...plot.querySelectorAll('circle.qg-pt')].map(c => {
    const q = new DOMPoint(c.cx.baseVal.value, c.cy.baseVal.value).matrixTransform(m);
    return [+c.dataset.i, q.x, q.y, c.getClientRects().length > 0 && getComputedStyle(c).display !== 'none'];
  })};
}"""

# The smallest text the widget shows, in CSS px: an SVG text's font size times its scale on the screen
_JS_SMALLEST_TEXT = """() => {
  let small = Infinity, what = '';
  for (const e of document.querySelectorAll('.qg-explorer *')) {
    if (!e.getClientRects().length || ['STYLE', 'SCRIPT'].includes(e.tagName)) continue;
    if (![...e.childNodes].some(n => n.nodeType === 3 && n.textContent.trim())) continue;
    const r = e.getBoundingClientRect();
    if (!r.width || !r.height) continue;
    let size = parseFloat(getComputedStyle(e).fontSize);
    if (e instanceof SVGElement) { const m = e.getScreenCTM(); size *= Math.hypot(m.a, m.b); }
    if (size < small) [small, what] = [size, e.textContent.trim().slice(0, 30)];
  }
  return [small, what];
}"""

# The boxes of the labels shown on the diagram (families' names, junctions' letters) and of the junctions' dots
_JS_LABELS = """() => {
  const box = e => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
  const plot = document.querySelector('.qg-explorer svg.qg-plot');
  const shown = e => e.getClientRects().length > 0;
  return {labels: [...plot.querySelectorAll('text')].filter(t => shown(t) && /^[A-Z][A-Z0-9]?$/.test(t.textContent))
                   .map(t => [t.textContent, box(t)]),
          junctions: [...plot.querySelectorAll('circle.qg-junction')].filter(shown).map(box)};
}"""


@pytest.fixture(scope="module")
def widget(atlas, tmp_path_factory):
    """The widget for the default atlas on a page of its own."""
    path = tmp_path_factory.mktemp("explorer") / "atlas.html"
    path.write_text(PAGE.format(atlas_explorer(atlas)), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def chromium():
    with browser.browser() as b:
        yield b


@pytest.fixture(scope="module", params=[browser.WIDE, browser.NARROW], ids=["1280px", "400px"])
def page(chromium, widget, request):
    page, problems = browser.open_page(chromium, widget.as_uri(), request.param)
    yield page
    page.context.close()
    assert problems == {"network": [], "javascript": []}


def _dots(page):
    """The gaits the page holds ([family, dx, dphi]) and their dots on the screen: index -> (x, y, shown)."""
    got = page.evaluate(_JS_DOTS)
    return got["points"], {i: (x, y, shown) for i, x, y, shown in got["dots"]}


def _index(points, label, z):
    """The index in the widget's data of the gait ``z`` of family ``label``."""
    k = min(
        (i for i, p in enumerate(points) if p[0] == label),
        key=lambda i: abs(points[i][1] - z[DX]) + abs(points[i][2] - z[DPHI]),
    )
    assert abs(points[k][1] - z[DX]) < 1e-4 and abs(points[k][2] - z[DPHI]) < 1e-4, (
        f"{label}: the gait is not in the widget"
    )
    return k


def _gaits(atlas, points, dots):
    """For each family, two gaits as (z, index in the widget's data): its typical one (or median one), and the one
    closest on the screen to a gait of another family (but not so close that a pointer could not tell them apart)."""
    xy = np.array([dots[i][:2] for i in range(len(points))])
    fam = np.array([p[0] for p in points])
    out = {}
    for label in atlas.families:
        # (typical() knows the paper's nine families; P2 and the pace at their median speed)
        typical = atlas.typical(label) if label in FAMILIES else atlas.point(label)
        mine = np.flatnonzero(fam == label)
        d = np.linalg.norm(xy[mine, None, :] - xy[None, fam != label, :], axis=2).min(axis=1)
        tight = mine[np.argmin(np.where(d >= UNAMBIGUOUS, d, np.inf))]
        k = _index(points, label, typical)
        out[label] = [(typical, k), (atlas.families[label][tight - mine[0]], int(tight))]
    return out


def _point_at(page, x, y):
    """Move the mouse to (x, y) and read the panel: (family, apex speed as shown) or None; and the panel's box."""
    page.mouse.move(x, y)
    tip = page.locator(".qg-explorer .qg-tip")
    if not tip.is_visible():
        return None, None
    text = tip.inner_text()
    m = re.match(r"(\S+), apex speed (-?\d+\.\d+)", text)
    assert m, f"the tip reads {text[:60]!r}"
    return (m.group(1), m.group(2)), tip.bounding_box()


def test_the_dots_are_where_the_gaits_are(atlas, page):
    # the dots are one affine map of the gaits' apex speed and pitch rate, the same for every family
    points, dots = _dots(page)
    first = {}
    for i, p in enumerate(points):
        first.setdefault(p[0], i)
    z = np.array([atlas.families[p[0]][i - first[p[0]]] for i, p in enumerate(points)])
    np.testing.assert_allclose([p[1] for p in points], z[:, DX], atol=1e-4)  # the widget's data, in its order
    xy = np.array([dots[i][:2] for i in range(len(points))])
    for axis, q in ((0, DX), (1, DPHI)):
        fit = np.polyfit(z[:, q], xy[:, axis], 1)
        assert np.abs(np.polyval(fit, z[:, q]) - xy[:, axis]).max() < 0.1  # the SVG keeps 0.1 unit


def test_pointing_at_a_gait_names_it(atlas, page):
    points, dots = _dots(page)
    wrong = []
    for label, gaits in _gaits(atlas, points, dots).items():
        for z, k in gaits:
            x, y, _ = dots[k]
            got, tip = _point_at(page, x, y)
            expected = (label, f"{z[DX]:.3f}")
            if got != expected:
                wrong.append(f"{expected} at ({x:.0f}, {y:.0f}) px answered {got}")
            elif tip["x"] - 6 < x < tip["x"] + tip["width"] + 6 and tip["y"] - 6 < y < tip["y"] + tip["height"] + 6:
                wrong.append(f"the tip covers the gait {expected} it describes")
    assert not wrong, "; ".join(wrong)
    # and the tip covers no gait at all: it is kept off the diagram
    x, y, _ = dots[len(points) // 2]
    _, tip = _point_at(page, x, y)
    covered = [
        i for i, (u, v, _) in dots.items() if 0 < u - tip["x"] < tip["width"] and 0 < v - tip["y"] < tip["height"]
    ]
    assert not covered, f"the tip covers {len(covered)} gaits"


def test_the_legend_shows_and_hides_each_family(atlas, page):
    points, dots = _dots(page)
    gaits = _gaits(atlas, points, dots)
    keys = page.locator(".qg-explorer button.qg-key")
    assert sorted(keys.all_inner_texts()) == sorted(atlas.families)
    for label, [(z, k), _] in gaits.items():
        key = page.locator(f'.qg-explorer button.qg-key[data-f="{label}"]')
        if label == "HE":  # from the keyboard too
            key.focus()
            page.keyboard.press("Enter")
        else:
            key.click()
        assert key.get_attribute("aria-pressed") == "false"
        _, now = _dots(page)
        assert not any(now[i][2] for i, p in enumerate(points) if p[0] == label), f"{label}'s gaits still shown"
        x, y, _ = dots[k]
        got, _ = _point_at(page, x, y)
        assert got is None or got[0] != label, f"pointing where {label} is hidden picks it"
        key.click()
        assert key.get_attribute("aria-pressed") == "true"
        assert _point_at(page, x, y)[0] == (label, f"{z[DX]:.3f}")


def test_pronking_is_drawn_over_p2_and_the_pace(page):
    order = page.evaluate(
        "() => [...document.querySelectorAll('.qg-explorer svg.qg-plot polyline')].map(l => l.getAttribute('stroke'))"
    )
    last = {c: i for i, c in enumerate(order)}  # the last line drawn in each colour
    assert last[FAMILY_COLORS["PF"]] > max(last[FAMILY_COLORS["P2"]], last[FAMILY_COLORS["GP"]])


def test_no_label_overlaps_another_or_a_junction(page):
    found = page.evaluate(_JS_LABELS)
    labels, junctions = found["labels"], found["junctions"]
    assert len(labels) >= 11
    overlaps = [
        f"{a} on {b}"
        for n, (a, ra) in enumerate(labels)
        for b, rb in labels[n + 1 :]
        if min(ra[2], rb[2]) > max(ra[0], rb[0]) and min(ra[3], rb[3]) > max(ra[1], rb[1])
    ]
    overlaps += [
        f"{a} on a junction"
        for a, ra in labels
        if len(a) == 2
        and any(min(ra[2], j[2]) > max(ra[0], j[0]) and min(ra[3], j[3]) > max(ra[1], j[1]) for j in junctions)
    ]
    assert not overlaps, ", ".join(overlaps)


def test_the_text_is_readable_and_the_page_does_not_scroll_sideways(page):
    # on a phone (400 px) above all, where a drawing scaled to the column would shrink its text
    size, what = page.evaluate(_JS_SMALLEST_TEXT)
    assert size >= SMALLEST_TEXT, f"the text {what!r} is {size:.1f} px high"
    assert page.evaluate("() => document.documentElement.scrollWidth") <= page.viewport_size["width"]


def test_a_tap_picks_a_gait_on_a_touch_screen(atlas, chromium, widget):
    # a phone: no mouse, a tap on the gait (then its stride is drawn, as after a click)
    context = chromium.new_context(viewport={"width": browser.NARROW, "height": 900}, has_touch=True, is_mobile=True)
    try:
        page = context.new_page()
        browser.stay_offline(page)
        page.goto(widget.as_uri(), wait_until="load")
        points, dots = _dots(page)
        z, k = _gaits(atlas, points, dots)["HE"][1]  # the one closest to another family's gait
        x, y, _ = dots[k]
        page.touchscreen.tap(x, y)
        text = page.locator(".qg-explorer .qg-tip").inner_text()
        assert text.startswith(f"HE, apex speed {z[DX]:.3f}"), text[:40]
        assert page.locator(".qg-explorer .qg-caption").inner_text().startswith(f"HE at apex speed {z[DX]:.3f}")
    finally:
        context.close()
