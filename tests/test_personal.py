"""A body of its own for every student (``course/build.py --personal roster.csv``).

The unmarked tests are fast (the bodies, the marked numbers of the sources,
the roster's checks, the references' cache). The ones marked ``course``
build personal notebooks and grade them in the sandbox: they run after
``make course`` (``.ci/run``), on a copy of the built course.
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from helpers import course_build
from quadgait.course import personal, spec
from quadgait.model.params import balanced_kr

ROOT = Path(__file__).parents[1]
SOURCES = ROOT / "course" / "assignments"
COURSE = ROOT / "_build" / "course"
CLASS = ["alice", "bob", "carol"]
ROSTER = "student,name,email,lms_id\nalice,Alice A,alice@example.org,1001\nbob,Bob B,bob@example.org,1002\n" + (
    "carol,Carol C,carol@example.org,1003\n"
)


@pytest.fixture(scope="module")
def build():
    return course_build(ROOT)


# ------------------------------------------------------------------------------------------- fast


def test_three_students_get_three_bodies_inside_the_ranges_the_same_each_time():
    bodies = [personal.body_of(s) for s in CLASS]
    assert len({json.dumps(b, sort_keys=True) for b in bodies}) == 3
    assert bodies == [personal.body_of(s) for s in CLASS]  # drawn again from the ids: the same
    assert personal.body_of(" Alice ") == bodies[0]  # an id as a spreadsheet may write it
    for b in bodies:
        assert set(b) == set(personal.NAMES)
        for name, (lo, hi) in personal.RANGES.items():
            assert lo <= b[name] <= hi
        assert b["kr"] == balanced_kr(b["lb"])  # pronking needs a balanced body
    for name in ("lb", "k", "J"):  # every parameter differs between the three
        assert len({b[name] for b in bodies}) == 3
    with pytest.raises(ValueError, match="needs a student id"):
        personal.body_of("  ")


def test_without_a_body_the_sources_are_as_everyone_gets_them(build):
    for path in sorted(SOURCES.glob("a[0-9][0-9]-*.py")):
        a = build.load(path)
        text = "\n".join(c.source for c in a.cells)
        assert not build.MARK.search(text) and "personal: true" not in text, path.name
    a01 = build.load(SOURCES / "a01-model.py")
    assert any("k_hind, k_front = leg_stiffness(10.0, 1.5)" in c.source for c in a01.cells)
    assert any("$k_r = 1.5$ (with $l_b = 0.4$, which balances it)" in c.source for c in a01.cells)
    assert [build.is_personal(build.load(p)) for p in sorted(SOURCES.glob("a*.py"))] == [
        n in (1, 6, 12) for n in range(1, 13)
    ]


def test_a_body_writes_its_numbers_into_code_and_text(build):
    body = personal.body_of("alice")
    a01 = build.load(SOURCES / "a01-model.py", body)
    code = "\n".join(c.source for c in a01.cells if c.cell_type == "code")
    assert f"k_hind, k_front = leg_stiffness(10.0, {body['kr']!r})" in code
    assert 'REF["leg_pair"]' in code  # the personal test is there
    prose = "\n".join(c.source for c in a01.cells if c.cell_type == "markdown")
    assert f"$k_r = {body['kr']:.6g}$ (with $l_b = {body['lb']:.6g}$" in prose
    a06 = build.load(SOURCES / "a06-pronking-bounding.py", body)
    assert any(f"junction_a(qg.Params(k={body['k']!r}))" in c.source for c in a06.cells)
    assert any(f"$J = {body['J']:.6g}$" in c.source for c in a06.cells)
    a12 = build.load(SOURCES / "a12-morphology.py", body)
    assert any(f"qg.Params(lb={body['lb']!r}, kr=balanced_kr_of({body['lb']!r}))" in c.source for c in a12.cells)


def test_a_marked_number_must_be_a_body_parameter(build, tmp_path):
    source = tmp_path / "a01-model.py"
    source.write_text((SOURCES / source.name).read_text().replace("[[kr=1.5]]", "[[kk=1.5]]", 1))
    with pytest.raises(ValueError, match=r"a01-model.py: \[\[kk=...\]\] is not a personal body parameter"):
        build.load(source)


@pytest.mark.parametrize(
    "text, message",
    [
        ("student,name,email\nalice,A,a@x\n", "lms_id"),
        (ROSTER + "Bob,Bob again,b2@example.org,1004\n", "row 5: the student Bob is listed twice"),
        ("student,name,email,lms_id\n", "no students in it"),
        ("student,name,email,lms_id\n../eve,Eve,e@x,7\n", "the student id '../eve' cannot name a folder"),
    ],
)
def test_a_bad_roster_is_one_line(build, tmp_path, text, message):
    roster = tmp_path / "roster.csv"
    roster.write_text(text)
    with pytest.raises(SystemExit) as err:
        build.read_class(roster)
    assert message in str(err.value) and "\n" not in str(err.value)
    assert str(err.value).startswith("--personal")


def test_students_whose_numbers_a_test_cannot_tell_apart_are_warned_of(build):
    bodies = {s: personal.body_of(s) for s in CLASS}
    assert build._shared(bodies) == []
    bodies["dan"] = bodies["alice"] | {"k": bodies["alice"]["k"] + 1e-4, "J": 1.2}
    assert [w.split(" (")[0] for w in build._shared(bodies)] == [
        "warning: alice and dan have nearly the same lb",
        "warning: alice and dan have nearly the same k",
    ]


def test_the_build_refuses_a_bad_roster_in_one_line_before_any_work(tmp_path):
    roster = tmp_path / "roster.csv"
    roster.write_text("student,name,email\nalice,A,a@x\n")
    run = subprocess.run([sys.executable, str(ROOT / "course" / "build.py"), "--personal", str(roster), "a01"],
                         capture_output=True, text=True)  # fmt: skip
    assert run.returncode != 0
    assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr, run.stderr


def test_the_personal_references_at_the_marked_numbers_are_the_courses(build):
    sys.path.insert(0, str(ROOT / "course"))
    try:
        import references
    finally:
        sys.path.remove(str(ROOT / "course"))
    cases = {(k, kr): want for k, kr, want in references.leg_cases()}
    assert np.allclose(personal.leg_pair({"kr": 1.5}), cases[(10.0, 1.5)], rtol=0, atol=1e-12)
    assert personal.leg_pair({"kr": 1.0}) == [10.0, 10.0]


def test_references_are_kept_per_body_and_a_damaged_cache_is_computed_again(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setitem(personal.REFERENCES, "leg_pair", lambda b: calls.append(1) or personal.leg_pair(b))
    monkeypatch.setattr(personal, "_MEMORY", {})
    body = personal.body_of("alice")
    got = personal.references(["leg_pair"], body, tmp_path)
    assert got == {"leg_pair": personal.leg_pair(body)} and len(calls) == 1
    (file,) = tmp_path.glob("*.json")
    monkeypatch.setattr(personal, "_MEMORY", {})  # another grading: from the file
    assert personal.references(["leg_pair"], body, tmp_path) == got and len(calls) == 1
    file.write_text("{not json")
    monkeypatch.setattr(personal, "_MEMORY", {})
    assert personal.references(["leg_pair"], body, tmp_path) == got and len(calls) == 2
    other = personal.body_of("bob")
    data = json.loads(file.read_text())
    file.write_text(json.dumps(data | {"body": other}))  # a file of another body is not this one's
    monkeypatch.setattr(personal, "_MEMORY", {})
    personal.references(["leg_pair"], body, tmp_path)
    assert len(calls) == 3
    with pytest.raises(ValueError, match="no personal reference nothing"):
        personal.references(["nothing"], body)


def test_a_gate_is_a_hidden_test_of_no_points(tmp_path):
    data = {"format": spec.FORMAT, "assignment": "a", "personal": ["leg_pair"],
            "questions": [{"name": "q1", "points": 1, "tests": [
                {"code": "assert 1", "hidden": True, "points": 1},
                {"code": "assert x == PERSONAL['leg_pair']", "hidden": True, "points": 0, "gate": True}]}]}  # fmt: skip
    path = tmp_path / "grading.json"
    path.write_text(json.dumps(data))
    s = spec.load(path)
    assert s.personal == ("leg_pair",) and [t.gate for t in s.questions[0].tests] == [False, True]
    data["questions"][0]["tests"][1]["points"] = 1
    data["questions"][0]["points"] = 2
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="q1: a gate is a hidden test of 0 points"):
        spec.load(path)
    data["questions"][0]["tests"][1]["points"] = 0
    data["questions"][0]["points"] = 1
    data["personal"] = ["nothing"]
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="personal: no personal reference nothing"):
        spec.load(path)


# ------------------------------------------------------------------------------ built and graded


def _copy_course(tmp: Path) -> Path:
    """A copy of the project with the course for everyone as ``make course`` built it (what --personal needs)."""
    if not (COURSE / "autograder" / "references.json").is_file():
        pytest.skip("the course is not built: run `make course` first")
    root = tmp / "project"
    shutil.copytree(ROOT / "course", root / "course", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(COURSE / "autograder", root / "_build" / "course" / "autograder")
    shutil.copytree(COURSE / "student" / "assignments", root / "_build" / "course" / "student" / "assignments")
    return root


@pytest.mark.course
def test_a_personal_class_each_graded_full_on_its_own_body_and_zero_with_a_neighbours_numbers(tmp_path):
    from quadgait.course.gradebook import grade

    root = _copy_course(tmp_path)
    (tmp_path / "roster.csv").write_text(ROSTER)
    cmd = [sys.executable, str(ROOT / "course" / "build.py"), "--root", str(root), "--personal",
           str(tmp_path / "roster.csv"), "a01", "a02"]  # fmt: skip
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
    assert run.returncode == 0, run.stderr[-3000:]  # the build graded every student's solution: full marks
    out = root / "_build" / "course"
    bodies = {}
    for s in CLASS:
        for name in ("a01-model", "a02-derivation"):
            nb = json.loads((out / "personal" / s / f"{name}.ipynb").read_text())
            assert nb["metadata"]["quadgait"]["body"] == personal.body_of(s)
        bodies[s] = nb["metadata"]["quadgait"]["body"]
    assert len({json.dumps(b, sort_keys=True) for b in bodies.values()}) == 3
    subs = tmp_path / "subs"
    for s in ("alice", "carol"):
        (subs / s).mkdir(parents=True)
        shutil.copy(out / "personal-solutions" / s / "a01-model.ipynb", subs / s)
    (subs / "bob").mkdir()  # bob hands in alice's notebook: her numbers, graded against his body
    shutil.copy(out / "personal-solutions" / "alice" / "a01-model.ipynb", subs / "bob")
    rows = {r["student"]: r for r in grade(subs, tmp_path / "grades.csv", autograder=out / "autograder-personal",
                                            progress=False)}  # fmt: skip
    for s in ("alice", "carol"):
        assert rows[s]["total"] == rows[s]["max"] == 7 and rows[s]["q2"] == 2, rows[s]
        assert rows[s]["body"] == personal.label(personal.body_of(s)) and rows[s]["status"] == "graded"
    bob = rows["bob"]
    assert bob["q2"] == 0 and bob["q1"] == 2 and bob["q3"] == 3, bob  # only the question with bob's numbers
    assert bob["body"] == personal.label(personal.body_of("bob"))
    assert "another body than bob's" in bob["status"] and "signed 'alice'" in bob["status"]
    feedback = (tmp_path / "feedback" / "bob" / "a01-model.txt").read_text()
    assert "Zero for this question: k_hind and k_front are not those" in feedback
    head = (tmp_path / "grades.csv").read_text().splitlines()[0]
    assert head.endswith(",status,body")
    ran = json.loads((tmp_path / "executed" / "bob" / "a01-model.ipynb").read_text())  # as the grader ran it
    printed = [o["text"] for c in ran["cells"] for o in c.get("outputs", []) if o["output_type"] == "stream"]
    pair = personal.leg_pair(personal.body_of("alice"))
    assert f"{pair[0]} {pair[1]}\n" in printed  # bob's copy printed alice's numbers
