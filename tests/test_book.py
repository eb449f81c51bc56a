"""Checks of the built book: the reader's edition holds no solution, and every page of both editions as a
reader's Chromium shows it (tests/browser.py), offline.

Run after ``make book`` (``.ci/run`` does); skipped with a reason when the
book has not been built or Chromium is not installed. The browser checks
run on the instructor's edition too, after ``make course`` (skipped with a
reason before).
"""

import html
import importlib.util
import json
import re
from pathlib import Path

import nbformat
import pytest

import browser
from helpers import split_solutions

ROOT = Path(__file__).parents[1]
HTML = ROOT / "_build" / "html"  # the reader's edition (and, copied, the student's)
EDITIONS = {"reader": HTML, "instructor": ROOT / "_build" / "course" / "instructor" / "html"}

pytestmark = pytest.mark.book


def _need_book():
    if not (HTML / "notebooks" / "02_derivation.html").exists():
        pytest.skip("the book is not built: run `make book` first")


@pytest.fixture(scope="module", params=list(EDITIONS))
def edition(request):
    """The html folder of each edition: the reader's (``make book``) and the instructor's (``make course``)."""
    _need_book()
    if not (EDITIONS[request.param] / "notebooks" / "02_derivation.html").exists():
        pytest.skip("the instructor's edition is not built: run `make course` (after `make book`)")
    return EDITIONS[request.param]


def test_no_page_loads_mathjax_or_fonts_from_the_network():
    _need_book()
    pages = list(HTML.rglob("*.html"))
    assert pages
    remote = re.compile(r"""<(?:script|link)[^>]+(?:src|href)=["'](https?:)?//[^"']+["']""", re.I)
    for page in pages:
        text = page.read_text(errors="replace")
        assert not remote.search(text), f"{page.relative_to(HTML)} loads {remote.search(text).group(0)}"
    assert (HTML / "_static" / "mathjax" / "tex-chtml.js").exists(), "MathJax is not shipped with the book"


needs_browser = pytest.mark.skipif(
    browser.CHROMIUM is None or importlib.util.find_spec("playwright") is None,
    reason="Chromium or Playwright is not installed (apt-get install chromium; pip install -r requirements.txt)",
)


@needs_browser
def test_derivation_chapter_renders_math_in_chromium(edition):
    with browser.browser() as b:
        page, _ = browser.open_page(b, (edition / "notebooks" / "02_derivation.html").as_uri(), browser.WIDE)
        n = page.locator("mjx-container").count()
        page.context.close()
    assert n > 20, f"only {n} MathJax-rendered formulas in the derivation chapter"


@pytest.fixture(scope="module")
def page_problems(edition):
    """Every page of an edition, opened at 1280 px and at 400 px: its problems by kind (browser.CHECKS)."""
    found = {kind: [] for kind in browser.CHECKS}
    # index.html only forwards to the first page (a meta refresh), which is checked itself
    # (the theme's templates in _static are not pages)
    pages = [
        p
        for p in sorted(edition.rglob("*.html"))
        if p.relative_to(edition).parts[0] != "_static"
        and 'http-equiv="refresh"' not in p.read_text(errors="replace").lower()
    ]
    with browser.browser() as b:
        for page in pages:
            for width in (browser.WIDE, browser.NARROW):
                for kind, items in browser.inspect(b, page, width).items():
                    found[kind] += [f"{page.relative_to(edition)} at {width} px: {item}" for item in items]
    found["pages"] = pages
    return found


@needs_browser
@pytest.mark.parametrize("kind", list(browser.CHECKS))
def test_every_page_in_chromium(page_problems, kind):
    # every page of the table of contents was inspected (and the index and search pages)
    toc = (Path(__file__).parents[1] / "_toc.yml").read_text()
    assert len(page_problems["pages"]) > len(re.findall(r"^\s*- file: ", toc, flags=re.M))
    bad = page_problems[kind]
    assert not bad, f"{browser.CHECKS[kind]}: {len(bad)} times, e.g.\n" + "\n".join(bad[:8])


BAD_PAGE = """<!DOCTYPE html><html><head><meta charset="utf-8">
<script defer src="{mathjax}"></script></head>
<body><article class="bd-article" style="width: 600px">
<p>the stance time is \\frac{{\\pi}}{{\\sqrt{{4k}}}} at most</p>
<div class="math"><span class="eqno" style="float: right">(1)</span>
\\[ {terms} \\]</div>
<img src="http://127.0.0.1:9/figure.png" alt="the pronking branch">
<img src="{png}" alt="../_images/0a1b2c.png">
<div class="animation"><button>&#x23EE;</button></div>
<div style="width: 900px">a table wider than a phone</div>
<pre style="white-space: pre; overflow-x: auto">{long_line}</pre>
<script>undefinedFunction()</script>
</article></body></html>"""


@needs_browser
def test_each_browser_check_fails_on_its_defect(tmp_path):
    # a page with one defect of every kind: each check must see its own
    _need_book()
    png = next((HTML / "_images").glob("*.png"))
    page = tmp_path / "bad.html"
    page.write_text(
        BAD_PAGE.format(
            mathjax=(HTML / "_static" / "mathjax" / "tex-chtml.js").as_uri(),
            terms=" + ".join(f"x_{{{i}}}" for i in range(60)),
            png=png.as_uri(),
            long_line="print(" + ", ".join(f"value_{i}" for i in range(40)) + ")",
        )
    )
    with browser.browser() as b:
        wide, narrow = (browser.inspect(b, page, w) for w in (browser.WIDE, browser.NARROW))
    for kind in browser.CHECKS:
        assert wide[kind] or narrow[kind], f"the {kind} check did not see its defect"
    assert not wide["overflow"] and not narrow["wide_equation"]  # each measured at its own width
    assert any(line.startswith("print(value_0") for line in wide["clipped_line"])
    assert any("frac" in t for t in wide["raw_tex"])
    assert len(wide["alt_text"]) == 1 and wide["alt_text"][0].endswith(png.name[-20:])  # a file name is no alt text


def _book_pages(html_dir):
    """The pages of a built book that a reader opens (not the theme's templates, not the forwarding index)."""
    return [
        p
        for p in sorted(html_dir.rglob("*.html"))
        if p.relative_to(html_dir).parts[0] != "_static"
        and 'http-equiv="refresh"' not in p.read_text(errors="replace").lower()
    ]


@needs_browser
def test_every_figure_fits_a_phone_and_its_text_is_readable_there():
    # at 400 px: no output box, figure or animation scrolls sideways, the page does not either, and every cell's
    # PNG shows its smallest text at 11 px or more at the width the page gives it (browser.phone_figure_problems)
    _need_book()
    found = []
    with browser.browser() as b:
        for page in _book_pages(HTML):
            found += [f"{page.relative_to(HTML)}: {p}" for p in browser.phone_figure_problems(b, page)]
    assert not found, f"{len(found)} figure problems on a phone, e.g.\n" + "\n".join(found[:12])


PHONE_PAGE = """<!DOCTYPE html><html><head><meta charset="utf-8"></head>
<body style="margin: 0"><article class="bd-article">
<div class="cell_output" style="overflow-x: auto"><img src="{wide}" style="max-width: none" alt="a wide figure"></div>
<div class="cell_output"><img src="{small}" style="max-width: 100%" alt="a figure with small text"></div>
<div class="cell_output"><img src="{good}" style="max-width: 100%" alt="a figure drawn for the column"></div>
<div class="cell_output"><img src="{bare}" style="max-width: 100%" alt="a figure not drawn through the check"></div>
</article></body></html>"""


@needs_browser
def test_the_phone_check_sees_a_scroll_box_small_text_and_an_unchecked_figure(tmp_path):
    # a page with each defect the phone check guards against, and one figure without a defect
    _need_book()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from quadgait.figures import display

    def png(name, width, fontsize, meta=True):
        fig, ax = plt.subplots(figsize=(width, 3), dpi=110)
        ax.plot([0, 1], [0, 1])
        ax.tick_params(labelsize=fontsize)
        ax.set_xlabel("time [s]", fontsize=fontsize)
        ax.set_ylabel("height [m]", fontsize=fontsize)
        path = tmp_path / "_images" / name
        path.parent.mkdir(exist_ok=True)
        keys = {display.META_MIN_TEXT: f"{fontsize:g}", display.META_DPI: "110"} if meta else {}
        fig.savefig(path, dpi=110, bbox_inches="tight", metadata=keys)
        plt.close(fig)
        return path.as_uri()

    page = tmp_path / "page.html"
    page.write_text(
        PHONE_PAGE.format(
            wide=png("wide.png", 6.0, 12),
            small=png("small.png", 9.0, 11),
            good=png("good.png", 4.6, 11),
            bare=png("bare.png", 4.6, 11, meta=False),
        )
    )
    with browser.browser() as b:
        found = browser.phone_figure_problems(b, page)
    assert any(p.startswith("div.cell_output scrolls sideways") for p in found), found
    assert any(p.startswith("the page scrolls sideways") for p in found) is False  # the box scrolls, not the page
    assert any(p.startswith("small.png: smallest text 11 pt shows at") for p in found), found
    assert any(p.startswith("bare.png: no record") for p in found), found
    assert not any(p.startswith(("good.png", "wide.png")) for p in found), found  # wide.png: shown at full size
    assert len(found) == 3, found


@needs_browser
def test_the_interactive_atlas_answers_a_hover_and_a_click(edition):
    chapter = edition / "notebooks" / "09_atlas.html"
    with browser.browser() as b:
        assert browser.explorer_problems(b, chapter) == []
        # the same page without the explorer's script: the check sees a dead diagram
        text = chapter.read_text(encoding="utf-8")
        dead = re.sub(r"<script>\(function \(\) \{\s*const root.*?\}\)\(\);</script>", "", text, flags=re.S)
        assert dead != text
        copy = chapter.parent / "_dead_atlas_check.html"  # beside the chapter, so that its links resolve
        try:
            copy.write_text(dead, encoding="utf-8")
            problems = browser.explorer_problems(b, copy)
        finally:
            copy.unlink()
    assert any("hovering" in p for p in problems) and any("clicking" in p for p in problems)


def test_no_button_leads_to_a_placeholder_repository():
    # no public repository yet: no launch (Binder, Colab), source or edit button may point anywhere
    _need_book()
    # (github.com/executablebooks: Jupyter Book's own default when a configuration names no repository)
    hosts = r"mybinder\.org|colab\.research\.google\.com|github\.com/(?:quadgait|executablebooks)"
    button = re.compile(rf"""href=["'][^"']*(?:{hosts})""")
    for page in HTML.rglob("*.html"):
        found = button.search(page.read_text(errors="replace"))
        assert not found, f"{page.relative_to(HTML)} links to {found.group(0)}"


def test_no_page_configures_thebe_for_another_project(edition):
    # thebe is off: sphinx-thebe's default configuration would name binder-examples' repository on every page
    for page in edition.rglob("*.html"):
        text = page.read_text(errors="replace")
        assert "x-thebe-config" not in text and "jupyter-stacks" not in text, page.relative_to(edition)


def test_the_introduction_describes_launch_buttons_only_with_a_repository():
    _need_book()
    intro = html.unescape(re.sub(r"<[^>]+>", " ", (HTML / "book" / "intro.html").read_text()))
    url = re.search(r"^repository:\n  url: \"(.*)\"", (ROOT / "_config.yml").read_text(), flags=re.M).group(1)
    assert ("Binder" in intro) == bool(url) and ("Colab" in intro) == bool(url)
    assert "This is the reader’s edition" in intro


# ------------------------------------------------------------------------------ the reader's edition


def _course_build():
    from test_assignments import _build_module  # start-up: course/build.py, for the book checks that use it

    return _build_module()


def test_the_readers_book_holds_no_line_of_a_solution_a_rubric_or_a_hidden_test(tmp_path):
    """No line of an assignment's solutions, model answers, rubrics or hidden tests, anywhere in ``_build/html``
    (pages, page sources, notebooks, the search index): the check ``make course`` makes, run on the book."""
    _need_book()
    build = _course_build()
    all_ = build.assignments()
    assert build.check_secrets(all_, [HTML]) == []
    # the check finds such a line where there is one: one line of a solution, rendered as a page renders code
    import leaks  # start-up: course/leaks.py, put on the path by course/build.py

    given = [build.student_page(a) for a in all_]
    lines = sorted(leaks.secret_lines([t for a in all_ for t in build.secrets(a)], given))
    assert len(lines) > 200  # the check has something to look for
    solution = next(ln for ln in build.secrets(all_[0])[0].splitlines() if "return" in ln)  # a01 q1
    assert leaks.words(solution) in lines
    page = tmp_path / "a01.html"
    page.write_text("<pre>" + "".join(f'<span class="n">{html.escape(t)}</span> ' for t in solution.split()))
    assert [f.split(": ", 1)[1] for f in build.check_secrets(all_, [tmp_path])] == [leaks.words(solution)]
    assert build.check_secrets(all_, [tmp_path / "none"]) == []


def _chapter_solutions():
    """The sources of the chapters' cells outside their exercises' solutions, and of the cells of those solutions."""
    kept, solutions = [], []
    for chapter in sorted((ROOT / "notebooks").glob("*.ipynb")):
        k, s = split_solutions(nbformat.read(chapter, as_version=4).cells)
        kept += [c.source for c in k]
        solutions += [c.source for c in s]
    return kept, solutions


def test_the_readers_book_holds_no_solution_of_a_chapter_exercise():
    _need_book()
    _course_build()
    import leaks  # start-up: as above

    kept, solutions = _chapter_solutions()
    given = kept + [p.read_text() for folder in ("book", "src") for p in (ROOT / folder).rglob("*.[mp][dy]")]
    lines = leaks.secret_lines(solutions, given)
    assert len(lines) > 50 and len(solutions) > 40
    assert leaks.printed_lines(lines, [HTML]) == []
    for page in (HTML / "notebooks").glob("*.html"):
        text = page.read_text(errors="replace")
        assert 'class="solution' not in text and "Solution to" not in text, page.name
        assert text.count('class="exercise') >= 1, page.name  # the exercises stay
    for source in (HTML / "_sources").rglob("*.ipynb"):
        assert "{solution-start}" not in source.read_text(), source.relative_to(HTML)


def test_the_search_index_holds_no_word_that_no_page_shows(tmp_path):
    _need_book()
    _course_build()
    import leaks  # start-up: as above

    assert leaks.unshown_terms(HTML) == []
    # a word indexed from content that no page shows is found
    (tmp_path / "page.html").write_text("<p>The <em>gait</em> atlas</p>")
    index = {"terms": {"gait": 0, "atla": 0, "the": 0, "secretanswer": 0}, "titleterms": {}}
    (tmp_path / "searchindex.js").write_text(f"Search.setIndex({json.dumps(index)})")
    assert leaks.unshown_terms(tmp_path) == ["secretanswer"]


GLUE_ROLE = re.compile(r"\{glue(?::(text|md))?\}`([^`:]+)(?::([^`]*))?`")


def _glue_roles(nb) -> list[tuple[str, str, str]]:
    """``(kind, key, format)`` of every glue role in a chapter's Markdown cells and figure captions, outside its
    exercises' solutions (the reader's edition leaves those out)."""
    shown, _ = split_solutions(nb["cells"])
    texts = ["".join(c["source"]) for c in shown if c["cell_type"] == "markdown"]
    texts += [str(c["metadata"].get("mystnb", {}).get("figure", {}).get("caption", "")) for c in shown]
    return [m for t in texts for m in GLUE_ROLE.findall(t)]


def _page_text(page: Path) -> str:
    """What a page shows as text: no scripts or styles (the interactive atlas's data are numbers too), no tags."""
    shown = re.sub(r"<(script|style)\b.*?</\1>", " ", page.read_text(), flags=re.S | re.I)
    return re.sub(r"\s+", " ", html.unescape(re.sub(r"<[^>]+>", " ", shown)))


def _shows(text: str, words: str) -> bool:
    """Whether ``words`` stand in ``text`` on their own (0.05 is not shown by 0.054)."""
    return re.search(rf"(?<![\w.]){re.escape(words)}(?![\w]|\.\d)", text) is not None


def _pasted(kind: str, value: dict, fmt: str) -> str:
    """The text a glue role shows for the value ``value`` (a mime bundle) with format ``fmt``."""
    if kind == "md":  # its first stretch of plain words (math and roles render otherwise)
        pieces = re.split(r"\$[^$]*\$|\{[\w:-]+\}`[^`]*`|`[^`]*`|\*", value["text/markdown"])
        return next(p.strip(" ,;:") for p in pieces if len(re.findall(r"\w", p)) >= 3)
    plain = value["text/plain"]
    if not fmt:
        return plain
    number = int(plain) if re.fullmatch(r"-?\d+", plain) else float(plain)
    return format(number, fmt)


def test_every_glued_value_is_on_its_page():
    # each {glue:text} or {glue:md} of a chapter shows the value its cell computed, formatted as the role asks
    _need_book()
    executed = ROOT / "_build" / "jupyter_execute" / "notebooks"
    checked = 0
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        roles = _glue_roles(json.loads(path.read_text()))
        if not roles:
            continue
        values = json.loads((executed / f"{path.stem}.glue.json").read_text())
        text = _page_text(HTML / "notebooks" / f"{path.stem}.html")
        for kind, key, fmt in roles:
            assert key in values, f"{path.name}: nothing glued as {key!r}"
            shown = _pasted(kind, values[key]["data"], fmt)
            words = re.sub(r"\s+", " ", shown)
            words = words if len(words) <= 60 else words[:60].rsplit(" ", 1)[0].rstrip(",;")  # whole words
            assert _shows(text, words), f"{path.name}: {key!r} should show {words!r} on its page"
            checked += 1
    assert checked > 50, f"only {checked} glued values in the chapters"


def test_the_glue_check_sees_a_wrong_value(tmp_path):
    # a page that shows another number than the one glued fails the check's comparison
    assert _pasted("text", {"text/plain": "0.051929"}, ".2f") == "0.05"
    assert _pasted("text", {"text/plain": "11"}, "") == "11"
    assert _pasted("md", {"text/markdown": "BG, BE and GP", "text/plain": ""}, "") == "BG, BE and GP"
    mixed = {"text/markdown": "$l_b = 0.55$, $k_r = 1$: BG at 0.57; $l_b$", "text/plain": ""}
    assert _pasted("md", mixed, "") == "BG at 0.57"
    page = tmp_path / "p.html"
    page.write_text("<p>junctions lie <span class='pasted-text'>0.06</span> below</p><script>x = 0.05</script>")
    assert not _shows(_page_text(page), _pasted("text", {"text/plain": "0.051929"}, ".2f"))
    assert not _shows("speeds 0.054 and 10.05", "0.05") and _shows("lie 0.05 to 0.09", "0.05")


def test_printed_tables_render_as_tables():
    # cells print Markdown tables (junctions, stable ranges, the sweep); they must become HTML tables
    _need_book()
    for name, at_least in (("09_atlas", 2), ("12_stability_morphology", 5)):
        text = (HTML / "notebooks" / f"{name}.html").read_text(errors="replace")
        assert text.count("<table") >= at_least, f"{name}: {text.count('<table')} tables"
        outside_code = re.sub(r"<pre>.*?</pre>", "", text, flags=re.S)
        assert "|---|" not in outside_code, f"{name}: a Markdown table was printed as text"


def test_api_reference_and_cli_pages():
    # one page per subpackage, with each of its public modules, generated from the docstrings; the command line
    # from its parser
    _need_book()
    api = HTML / "book" / "api"
    for module in ("engine.core", "gaits.problems", "atlas.builder", "atlas.storage", "analysis.stability",
                   "gaits.bodies", "model.layout", "stride.orbit", "maps.store", "figures.plotting"):  # fmt: skip
        text = (api / f"{module.split('.')[0]}.html").read_text(errors="replace")
        assert f'id="quadgait.{module}.' in text, f"{module}: no documented object"
    engine = (api / "engine.html").read_text(errors="replace")
    assert 'id="quadgait.engine.core.continuation"' in engine and "p_max" in engine
    cli = (HTML / "book" / "cli.html").read_text(errors="replace")
    for flag in ("--max-speed", "--jobs", "--out", "--dx", "pronking", "residual", "atlas"):
        assert flag in cli, flag
    # the chapters link to the functions they use, on the module page that documents them
    stride = (HTML / "notebooks" / "03_stride.html").read_text(errors="replace")
    assert 'href="../book/api/stride.html#quadgait.stride.trajectory.simulate"' in stride


def test_the_pdf_edition():
    # make pdf: one PDF of the whole book, every formula typeset, animations as strips, bookmarks
    pdf = HTML.parent / "pdf" / "quadgait.pdf"
    if not pdf.exists():
        pytest.skip("no PDF edition: run `make pdf` first")
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF-")
    report = json.loads(pdf.with_suffix(".json").read_text())
    toc = [line for line in (HTML.parents[1] / "_toc.yml").read_text().splitlines() if "file:" in line]
    assert report["pages"] == len(toc) + 1  # every page of the table of contents, and the root
    math = sum(
        (HTML / f"{line.split('file:')[1].strip()}.html").read_text(errors="replace").count('class="math notranslate')
        for line in toc
    )
    assert report["untypeset"] == 0 and report["formulas"] >= math > 400  # every formula of the pages, typeset
    assert report["broken_images"] == 0 and report["strips"] >= 10  # every animation of the chapters
    assert b"/Outlines" in data  # bookmarks from the headings
    assert len(re.findall(rb"/Type\s*/Page\b", data)) > 100
