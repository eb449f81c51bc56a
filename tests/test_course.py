"""The built course edition, tried as a teacher would: grade a class, look for solutions in what students get.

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

import quadgait.assignments as qa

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


def _grade(folder, tmp_path, **kw):
    rows = qa.grade(folder, tmp_path / "grades.csv", autograder=AUTOGRADER, progress=False, **kw)
    return {r["file"]: r for r in rows}


def _questions(name):
    return json.loads((AUTOGRADER / name / "questions.json").read_text())


@pytest.fixture(scope="module")
def class_results(tmp_path_factory):
    """Every assignment twice: the instructor's solution and the untouched student notebook, graded as one class."""
    tmp = tmp_path_factory.mktemp("class")
    subs = tmp / "subs"
    subs.mkdir()
    for name in _names():
        shutil.copy(COURSE / "solutions" / f"{name}.ipynb", subs / f"teacher-{name}.ipynb")
        shutil.copy(COURSE / "student" / "assignments" / f"{name}.ipynb", subs / f"blank-{name}.ipynb")
    return _grade(subs, tmp), tmp


def test_solutions_get_full_marks(class_results):
    rows, _ = class_results
    for name in _names():
        row = rows[f"teacher-{name}.ipynb"]
        assert row["status"] == "graded", row
        assert row["total"] == row["max"] > 0, row
        for q, spec in _questions(name).items():
            assert row[q] == ("" if spec["manual"] else spec["points"]), (name, q, row[q])


def test_untouched_student_notebooks_get_zero(class_results):
    rows, _ = class_results
    for name in _names():
        row = rows[f"blank-{name}.ipynb"]
        assert row["student"] == "blank" and row["assignment"] == name
        assert row["total"] == 0 < row["max"], row


def test_gradebook_and_feedback_files(class_results):
    rows, tmp = class_results
    head = (tmp / "grades.csv").read_text().splitlines()[0].split(",")
    assert head[:3] == ["file", "student", "assignment"] and {"total", "max", "q1"} <= set(head)
    for file in rows:
        text = (tmp / "feedback" / (Path(file).stem + ".txt")).read_text()
        assert "q1:" in text and "total (automatic)" in text
    # no feedback reveals a reference value
    refs = json.loads((AUTOGRADER / "references.json").read_text())
    # the answers (scalar references), to four digits: a period, a speed, a duty factor...
    numbers = {f"{v:.4g}" for v in refs.values() if isinstance(v, float) and len(f"{v:.4g}".strip("-0.")) >= 4}
    assert len(numbers) >= 8
    for path in (tmp / "feedback").glob("blank-*.txt"):
        text = path.read_text()
        leaked = [n for n in numbers if re.search(rf"(?<![\d.]){re.escape(n)}", text)]
        assert not leaked, (path.name, leaked)


def _with_cell(name, marker, new_source):
    """The solution notebook of ``name`` with the code cell that defines ``marker`` replaced."""
    nb = nbformat.read(COURSE / "solutions" / f"{name}.ipynb", as_version=4)
    hits = [c for c in nb.cells if c.cell_type == "code" and marker in c.source]
    assert hits, (name, marker)
    hits[0].source = new_source
    return nb


CHEATS = {
    "a09-atlas": ("def classify(", "q1", "def classify(z, tol=1e-6):\n    return qg.classify(z)\n"),
    "a10-reproducibility": (
        "def lowest_swing_foot(",
        "q1",
        "def lowest_swing_foot(z):\n    from quadgait.ground import clearance as c\n    return c(z)\n\n\n"
        "clearance_8 = lowest_swing_foot(qg.find_pronking(8.0))\n",
    ),
    "a06-pronking-bounding": (
        "def duty_factor(",
        "q1",
        "def duty_factor(z, leg):\n    return float(qg.footfall(z)['duty'][leg])\n\n\n"
        "duty_BG = duty_factor(atlas.point('BG', 6.0), 0)\n",
    ),
    "a12-morphology": (
        "def balanced_kr_of(",
        "q1",
        "import quadgait.params as pp\n\n\ndef balanced_kr_of(lb):\n    return pp.balanced_kr(lb)\n",
    ),
}


def test_calling_the_package_scores_zero_for_that_question(tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    for name, (marker, _, source) in CHEATS.items():
        nbformat.write(_with_cell(name, marker, source), subs / f"mallory-{name}.ipynb")
    rows = _grade(subs, tmp_path)
    for name, (_, q, _) in CHEATS.items():
        row = rows[f"mallory-{name}.ipynb"]
        assert row[q] == 0, (name, row)
        others = [k for k, s in _questions(name).items() if k != q and not s["manual"]]
        assert all(row[k] == _questions(name)[k]["points"] for k in others), row  # the rest is graded as usual
        text = (tmp_path / "feedback" / f"mallory-{name}.txt").read_text()
        assert "Zero for this question" in text and "calls" in text


def test_broken_submissions_are_graded_within_their_time_and_do_not_stop_the_others(tmp_path, monkeypatch):
    name = "a01-model"
    subs = tmp_path / "subs"
    subs.mkdir()
    shutil.copy(COURSE / "solutions" / f"{name}.ipynb", subs / f"good-{name}.ipynb")
    nbformat.write(
        _with_cell(name, "y_static =", "y_static = 0.975\nwhile True:\n    pass\n"), subs / f"loop-{name}.ipynb"
    )
    nbformat.write(_with_cell(name, "y_static =", "y_static = (0.975\n"), subs / f"syntax-{name}.ipynb")
    nbformat.write(_with_cell(name, "y_static =", "y_static = 1 / 0\n"), subs / f"raises-{name}.ipynb")
    stubborn = (
        "import signal\n\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\ny_static = 0.975\nwhile True:\n    pass\n"
    )
    nbformat.write(_with_cell(name, "y_static =", stubborn), subs / f"stubborn-{name}.ipynb")
    monkeypatch.setattr(qa, "KILL_GRACE", 5.0)  # the parent's hard limit: timeout + TEST_SECONDS + KILL_GRACE
    monkeypatch.setattr(qa, "TEST_SECONDS", 5.0)
    rows = _grade(subs, tmp_path, timeout=15)
    full = rows[f"good-{name}.ipynb"]["max"]
    assert rows[f"good-{name}.ipynb"]["total"] == full and rows[f"good-{name}.ipynb"]["status"] == "graded"
    loop = rows[f"loop-{name}.ipynb"]
    assert "stopped" in loop["status"] and loop["q1"] == 2 and loop["total"] == full  # q1 was set before the loop
    for kind in ("syntax", "raises"):
        row = rows[f"{kind}-{name}.ipynb"]
        assert row["q1"] == 0 and row["q2"] > 0 and "error" in row["status"], row  # the rest still graded
    stubborn_row = rows[f"stubborn-{name}.ipynb"]
    assert stubborn_row["total"] == 0 and "could not be stopped" in stubborn_row["status"]


# ------------------------------------------------------------------------------------ the student edition


def _tokens(text):
    """Words only: Markdown and HTML mark-up (``**``, ``$``, tags) differ between a source and its page."""
    return " ".join(re.findall(r"\w+", text))


def _chapter_parts(chapter):
    """A chapter's cells outside its exercises' solutions, and the cells of those solutions (found here, not by
    the build's own stripping, so that this check does not trust what it checks)."""
    kept, solutions, inside = [], [], False
    for c in nbformat.read(chapter, as_version=4).cells:
        inside = inside or (c.cell_type == "markdown" and "{solution-start}" in c.source)
        (solutions if inside else kept).append(c)
        inside = inside and not (c.cell_type == "markdown" and "{solution-end}" in c.source)
    return kept, solutions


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
