"""Whether a book students read prints the answer of a hidden test or a solution: ``python course/build.py``
checks both books (the reader's in ``_build/html`` and its copy, the student's).

A hidden test that compares a student's number with a reference ``v`` to a
tolerance ``tol`` is answered by any number ``x`` with ``|x - v| <= tol``.
:func:`leaks` reads every page of the reader's book (``_build/html``) and of
the student edition (``_build/course/student/html``): the text of the HTML
pages (tags removed), of the page sources and of the notebooks offered for
download, and lists each reference that one of their numbers answers.
Embedded images (long base64 runs) are skipped. Integers below 100 are
not checked: every page prints small counts (minutes, points, numbers of
cells), so a count in a book does not say which question it answers; the
questions with a count for an answer also test the student's function on
a hidden case. Labels and tables of hidden cases are not numbers a test
takes alone.

:func:`printed_lines` looks for whole lines instead: a solution's, a model
answer's, a rubric's or a hidden test's, compared word by word (mark-up and
highlighting differ between a source and its page), in the same files and in
the search index. :func:`unshown_terms` checks that the search index holds
no word that no page shows.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import numpy as np

NUMBER = re.compile(r"(?<![\w.])[-\u2212]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w])")
_TAG = re.compile(r"<[^>]+>")
_BLOB = re.compile(r"[A-Za-z0-9+/=]{200,}")
SUFFIXES = (".html", ".txt", ".md", ".ipynb")
_WORD = re.compile(r"\w+")
_ASCII_WORD = re.compile(r"[A-Za-z0-9_]+|[^\x00-\x7f]")  # how Sphinx splits "Nørsett" for its index


def page_text(path: Path) -> str:
    text = path.read_text(errors="replace")
    if path.suffix == ".ipynb":
        try:
            nb = json.loads(text)
        except json.JSONDecodeError:
            return text
        parts = []
        for c in nb.get("cells", []):
            parts.append("".join(c.get("source", "")))
            for o in c.get("outputs", []):
                parts.append("".join(o.get("text", "")))
                for key in ("text/plain", "text/html", "text/markdown", "text/latex"):
                    parts.append("".join((o.get("data") or {}).get(key, "")))
        text = "\n".join(parts)
    if path.suffix in (".html", ".ipynb"):
        text = html.unescape(_TAG.sub(" ", text))
    return _BLOB.sub(" ", text)


def numbers(text: str) -> np.ndarray:
    found = [m.group().replace("\u2212", "-") for m in NUMBER.finditer(text)]
    out = []
    for s in found:
        try:
            out.append(float(s))
        except ValueError:
            continue
    return np.array(out, dtype=float)


def checked(refs: dict, tolerances: dict) -> dict:
    """The references a printed number could answer: ``{name: (value, tolerance)}``."""
    out = {}
    for name, tol in tolerances.items():
        v = refs.get(name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if isinstance(v, int) and abs(v) < 100:
            continue
        if isinstance(tol, tuple):  # ("relative", r): |x / v - 1| < r
            tol = tol[1] * abs(v)
        out[name] = (float(v), float(tol))
    return out


def leaks(refs: dict, tolerances: dict, folders) -> list[str]:
    """Every reference that a number printed in ``folders`` answers, with where (one line each)."""
    targets = checked(refs, tolerances)
    found = {}
    for folder in folders:
        for path in sorted(Path(folder).rglob("*")):
            if path.suffix not in SUFFIXES or not path.is_file() or "_static" in path.parts:
                continue
            values = numbers(page_text(path))
            if not values.size:
                continue
            for name, (v, tol) in targets.items():
                hit = np.abs(values - v) <= tol * (1 + 1e-9)
                if hit.any() and name not in found:
                    x = values[np.argmax(hit)]
                    found[name] = f"{name} = {v:.10g} (tolerance {tol:g}) is answered by {x:g} in {path}"
    return sorted(found.values())


def words(text: str) -> str:
    """``text`` as its words, one space apart: a line of code or Markdown compares with its rendered page."""
    return " ".join(_WORD.findall(text))


def secret_lines(secrets, given, least: int = 4) -> set:
    """The lines of the texts ``secrets`` (as :func:`words`) of at least ``least`` words that the texts ``given``
    (what a reader has anyway) do not hold: lines like ``else:`` or ``plt.show()`` say nothing."""
    lines = {words(ln) for text in secrets for ln in text.splitlines()}
    known = " " + " ".join(words(t) for t in given) + " "
    return {ln for ln in lines if len(ln.split()) >= least and f" {ln} " not in known}


def _files(folder: Path):
    for path in sorted(Path(folder).rglob("*")):
        kept = path.suffix in SUFFIXES or path.name == "searchindex.js"
        if kept and path.is_file() and "_static" not in path.parts:
            yield path


def printed_lines(lines: set, folders) -> list[str]:
    """Each of ``lines`` (see :func:`secret_lines`) that a file of ``folders`` holds, with where (one line each)."""
    found = []
    for folder in folders:
        for path in _files(folder):
            text = " " + words(page_text(path)) + " "
            found += [f"{path}: {ln}" for ln in sorted(lines) if f" {ln} " in text]
    return found


def unshown_terms(folder: Path) -> list[str]:
    """The words of the search index of the book in ``folder`` that none of its pages shows (stemmed as Sphinx
    stems them): what a search would find that no reader sees."""
    from sphinx.search.en import SearchEnglish  # start-up: Sphinx is needed for this check only

    stem = SearchEnglish({}).stem
    index = (Path(folder) / "searchindex.js").read_text()
    index = json.loads(index[index.index("(") + 1 : index.rindex(")")])
    shown = set()
    for path in Path(folder).rglob("*.html"):
        if "_static" not in path.parts:
            text = path.read_text(errors="replace")
            for joined in (" ", ""):  # words split by highlighting tags (\n<span>half) and words between tags
                page = html.unescape(_TAG.sub(joined, text))
                shown |= set(_WORD.findall(page)) | set(_ASCII_WORD.findall(page))
    shown |= {stem(w.lower()) for w in shown}
    # (a term of no page, [], is what an incremental build leaves of a page that is gone: a search finds nothing)
    terms = {t for key in ("terms", "titleterms") for t, docs in (index.get(key) or {}).items() if docs != []}
    return sorted(t for t in terms if t not in shown and t.lower() not in shown)
