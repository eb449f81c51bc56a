"""The teacher's side of grading, on a small made-up class: regrading, the late flag, hand-graded points merged,
the instructor's copy of the feedback, and the exports for Canvas and Gradescope, each parsed back.

Three students (alice, bob, carol) hand in two made-up assignments (t01, t02) of three questions: q1 (2 points)
and q2 (1 point) graded automatically, q3 (3 points) graded by hand, with a rubric. The notebooks run without the
sandbox (``no_sandbox=True``: what is tested here is the bookkeeping, which is the same in it), so these tests
need no bubblewrap; ``tests/test_grading.py`` and ``tests/test_class.py`` grade in the sandbox.
"""

import csv
import io
import json
import os
import re
import shutil
from datetime import datetime
from pathlib import Path

import nbformat
import pytest

from quadgait.course import gradebook, kernel, monitor, packet, sandbox, teacher

GIVEN = "import numpy as np"
PROMPTS = {"q1": "**Question 1.** Set `x`.", "q2": "**Question 2.** Set `y`.", "q3": "**Question 3.** Explain."}
RUBRIC = "RUBRIC-LINE: 3 points for naming the cause"
STUDENTS = ("alice", "bob", "carol")
DEADLINE = "2027-01-15T23:59"


def _spec(name: str) -> dict:
    hidden = {"hidden": True, "failure_message": "not the value asked for"}
    return {
        "format": "quadgait-autograder/1",
        "assignment": name,
        "setup": "",
        "questions": [
            {"name": "q1", "points": 2, "tests": [{"code": "assert x == 1", "points": 2, **hidden}]},
            {"name": "q2", "points": 1, "tests": [{"code": "assert y == 2", "points": 1, **hidden}]},
            {"name": "q3", "points": 3, "manual": True, "rubric": [RUBRIC]},
        ],
        "cells": {"given": [monitor.digest(GIVEN)], "skip": [],
                  "questions": {monitor.digest(p): q for q, p in PROMPTS.items()}},
        "preload": ["numpy"],
    }  # fmt: skip


def _nb(assignment: str, x: int = 1, y: int = 2, claims: str | None = None, answer: str = "Because of the spring."):
    cells = [nbformat.v4.new_code_cell(GIVEN)]
    for q, code in (("q1", f"x = {x}"), ("q2", f"y = {y}")):
        cells += [nbformat.v4.new_markdown_cell(PROMPTS[q]), nbformat.v4.new_code_cell(code)]
    cells += [nbformat.v4.new_markdown_cell(PROMPTS["q3"]), nbformat.v4.new_markdown_cell(answer)]
    cells += [nbformat.v4.new_markdown_cell("<!-- END QUESTION -->"), nbformat.v4.new_markdown_cell("AFTER-THE-END")]
    meta = {"otter": {"assignment_name": assignment}}
    if claims:  # what a student may write about the time: never read
        meta["quadgait"] = {"submitted": claims, "collected": claims}
    return nbformat.v4.new_notebook(cells=cells, metadata=meta)


def _stamp(text: str) -> float:
    return datetime.fromisoformat(text).timestamp()


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    """The class graded once (no deadline, nothing by hand): its folder, gradebook and feedback."""
    tmp = tmp_path_factory.mktemp("teacher")
    for a in ("t01", "t02"):
        (tmp / "autograder" / a).mkdir(parents=True)
        (tmp / "autograder" / a / "grading.json").write_text(json.dumps(_spec(a)))
        for s in STUDENTS:
            path = tmp / "subs" / s / f"{a}.ipynb"
            path.parent.mkdir(parents=True, exist_ok=True)
            nbformat.write(_nb(a, x=0 if s == "bob" else 1, claims="2027-01-01T00:00"), path)
            os.utime(path, (_stamp("2027-01-15T12:00"),) * 2)  # collected before the deadline
    mp = pytest.MonkeyPatch()
    mp.setenv("QUADGAIT_CACHE", str(tmp / "cache"))  # a warm cache of its own (a bare import: nothing compiled)
    mp.setattr(sandbox, "WARM_UP", ["-c", "import quadgait"])
    try:
        rows = gradebook.grade(tmp / "subs", tmp / "grades.csv", **_opts(tmp))
        yield {"tmp": tmp, "rows": rows, "text": (tmp / "grades.csv").read_text()}
    finally:
        mp.undo()


def _opts(tmp: Path) -> dict:
    return {"autograder": tmp / "autograder", "timeout": 20, "progress": False, "no_sandbox": True}


@pytest.fixture
def copy(klass, tmp_path):
    """A copy of the graded class (its submissions, gradebook and feedback) that a test may change."""
    for name in ("subs", "feedback", "feedback-instructor"):
        shutil.copytree(klass["tmp"] / name, tmp_path / name)
    shutil.copy2(klass["tmp"] / "grades.csv", tmp_path / "grades.csv")
    for path in (klass["tmp"] / "subs").rglob("*.ipynb"):  # copytree keeps the times; said here to be sure
        shutil.copystat(path, tmp_path / path.relative_to(klass["tmp"]))
    return tmp_path


def _rows(path: Path) -> dict:
    return {(r["student"], r["assignment"]): r for r in csv.DictReader(io.StringIO(path.read_text(), newline=""))}


def _lines(text: str, but=()) -> list:
    return [line for line in text.splitlines() if not any(line.startswith(f"{s}/{a}.ipynb,") for s, a in but)]


def _write_csv(path: Path, head: list, rows: list) -> Path:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        w.writerows(rows)
    return path


# ------------------------------------------------------------------------------------------- grading


def test_first_grading_keeps_its_columns_and_the_rubric_only_in_the_instructors_copy(klass):
    tmp = klass["tmp"]
    assert klass["text"].splitlines()[0] == "file,student,assignment,q1,q2,q3,total,max,manual_max,status"
    rows = _rows(tmp / "grades.csv")
    assert len(rows) == 6 and rows[("bob", "t01")]["total"] == "1" and rows[("alice", "t01")]["total"] == "3"
    assert all(r["q3"] == "" and r["manual_max"] == "3" for r in rows.values())
    for s in STUDENTS:
        for a in ("t01", "t02"):
            mine = (tmp / "feedback" / s / f"{a}.txt").read_text()
            theirs = (tmp / "feedback-instructor" / s / f"{a}.txt").read_text()
            assert RUBRIC not in mine and "rubric" not in mine
            assert f"rubric: {RUBRIC}" in theirs
            assert [line for line in theirs.splitlines() if "rubric" not in line] == mine.splitlines()


def test_regrading_one_student_replaces_just_that_row(klass, copy):
    nbformat.write(_nb("t01", x=1), copy / "subs" / "bob" / "t01.ipynb")  # bob's corrected notebook
    before = (copy / "grades.csv").read_text()
    rows = gradebook.grade(copy / "subs", copy / "grades.csv", only="bob", assignment="t01", **_opts(klass["tmp"]))
    after = (copy / "grades.csv").read_text()
    assert [(r["student"], r["assignment"], r["total"]) for r in rows] == [("bob", "t01", 3)]
    assert _rows(copy / "grades.csv")[("bob", "t01")]["q1"] == "2"
    assert _lines(after, but=[("bob", "t01")]) == _lines(before, but=[("bob", "t01")])  # the others, as they were


def test_regrading_an_assignment_keeps_the_other_assignment_as_it_was(klass, copy):
    nbformat.write(_nb("t02", x=1), copy / "subs" / "bob" / "t02.ipynb")
    before = (copy / "grades.csv").read_text()
    (copy / "feedback" / "alice" / "t01.txt").write_text("kept")
    rows = gradebook.grade(copy / "subs", copy / "grades.csv", assignment="t02", **_opts(klass["tmp"]))
    after = (copy / "grades.csv").read_text()
    assert sorted(r["student"] for r in rows) == list(STUDENTS) and {r["assignment"] for r in rows} == {"t02"}
    t01 = [(s, "t01") for s in STUDENTS]
    t02 = [(s, "t02") for s in STUDENTS]
    assert _lines(after, but=t02) == _lines(before, but=t02)
    assert _lines(after, but=t01) != _lines(before, but=t01)  # bob's t02 changed
    assert (copy / "feedback" / "alice" / "t01.txt").read_text() == "kept"


def test_late_is_from_the_collected_time_never_from_the_notebook(klass, copy):
    late = copy / "subs" / "carol" / "t02.ipynb"
    os.utime(late, (_stamp("2027-01-16T01:30"),) * 2)  # its file, collected after the deadline
    gradebook.grade(copy / "subs", copy / "grades.csv", assignment="t02", deadline=DEADLINE, **_opts(klass["tmp"]))
    head = (copy / "grades.csv").read_text().splitlines()[0]
    assert head.endswith(",status,late")
    rows = _rows(copy / "grades.csv")
    carol = rows[("carol", "t02")]
    assert carol["late"] == "yes" and "collected 2027-01-16T01:30, 1 h 31 min after the deadline" in carol["status"]
    assert rows[("alice", "t02")]["late"] == "" and "late" not in rows[("alice", "t02")]["status"]
    assert rows[("carol", "t01")]["late"] == ""  # a kept row, graded without a deadline
    # the teacher's collected.csv decides over the files' times
    times = [[f"{s}/t02.ipynb", "2027-01-16T00:00" if s == "alice" else "2027-01-15T23:00"] for s in STUDENTS]
    collected = _write_csv(copy / "collected.csv", ["file", "time"], times)
    gradebook.grade(
        copy / "subs", copy / "grades.csv", assignment="t02", deadline=DEADLINE, collected=collected,
        **_opts(klass["tmp"]),
    )  # fmt: skip
    rows = _rows(copy / "grades.csv")
    assert [rows[(s, "t02")]["late"] for s in STUDENTS] == ["yes", "", ""]


def test_hand_graded_points_are_merged_into_the_total(klass, copy):
    manual = _write_csv(
        copy / "manual.csv",
        ["student", "assignment", "question", "points", "comment"],
        [["alice", "t01", "q3", "2.5", "names the spring,\nnot the damping"], ["Alice", "t02", "q3", "1", ""]],
    )
    before = (copy / "grades.csv").read_text()
    gradebook.grade(copy / "subs", copy / "grades.csv", only="alice", assignment="t01", manual=manual,
                    **_opts(klass["tmp"]))  # fmt: skip
    rows = _rows(copy / "grades.csv")
    assert (rows[("alice", "t01")]["q3"], rows[("alice", "t01")]["total"]) == ("2.5", "5.5")
    assert (rows[("alice", "t01")]["max"], rows[("alice", "t01")]["manual_max"]) == ("3", "3")
    # alice's t02 is not regraded: its row takes the points, the automatic ones as they were
    assert (rows[("alice", "t02")]["q3"], rows[("alice", "t02")]["total"]) == ("1", "4")
    others = [(s, a) for s in ("alice",) for a in ("t01", "t02")]
    assert _lines((copy / "grades.csv").read_text(), but=others) == _lines(before, but=others)
    mine = (copy / "feedback" / "alice" / "t01.txt").read_text()
    assert "q3: 2.5 / 3 (graded by hand)\n  names the spring, not the damping\n" in mine  # the comment on one line
    assert RUBRIC not in mine and RUBRIC in (copy / "feedback-instructor" / "alice" / "t01.txt").read_text()


MANUAL_HEAD = ["student", "assignment", "question", "points", "comment"]
BAD = [
    ({"deadline": "next friday"}, "not an ISO 8601 time"),
    ({"deadline": "2027-13-01T00:00"}, "not an ISO 8601 time"),
    ({"only": "zed"}, "--only zed: no notebook of that student"),
    ({"assignment": "t09"}, "--assignment t09: no notebook of that assignment"),
    ({"collected": [["bob/t01.ipynb", "2027-01-15"]]}, "give --deadline too"),
    ({"deadline": DEADLINE, "collected": [["bob/t01.ipynb", "soon"]]}, "row 2: the time 'soon' is not ISO 8601"),
    ({"deadline": DEADLINE, "collected": [["eve/t01.ipynb", "2027-01-15T00:00"]]}, "eve/t01.ipynb is not a notebook"),
    ({"deadline": DEADLINE, "collected": [["bob/t01.ipynb", "2027-01-15T00:00"]] * 2}, "listed twice"),
    ({"deadline": DEADLINE, "collected": [["bob/t01.ipynb", "2027-01-15T00:00"]]}, "no time for alice/t01.ipynb"),
    ({"manual": [["bob", "t01", "q3", "4", ""]]}, "row 2: 4 points, but t01 q3 is out of 3"),
    ({"manual": [["bob", "t01", "q7", "1", ""]]}, "t01 has no question 'q7'"),
    ({"manual": [["bob", "t01", "q1", "1", ""]]}, "t01 q1 is graded automatically"),
    ({"manual": [["bob", "t01", "q3", "1", ""], ["BOB", "t01", "q3", "2", ""]]}, "row 3: BOB, t01, q3 is given"),
    ({"manual": [["bob", "t01", "q3", "lots", ""]]}, "the points 'lots' are not a number"),
    ({"manual": [["bob", "t01", "q3", "-1", ""]]}, "must be a number at least 0"),
    ({"manual": [["eve", "t01", "q3", "1", ""]]}, "the gradebook has no row of eve for t01"),
]


@pytest.mark.parametrize("kwargs, match", BAD, ids=[m for _, m in BAD])
def test_bad_input_is_one_error_before_any_grading(klass, copy, kwargs, match):
    kwargs = dict(kwargs)
    if "collected" in kwargs:
        kwargs["collected"] = _write_csv(copy / "collected.csv", ["file", "time"], kwargs["collected"])
    if "manual" in kwargs:
        kwargs["manual"] = _write_csv(copy / "manual.csv", MANUAL_HEAD, kwargs["manual"])
    before = (copy / "grades.csv").read_bytes()
    shutil.rmtree(copy / "feedback")
    with pytest.raises(ValueError, match=match) as err:
        gradebook.grade(copy / "subs", copy / "grades.csv", **kwargs, **_opts(klass["tmp"]))
    assert "\n" not in str(err.value)
    assert (copy / "grades.csv").read_bytes() == before and not (copy / "feedback").exists()


# ------------------------------------------------------------------------------------------- exports

ROSTER = [
    ["alice", "Alice Liddell", "alice@example.edu", "1001"],
    ["bob", "=Bob Tables", "bob@example.edu", "1002"],  # a name that starts like a formula
    ["dave", "Dave Null", "dave@example.edu", "1004"],  # on the roster, handed in nothing
]  # carol handed in but is not on the roster


@pytest.mark.parametrize("fmt", ["canvas", "gradescope"])
def test_an_export_parses_back_with_one_warning_per_gap(klass, tmp_path, fmt):
    roster = _write_csv(tmp_path / "roster.csv", ["student", "name", "email", "lms_id"], ROSTER)
    said = []
    text = gradebook.export(klass["tmp"] / "grades.csv", roster, fmt, warn=said.append)
    table = list(csv.reader(io.StringIO(text, newline="")))
    if fmt == "canvas":
        assert table[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "t01", "t02"]
        assert table[1] == ["Points Possible", "", "", "", "", "6", "6"]
        people = table[2:]
        assert [r[1] for r in people] == ["1001", "1002", "1004"] and people[0][3] == "alice@example.edu"
    else:
        assert table[0] == ["Name", "Email", "SID", "t01", "t02"]
        people = table[1:]
        assert [r[2] for r in people] == ["1001", "1002", "1004"] and people[0][1] == "alice@example.edu"
    assert [r[-2:] for r in people] == [["3", "3"], ["1", "1"], ["", ""]]
    assert people[1][0] == "'=Bob Tables"
    assert said == [
        "export: carol has grades but is not in the roster; left out",
        "export: dave (roster) has no grade for t01, t02; left empty",
    ]


def test_an_export_counts_the_hand_graded_points(klass, tmp_path):
    rows = list(csv.DictReader(io.StringIO((klass["tmp"] / "grades.csv").read_text(), newline="")))
    rows[0]["total"] = "5.5"  # alice, t01, with her hand-graded points merged
    roster = [dict(zip(["student", "name", "email", "lms_id"], r, strict=True)) for r in ROSTER[:1]]
    table = list(csv.DictReader(io.StringIO(gradebook.export(rows, roster, "gradescope", warn=lambda line: None))))
    assert table[0]["t01"] == "5.5"


@pytest.mark.parametrize(
    "rows, match",
    [
        ([["alice", "A", "a@x", "1"], ["ALICE", "B", "b@x", "2"]], "row 3: the student ALICE is listed twice"),
        ([["alice", "A", "a@x", "1"], ["bob", "B", "b@x", "1"]], "row 3: the lms_id 1 is listed twice"),
        ([["alice", "A", "a@x", ""]], "row 2: a student needs"),
    ],
)
def test_a_bad_roster_is_one_error(klass, tmp_path, rows, match):
    roster = _write_csv(tmp_path / "roster.csv", ["student", "name", "email", "lms_id"], rows)
    with pytest.raises(ValueError, match=match):
        gradebook.export(klass["tmp"] / "grades.csv", roster, "canvas")
    with pytest.raises(ValueError, match="no column name, email, lms_id"):
        gradebook.export(klass["tmp"] / "grades.csv", _write_csv(tmp_path / "r.csv", ["student"], []), "canvas")


# ------------------------------------------------------------------------------------------- the TA's packet


def test_the_tas_packet_shows_the_answers_beside_the_rubric_and_its_sheet_feeds_manual(klass, copy):
    attack = "<script>alert('x')</script> <img src=x onerror=alert(1)> it is the spring"
    nbformat.write(_nb("t01", answer=attack), copy / "subs" / "carol" / "t01.ipynb")
    said = []
    files = packet.packet(copy / "subs", copy / "packet", autograder=klass["tmp"] / "autograder", warn=said.append)
    assert [f.name for f in files] == ["t01.html", "t01-manual.csv", "t02.html", "t02-manual.csv"] and not said
    page = (copy / "packet" / "t01.html").read_text()
    assert page.count('<section class="student">') == 3 and page.count(RUBRIC) == 3
    assert page.count("Because of the spring.") == 2 and "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;" in page
    assert "<script" not in page and "<img" not in page
    assert "END QUESTION" not in page and "AFTER-THE-END" not in page  # the answer ends where Otter ends it
    sheet = copy / "packet" / "t01-manual.csv"
    rows = list(csv.DictReader(io.StringIO(sheet.read_text(), newline="")))
    assert [(r["student"], r["question"], r["points"]) for r in rows] == [(s, "q3", "") for s in STUDENTS]
    # the TA fills it in; the teacher merges it
    filled = [[r["student"], r["assignment"], r["question"], "2", "ok"] for r in rows]
    _write_csv(sheet, MANUAL_HEAD, filled)
    gradebook.grade(copy / "subs", copy / "grades.csv", assignment="t01", manual=sheet, **_opts(klass["tmp"]))
    assert [_rows(copy / "grades.csv")[(s, "t01")]["total"] for s in STUDENTS] == ["5", "3", "5"]
    files = packet.packet(copy / "subs", copy / "packet", autograder=klass["tmp"] / "autograder", warn=said.append)
    assert "t01-manual.csv" not in [f.name for f in files] and len(said) == 2 and "kept as it is" in said[0]
    assert list(csv.reader(io.StringIO(sheet.read_text(), newline="")))[1][3] == "2"  # the TA's points are kept


PNG_1PX = "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="


def test_the_packet_shows_the_outputs_of_the_grading_never_the_notebooks_own(klass, copy):
    nb = _nb("t01")
    shows = nbformat.v4.new_code_cell(
        "from IPython.display import HTML, SVG, Image, display\nimport base64\n"
        "print('<b>PRINTED-LINE</b>')\ndisplay(HTML('<script>alert(1)</script>'))\n"
        f"display(Image(data=base64.b64decode('{PNG_1PX}')))\n"
        "display(SVG('<svg xmlns=\"http://www.w3.org/2000/svg\"><text>SVG-TEXT</text></svg>'))\n1 / 0"
    )
    shows.outputs = [nbformat.v4.new_output("stream", name="stdout", text="FAKE-STORED-OUTPUT")]
    nb.cells.insert(6, shows)  # under q3's prompt, before the written answer
    nbformat.write(nb, copy / "subs" / "carol" / "t01.ipynb")
    gradebook.grade(copy / "subs", copy / "grades.csv", only="carol", assignment="t01", **_opts(klass["tmp"]))
    ran = json.loads((copy / "executed" / "carol" / "t01.ipynb").read_text())
    assert [c.get("outputs") for c in ran["cells"] if c["cell_type"] == "code"][0] == []  # given: not run here
    kinds = [o["output_type"] for o in ran["cells"][6]["outputs"]]
    assert kinds == ["stream", *["display_data"] * 3, "error"]  # the HTML and the SVG: their text/plain only
    kw = {"autograder": klass["tmp"] / "autograder", "assignment": "t01", "warn": lambda _: None}
    packet.packet(copy / "subs", copy / "packet", executed=copy / "executed", **kw)
    page = (copy / "packet" / "t01.html").read_text()
    carol = page.split("<h2>carol</h2>")[1]
    assert "&lt;b&gt;PRINTED-LINE&lt;/b&gt;" in carol and "ZeroDivisionError" in carol
    assert f'src="data:image/png;base64,{PNG_1PX}"' in carol and carol.count("<img") == 1
    assert "<script" not in page and "<svg" not in page
    shown = re.findall(r'<pre class="output">(.*?)</pre>', carol, re.S)
    assert shown[0] == "&lt;b&gt;PRINTED-LINE&lt;/b&gt;\n" and len(shown) == 3  # and the HTML's, the SVG's text
    assert not any("alert" in x or "SVG-TEXT" in x for x in shown)  # their text/plain, never their markup
    assert "FAKE-STORED-OUTPUT" not in page  # what the notebook came with is not the grader's
    packet.packet(copy / "subs", copy / "packet2", **kw)  # without the executed notebooks: no outputs at all
    assert "PRINTED-LINE" in (copy / "packet2" / "t01.html").read_text().split("<h2>carol</h2>")[1]
    assert '<pre class="output">' not in (copy / "packet2" / "t01.html").read_text()


def test_a_cell_that_floods_its_output_is_cut_and_the_grading_goes_on(klass, copy):
    nb = _nb("t01")
    flood = "import threading\nforever = lambda: [print('x' * 999) for _ in iter(int, 1)]\n"
    flood += "threading.Thread(target=forever, daemon=True).start()"
    nb.cells.insert(1, nbformat.v4.new_code_cell(flood))
    nbformat.write(nb, copy / "subs" / "carol" / "t01.ipynb")
    rows = gradebook.grade(copy / "subs", copy / "grades.csv", only="carol", assignment="t01", **_opts(klass["tmp"]))
    assert (rows[0]["q1"], rows[0]["q2"]) == (2, 1), rows[0]  # the cells after it ran, the tests too
    ran = json.loads((copy / "executed" / "carol" / "t01.ipynb").read_text())
    shown = [o for c in ran["cells"] if c["cell_type"] == "code" for o in c["outputs"]]
    assert sum(len(json.dumps(o)) for o in shown) < 3 * kernel.MAX_OUTPUT
    assert any("the grader kept the first" in o.get("text", "") for o in shown)


def test_a_name_written_formula_safe_reads_back_as_the_name(tmp_path):
    manual = _write_csv(tmp_path / "m.csv", MANUAL_HEAD, [["'-dan", "t01", "q3", "1", ""]])
    assert list(teacher.read_manual(manual)) == [("-dan", "t01")]  # as the packet's sheet writes the student -dan
    roster = _write_csv(tmp_path / "r.csv", ["student", "name", "email", "lms_id"], [["'-dan", "D", "d@x", "9"]])
    assert teacher.read_roster(roster)[0]["student"] == "-dan"


# ------------------------------------------------------------------------------------------- the command line


def _argv(klass, copy, *more) -> list:
    ag = str(klass["tmp"] / "autograder")
    return ["grade", str(copy / "subs"), "--out", str(copy / "new.csv"), "--autograder", ag, "--no-sandbox",
            "--quiet", *more]  # fmt: skip


@pytest.mark.parametrize(
    "more, match",
    [
        (["--deadline", "2027-01-15 at noon"], "not an ISO 8601 time"),
        (["--format", "canvas"], "--roster and --format go together"),
        (["--format", "moodle"], "invalid choice"),
        (["--only", "zed"], "--only zed: no notebook"),
        (["--assignment", "t09"], "--assignment t09: no notebook"),
        (["--manual", "MANUAL"], "4 points, but t01 q3 is out of 3"),
        (["--roster", "ROSTER", "--format", "canvas"], "no column email, lms_id"),
        (["--deadline", DEADLINE, "--collected", "COLLECTED"], "is not ISO 8601"),
    ],
)
def test_cli_bad_teacher_input_is_one_line_and_writes_nothing(klass, copy, capsys, more, match):
    from quadgait.cli import main

    files = {
        "MANUAL": _write_csv(copy / "m.csv", MANUAL_HEAD, [["bob", "t01", "q3", "4", ""]]),
        "ROSTER": _write_csv(copy / "r.csv", ["student", "name"], [["bob", "Bob"]]),
        "COLLECTED": _write_csv(copy / "c.csv", ["file", "time"], [["bob/t01.ipynb", "noon"]]),
    }
    shutil.rmtree(copy / "feedback")
    try:
        code = main(_argv(klass, copy, *(str(files.get(m, m)) for m in more)))
    except SystemExit as exc:  # argparse
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and match in err and "Traceback" not in err, err
    assert len([line for line in err.splitlines() if "error" in line]) == 1, err
    assert not (copy / "new.csv").exists() and not (copy / "feedback").exists()


def test_cli_regrades_merges_and_exports(klass, copy, capsys, monkeypatch):
    from quadgait.cli import main

    monkeypatch.setenv("QUADGAIT_CACHE", str(klass["tmp"] / "cache"))
    monkeypatch.setattr(sandbox, "WARM_UP", ["-c", "import quadgait"])
    manual = _write_csv(copy / "m.csv", MANUAL_HEAD, [["carol", "t02", "q3", "3", "clear"]])
    roster = _write_csv(copy / "r.csv", ["student", "name", "email", "lms_id"], ROSTER)
    argv = _argv(klass, copy, "--only", "carol", "--assignment", "t02", "--manual", str(manual), "--deadline",
                 DEADLINE, "--roster", str(roster), "--format", "canvas", "--packet", str(copy / "packet"))  # fmt: skip
    argv[argv.index("--out") + 1] = str(copy / "grades.csv")
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "graded 1 of 1 notebooks" in out and f"wrote {copy / 'grades-canvas.csv'} for canvas" in out
    assert f"wrote the TA's packet in {copy / 'packet'}: t02.html, t02-manual.csv" in out
    assert err.splitlines() == [
        "quadgait grade: warning: export: carol has grades but is not in the roster; left out",
        "quadgait grade: warning: export: dave (roster) has no grade for t01, t02; left empty",
    ]
    assert _rows(copy / "grades.csv")[("carol", "t02")]["total"] == "6"
    table = list(csv.reader(io.StringIO((copy / "grades-canvas.csv").read_text(), newline="")))
    assert table[1][-2:] == ["6", "6"] and table[2][-2:] == ["3", "3"]
