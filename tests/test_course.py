"""The built course edition, tried as a student would: look for solutions and answers in what students get; and
the instructor's edition, which has them all.

Grading a class, honest and cheating, is ``tests/test_class.py``.

Run after ``make course`` (``.ci/run`` does); skipped with a reason when the
course has not been built.
"""

import functools
import html
import json
import re
import shutil
from pathlib import Path

import nbformat
import pytest

from helpers import split_solutions

ROOT = Path(__file__).parents[1]
COURSE = ROOT / "_build" / "course"
AUTOGRADER = COURSE / "autograder"

pytestmark = pytest.mark.course


@pytest.fixture(scope="module", autouse=True)
def _need_course():
    if not (COURSE / "student" / "html" / "index.html").exists() or not AUTOGRADER.is_dir():
        pytest.skip("the course is not built: run `make course` first")


def _names():
    return sorted(p.stem for p in (COURSE / "solutions").glob("*.ipynb"))


def _build():
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location("course_build", ROOT / "course" / "build.py")
    build = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = build
    spec.loader.exec_module(build)
    return build


def test_no_book_prints_the_answer_of_a_hidden_test():
    """The build's own check, run again on what it built (the reader's book and the student edition)."""
    build = _build()
    refs = json.loads((AUTOGRADER / "references.json").read_text())
    all_ = build.assignments()
    assert build.check_leaks(all_, refs) == []
    # the same check finds an answer where there is one: a page with a reference printed to 9 digits
    page = ROOT / "_build" / "html" / "planted-for-the-test.html"
    page.write_text(f"<p>{refs['pf_stable_limit']:.9f}</p>")
    try:
        assert [line.split(" =")[0] for line in build.check_leaks(all_, refs)] == ["pf_stable_limit"]
    finally:
        page.unlink()


# ------------------------------------------------------------------------------------ the student edition


def _tokens(text):
    """Words only: Markdown and HTML mark-up (``**``, ``$``, tags) differ between a source and its page."""
    return " ".join(re.findall(r"\w+", text))


def _chapter_parts(chapter):
    """A chapter's cells outside its exercises' solutions, and the cells of those solutions."""
    return split_solutions(nbformat.read(chapter, as_version=4).cells)


@functools.cache
def _solution_lines():
    """Lines (as tokens) that a solution adds over the student's material: assignment solutions and chapter ones."""
    solutions = [c for sol in (COURSE / "solutions").glob("*.ipynb") for c in nbformat.read(sol, as_version=4).cells]
    texts = []  # what the student has anyway: the student notebooks, the chapters outside their solutions, the pages
    for p in (COURSE / "student" / "assignments").glob("*.ipynb"):
        texts += [c.source for c in nbformat.read(p, as_version=4).cells]
    for chapter in (ROOT / "notebooks").glob("*.ipynb"):
        kept, removed = _chapter_parts(chapter)
        solutions += removed
        texts += [c.source for c in kept]
    texts += [p.read_text() for p in (ROOT / "book").rglob("*.md") if "course" not in p.parts]
    lines = {_tokens(ln) for c in solutions if c.cell_type in ("code", "markdown") for ln in c.source.splitlines()}
    student = " ".join(_tokens(t) for t in texts)
    # lines of fewer than 6 words (`else:`, `plt.show()`) say nothing about an answer
    return {ln for ln in lines if len(ln.split()) >= 6 and ln not in student}


def _student_texts():
    for path in (COURSE / "student").rglob("*"):
        if not path.is_file() or path.suffix in (".png", ".svg", ".woff", ".woff2", ".whl", ".ttf", ".ico", ".gif"):
            continue
        text = path.read_text(errors="replace")
        if path.suffix == ".html":
            text = html.unescape(re.sub(r"<[^>]+>", "", text))
        elif path.suffix == ".ipynb":
            text = "\n".join(c.source for c in nbformat.read(path, as_version=4).cells)
        yield path, _tokens(text)


def test_the_student_edition_holds_no_solution():
    lines = _solution_lines()
    assert len(lines) > 200  # the check has something to look for (assignments and chapters)
    found = []
    for path, text in _student_texts():
        found += [(path.relative_to(COURSE), ln) for ln in lines if ln in text]
    assert not found, found[:10]


def test_the_check_finds_a_solution_where_there_is_one(tmp_path):
    # the same search, on a page that has one solution line: it must be found
    line = sorted(_solution_lines())[0]
    page = tmp_path / "page.html"
    page.write_text(f"<p>{html.escape(line)}</p>")
    assert line in _tokens(html.unescape(re.sub(r"<[^>]+>", "", page.read_text())))


def test_the_student_edition_keeps_the_exercises_and_links_only_to_itself():
    pages = {p.name: p.read_text() for p in (COURSE / "student" / "html" / "notebooks").glob("*.html")}
    for chapter in (ROOT / "notebooks").glob("*.ipynb"):
        source = "\n".join(c.source for c in nbformat.read(chapter, as_version=4).cells)
        labels = re.findall(r"\{exercise\}[^\n]*\n:label: ([\w-]+)", source)
        assert labels, chapter.name
        page = pages[chapter.stem + ".html"]
        assert all(f'id="{lab}"' in page for lab in labels), chapter.name
        assert 'class="solution' not in page and "Solution to" not in page, chapter.name
    for path in (COURSE / "student" / "html").rglob("*.html"):
        text = path.read_text()
        assert not re.search(r"github\.com|mybinder|colab\.research|https?://[^\"']*\.ipynb", text), path
    for name in _names():
        assert (COURSE / "student" / "html" / "book" / "course" / f"{name}.html").exists()
    assert not (COURSE / "student" / "html" / "book" / "course" / "guide.html").exists()
    assert (COURSE / "student" / "README.md").read_text().count("make env") >= 1
    assert list((COURSE / "student").glob("quadgait-*.whl"))


def test_the_students_book_is_the_readers():
    # make course copies the reader's book (make book's _build/html): no second build, no other content
    reader, student = ROOT / "_build" / "html", COURSE / "student" / "html"
    files = sorted(p.relative_to(reader) for p in reader.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(student) for p in student.rglob("*") if p.is_file())
    for name in ("book/course/a01-model.html", "notebooks/01_model.html", "searchindex.js"):
        assert (reader / name).read_bytes() == (student / name).read_bytes(), name


# --------------------------------------------------------------------------------- the instructor's edition


def test_the_instructors_edition_has_every_solution_test_and_the_guide():
    html_ = COURSE / "instructor" / "html"
    assert (html_ / "book" / "course" / "guide.html").exists()
    build = _build()
    all_ = build.assignments()
    for a in all_:
        page = (html_ / "book" / "course" / f"{a.name}.html").read_text()
        assert f"Assignment {a.number}: " in page and "Solution" in page, a.name
        hidden = sum(build._hidden(c.source) for c in a.cells if c.cell_type == "code")
        assert page.count("hidden test:") == hidden, a.name
    # the lines the reader's book may not show are all here (the check of the reader's book has a target)
    found = build.check_secrets(all_, [html_])
    assert len({line.split(": ", 1)[1] for line in found}) > 200
    for chapter in (ROOT / "notebooks").glob("*.ipynb"):
        if "{solution-start}" in chapter.read_text():
            assert 'class="solution' in (html_ / "notebooks" / f"{chapter.stem}.html").read_text(), chapter.name
    assert "instructor" in (html_ / "book" / "intro.html").read_text()
    # the pages come executed, with their glued values and figures, as in the reader's book (an unexecuted
    # introduction has no figure and no glued value, and no warning says so)
    pages = ["book/intro.html", *(f"notebooks/{p.stem}.html" for p in (ROOT / "notebooks").glob("*.ipynb"))]
    for page in pages:
        reader, mine = (ROOT / "_build" / "html" / page).read_text(), (html_ / page).read_text()
        for mark in ('class="pasted-text"', "<figure", "<img"):
            assert mine.count(mark) >= reader.count(mark), (page, mark)


def test_a_student_runs_the_public_tests_in_the_notebook(tmp_path):
    from nbclient import NotebookClient

    def checks(source):
        shutil.copy(source, tmp_path / "a01-model.ipynb")  # the name the notebook's grader opens
        nb = nbformat.read(tmp_path / "a01-model.ipynb", as_version=4)
        NotebookClient(nb, timeout=120, allow_errors=True, resources={"metadata": {"path": str(tmp_path)}}).execute()
        cells = [c for c in nb.cells if c.cell_type == "code" and "grader.check(" in c.source]
        return ["".join(o.get("data", {}).get("text/plain", "") for o in c.outputs) for c in cells]

    done = checks(COURSE / "solutions" / "a01-model.ipynb")
    assert len(done) == 3 and all("All test cases passed" in text for text in done)
    blank = checks(COURSE / "student" / "assignments" / "a01-model.ipynb")
    assert len(blank) == 3 and not any("All test cases passed" in text for text in blank)
    assert all("q" in text and "failed" in text.lower() for text in blank)


def test_one_assignment_rebuilds_alone_and_the_same(capsys):
    """``python course/build.py a05``: the assignment's autograder and notebooks come out as the full build made
    them, its solution is graded again, and nothing of another assignment is touched."""
    import time

    build = _build()
    names = ("autograder/a05-continuation/grading.json", "student/assignments/a05-continuation.ipynb")
    before = {n: (COURSE / n).read_bytes() for n in names}
    other = (AUTOGRADER / "a03-stride" / "grading.json").stat().st_mtime_ns
    start = time.monotonic()
    try:
        assert build.main(["a05"]) == 0, capsys.readouterr().err
    finally:
        build.use_root(ROOT)
    took = time.monotonic() - start
    assert "a05-continuation" in capsys.readouterr().out
    assert json.loads((COURSE / names[0]).read_text()) == json.loads(before[names[0]])
    cells = [c.source for c in nbformat.read(COURSE / names[1], as_version=4).cells]
    assert cells == [c.source for c in nbformat.reads(before[names[1]].decode(), as_version=4).cells]
    assert (AUTOGRADER / "a03-stride" / "grading.json").stat().st_mtime_ns == other
    print(f"one assignment rebuilt in {took:.0f} s")
