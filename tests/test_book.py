"""Browser check of the built book: math is rendered by the MathJax shipped with it, none comes from the network.

Run after ``make book`` (``.ci/run`` does); skipped with a reason when the
book has not been built or Chromium is not installed.
"""

import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

HTML = Path(__file__).parents[1] / "_build" / "html"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = pytest.mark.book


def _need_book():
    if not (HTML / "notebooks" / "02_derivation.html").exists():
        pytest.skip("the book is not built: run `make book` first")


def test_no_page_loads_mathjax_or_fonts_from_the_network():
    _need_book()
    pages = list(HTML.rglob("*.html"))
    assert pages
    remote = re.compile(r"""<(?:script|link)[^>]+(?:src|href)=["'](https?:)?//[^"']+["']""", re.I)
    for page in pages:
        text = page.read_text(errors="replace")
        assert not remote.search(text), f"{page.relative_to(HTML)} loads {remote.search(text).group(0)}"
    assert (HTML / "_static" / "mathjax" / "tex-chtml.js").exists(), "MathJax is not shipped with the book"


def _chromium(page, *extra, budget=15000):
    """Chromium's DOM of ``page`` after ``budget`` ms of virtual time, and its log (console messages included)."""
    with tempfile.TemporaryDirectory() as profile:
        out = subprocess.run(
            [
                CHROMIUM,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={profile}",
                f"--virtual-time-budget={budget}",
                *extra,
                "--dump-dom",
                page.as_uri(),
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert "<html" in out.stdout, f"Chromium returned no page: {out.stderr[-500:]}"
    return out.stdout, out.stderr


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt-get install chromium)")
def test_derivation_chapter_renders_math_in_chromium():
    _need_book()
    dom, _ = _chromium(HTML / "notebooks" / "02_derivation.html")
    n = dom.count("<mjx-container")
    assert n > 20, f"only {n} MathJax-rendered formulas in the derivation chapter"


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt-get install chromium)")
def test_no_javascript_error_on_the_chapters():
    # the Thebe scripts Jupyter Book loaded twice threw "THEBE_JS_URL has already been declared" on every page
    _need_book()
    pages = [
        HTML / "intro.html",
        *sorted((HTML / "notebooks").glob("*.html"))[:3],
        HTML / "book" / "course" / "index.html",
    ]
    for page in pages:
        _, log = _chromium(page, "--enable-logging=stderr", "--v=0", budget=3000)
        errors = [line for line in log.splitlines() if "CONSOLE" in line and "Uncaught" in line]
        assert not errors, f"{page.relative_to(HTML)}: {errors[0]}"


def test_no_button_leads_to_a_placeholder_repository():
    # no public repository yet: no launch (Binder, Colab), source or edit button may point anywhere
    _need_book()
    button = re.compile(r"""href=["'][^"']*(?:mybinder\.org|colab\.research\.google\.com|github\.com/quadgait)""")
    for page in HTML.rglob("*.html"):
        found = button.search(page.read_text(errors="replace"))
        assert not found, f"{page.relative_to(HTML)} links to {found.group(0)}"


def test_printed_tables_render_as_tables():
    # cells print Markdown tables (junctions, stable ranges, the sweep); they must become HTML tables
    _need_book()
    for name, at_least in (("09_atlas", 2), ("12_stability_morphology", 5)):
        text = (HTML / "notebooks" / f"{name}.html").read_text(errors="replace")
        assert text.count("<table") >= at_least, f"{name}: {text.count('<table')} tables"
        outside_code = re.sub(r"<pre>.*?</pre>", "", text, flags=re.S)
        assert "|---|" not in outside_code, f"{name}: a Markdown table was printed as text"


def test_api_reference_and_cli_pages():
    # one page per public module, generated from the docstrings, and the command line from its parser
    _need_book()
    api = HTML / "book" / "api"
    for name in ("engine", "problems", "builder", "atlasfile", "stability", "bodies", "layout"):
        text = (api / f"{name}.html").read_text(errors="replace")
        assert f'id="quadgait.{name}' in text, f"{name}: no documented object"
    engine = (api / "engine.html").read_text(errors="replace")
    assert 'id="quadgait.engine.continuation"' in engine and "p_max" in engine
    cli = (HTML / "book" / "cli.html").read_text(errors="replace")
    for flag in ("--max-speed", "--jobs", "--out", "--dx", "pronking", "residual", "atlas"):
        assert flag in cli, flag
    # the chapters link to the functions they use, on the module page that documents them
    stride = (HTML / "notebooks" / "03_stride.html").read_text(errors="replace")
    assert 'href="../book/api/trajectory.html#quadgait.trajectory.simulate"' in stride
