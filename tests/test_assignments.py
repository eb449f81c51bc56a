"""The grader's parts, and the course's sources: fast checks that need no built course."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

import quadgait as qg
import quadgait.assignments as qa
from quadgait import gaits

ROOT = Path(__file__).parents[1]


def _build_module():
    spec = importlib.util.spec_from_file_location("course_build", ROOT / "course" / "build.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def build():
    return _build_module()


# ------------------------------------------------------------------------------------------- calls_any


def own_classifier(z):
    return "PF" if abs(z[4]) < 1e-12 else "BG"


def test_calls_any_sees_direct_aliased_indirect_and_late_imports():
    z = qg.find_pronking(1.0)
    classify_alias = gaits.classify

    def direct(z):
        return qg.classify(z)

    def aliased(z):
        return classify_alias(z)

    def helper(z):
        return direct(z)

    def late(z):
        from quadgait.gaits import classify as c  # noqa: PLC0415

        return c(z)

    for f in (direct, aliased, helper, late):
        assert qa.calls_any([gaits.classify], f, z), f.__name__
    assert not qa.calls_any([gaits.classify], own_classifier, z)


def test_calls_any_keeps_what_was_called_before_an_exception():
    def fails_after(z):
        qg.classify(z)
        raise RuntimeError("student bug")

    def fails_before(z):
        raise RuntimeError("student bug")

    z = qg.find_pronking(1.0)
    assert qa.calls_any([gaits.classify], fails_after, z)
    assert not qa.calls_any([gaits.classify], fails_before, z)
    with pytest.raises(ValueError, match="Python functions"):
        qa.calls_any([1, "x"], own_classifier, z)


# ---------------------------------------------------------------------------------- names and scores


@pytest.mark.parametrize(
    ("stem", "student"),
    [
        ("alice-a03-stride", "alice"),
        ("a03-stride_bob", "bob"),
        ("carol", "carol"),
        ("a03-stride", "a03-stride"),
        ("Dan Smith - a03-stride", "Dan Smith"),
    ],
)
def test_student_from_the_file_name(tmp_path, stem, student):
    p = tmp_path / f"{stem}.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), p)
    assert qa._student_of(p, qa._metadata(p), "a03-stride") == student


def test_student_from_the_folder(tmp_path):
    (tmp_path / "alice").mkdir()
    p = tmp_path / "alice" / "a03-stride.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), p)
    assert qa._student_of(p, qa._metadata(p), "a03-stride", tmp_path) == "alice"


def test_student_from_metadata_first(tmp_path):
    p = tmp_path / "x.ipynb"
    nbformat.write(nbformat.v4.new_notebook(metadata={"quadgait": {"student": "Eve"}}), p)
    assert qa._student_of(p, qa._metadata(p), "a03-stride") == "Eve"


class _Case:
    def __init__(self, hidden, points, message):
        self.hidden, self.points, self.failure_message = hidden, points, message


class _Result:
    def __init__(self, case, passed, message=""):
        self.test_case, self.passed, self.message = case, passed, message


class _File:
    def __init__(self, results):
        self.test_case_results = results
        self.score = sum(r.test_case.points for r in results if r.passed)
        self.possible = sum(r.test_case.points for r in results)


class _Results:
    def __init__(self, files):
        self.files = files

    def get_result(self, name):
        return self.files[name]


def test_scores_zero_mark_takes_the_question_and_hidden_messages_are_the_authors():
    q = {
        "q1": {"points": 3, "manual": False},
        "q2": {"points": 2, "manual": True},
        "q3": {"points": 1, "manual": False},
    }
    cases = [_Case(True, 3, "wrong value"), _Case(True, 0, qa.ZERO_MARK + " calls the package")]
    results = _Results({"q1": _File([_Result(cases[0], True), _Result(cases[1], False, "want = 1.2345")])})
    got = qa._scores(results, q)
    assert got["q1"]["points"] == 0 and got["q1"]["max"] == 3
    assert any("calls the package" in line for line in got["q1"]["feedback"])
    assert not any("1.2345" in line for line in got["q1"]["feedback"])  # the test's own output is never shown
    assert got["q2"]["manual"] and got["q2"]["points"] is None
    assert got["q3"]["points"] == 0 and got["q3"]["feedback"] == ["its tests did not run"]


# ------------------------------------------------------------------------------------------ bad input


def _autograder(tmp_path):
    ag = tmp_path / "autograder" / "a01-model"
    (ag / "tests").mkdir(parents=True)
    (ag / "questions.json").write_text(json.dumps({"q1": {"points": 1, "manual": False, "rubric": []}}))
    return tmp_path / "autograder"


def test_grade_refuses_bad_arguments(tmp_path):
    ag = _autograder(tmp_path)
    subs = tmp_path / "subs"
    subs.mkdir()
    with pytest.raises(ValueError, match="no .ipynb"):
        qa.grade(subs, tmp_path / "g.csv", autograder=ag, progress=False)
    with pytest.raises(ValueError, match="not a folder"):
        qa.grade(tmp_path / "nowhere", tmp_path / "g.csv", autograder=ag)
    with pytest.raises(ValueError, match="no autograder"):
        qa.grade(subs, tmp_path / "g.csv", autograder=tmp_path / "none")
    with pytest.raises(ValueError, match=r"\.csv"):
        qa.grade(subs, tmp_path / "g.txt", autograder=ag)
    with pytest.raises(ValueError, match="jobs"):
        qa.grade(subs, tmp_path / "g.csv", autograder=ag, jobs=0)
    with pytest.raises(ValueError, match="timeout"):
        qa.grade(subs, tmp_path / "g.csv", autograder=ag, timeout=-1)
    nbformat.write(nbformat.v4.new_notebook(), subs / "one.ipynb")
    (tmp_path / "plain-file").write_text("")
    with pytest.raises(ValueError, match="feedback folder"):  # a folder that cannot be made: under a file
        qa.grade(subs, tmp_path / "g.csv", autograder=ag, feedback=tmp_path / "plain-file" / "fb", progress=False)
    (tmp_path / "dir.csv").mkdir()
    with pytest.raises(ValueError, match="is a folder"):
        qa.grade(subs, tmp_path / "dir.csv", autograder=ag, progress=False)


def test_grade_lists_notebooks_it_cannot_grade_without_running_them(tmp_path):
    ag = _autograder(tmp_path)
    subs = tmp_path / "subs"
    subs.mkdir()
    (subs / "garbage.ipynb").write_text("{not json")
    nbformat.write(nbformat.v4.new_notebook(), subs / "plain.ipynb")  # no assignment in its metadata
    nbformat.write(nbformat.v4.new_notebook(metadata={"otter": {"assignment_name": "a99-none"}}), subs / "other.ipynb")
    (subs / "zoe").mkdir()
    nbformat.write(nbformat.v4.new_notebook(), subs / "zoe" / "plain.ipynb")
    rows = qa.grade(subs, tmp_path / "g.csv", autograder=ag, progress=False)
    status = {r["file"]: r["status"] for r in rows}
    assert "not a readable notebook" in status["garbage.ipynb"]
    assert "no assignment name" in status["plain.ipynb"]
    assert "no assignment 'a99-none'" in status["other.ipynb"]
    text = (tmp_path / "g.csv").read_text().splitlines()
    assert "no assignment name" in status["zoe/plain.ipynb"]
    assert text[0].startswith("file,student,assignment") and "total,max" in text[0] and len(text) == 5
    feedback = sorted(p.name for p in (tmp_path / "feedback").iterdir())
    assert feedback == ["garbage.txt", "other.txt", "plain.txt", "zoe-plain.txt"]


def test_cli_grade_errors_are_one_line(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "quadgait", "grade", str(tmp_path / "nowhere"), "--out", str(tmp_path / "g.csv")],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2 and run.stderr.strip().count("\n") == 0 and "not a folder" in run.stderr
    run = subprocess.run([sys.executable, "-m", "quadgait", "grade", "x", "--out", "g.csv", "--timeout", "-3"],
                         capture_output=True, text=True)  # fmt: skip
    assert run.returncode == 2 and "positive" in run.stderr


# -------------------------------------------------------------------------------------- the sources


def test_every_assignment_is_complete(build):
    all_ = build.assignments()
    assert len(all_) >= 12
    names = [a.name for a in all_]
    assert len(set(names)) == len(names) and all(a.path.stem == a.name for a in all_)
    for a in all_:
        assert a.points > 0 and a.info["minutes"] > 0 and a.info["goal"] and a.info["prerequisites"]
        qs = [q.name for q in a.questions]
        assert len(set(qs)) == len(qs), a.name
        assert any(q.manual for q in a.questions), f"{a.name}: every assignment has a 'why' part graded by hand"
        assert all(q.rubric for q in a.questions if q.manual)
    open_ended = [a for a in all_ if any("Open question" in c.source for c in a.cells if c.cell_type == "markdown")]
    assert len(open_ended) >= 3


def test_assignments_cover_every_chapter(build):
    chapters = set()
    for a in build.assignments():
        chapters |= {int(tok) for tok in a.info["chapters"].replace(",", " ").split() if tok.isdigit()}
    assert chapters >= {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12}


def test_hidden_tests_hold_no_call_for_a_reference(build):
    # a hidden test compares with REF[...] or a literal, never with the package's answer computed at grading time
    for a in build.assignments():
        for c in a.cells:
            if c.cell_type == "code" and "hidden: true" in c.source:
                for answer in ("qg.classify(", "qg.clearance(", "balanced_kr(", "first_pronking_branch_point"):
                    assert answer not in c.source.split("calls_any")[0], (a.name, answer)


def test_instructor_pages_are_current(build):
    assert build.check_pages(build.assignments()) == [], "run `python course/build.py --pages`"


def test_strip_solutions_removes_exactly_the_solutions(build):
    nb = nbformat.read(ROOT / "notebooks" / "01_model.ipynb", as_version=4)
    n = len(nb.cells)
    sols = sum(c.cell_type == "markdown" and "{solution-start}" in c.source for c in nb.cells)
    removed = build.strip_solutions(nb)
    assert sols >= 1 and removed >= 2 * sols and len(nb.cells) == n - removed
    assert not any("{solution" in c.source for c in nb.cells)
    assert any("{exercise}" in c.source for c in nb.cells)  # the exercises stay
    broken = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("```{solution-start} x\n```")])
    with pytest.raises(ValueError, match="solution-end"):
        build.strip_solutions(broken)
