"""The system Chromium driven by Playwright, offline: one way to start it and to wait for MathJax.

``make pdf`` (``book/_ext/pdf.py``) prints with it and the browser checks of
the built book (``tests/browser.py``) read pages with it; neither downloads a
browser or lets a page reach the network.
"""

from __future__ import annotations

import shutil
from contextlib import contextmanager

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

#: URL schemes a page of the book may load from; every other request is aborted.
LOCAL = ("file:", "data:", "blob:", "about:")


@contextmanager
def browser():
    """A headless Chromium (the system one), closed on exit."""
    if CHROMIUM is None:
        raise RuntimeError("no Chromium on this machine: apt-get install chromium")
    from playwright.sync_api import sync_playwright  # start-up: only the browser needs it

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        try:
            yield b
        finally:
            b.close()


def stay_offline(page, record=None):
    """Abort every request of ``page`` that would leave the computer; ``record(url)`` hears of each."""
    if record is not None:
        page.on("request", lambda r: r.url.startswith(LOCAL) or record(r.url[:120]))
    page.route("**/*", lambda r: r.continue_() if r.request.url.startswith(LOCAL) else r.abort())


def wait_for_math(page, timeout=20000):
    """Wait until MathJax (if the page loads it) has typeset the page."""
    if page.evaluate("() => !!document.querySelector('script[src*=\"mathjax\"]')"):
        page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=timeout)
        page.evaluate("() => MathJax.startup.promise")
