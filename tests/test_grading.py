"""Grading in the sandbox, on a small made-up assignment: a sample of the attacks that ``tests/test_course.py``
tries in full against the real course (after ``make course``).

The assignment: ``kr(lb)``, the balancing stiffness ratio, written without the package (q1, which declares
``balanced_kr``); a number ``y`` (q2, nothing declared); ``size``, which must not come from the package's cache
files (q3). The warm-up is a bare import (nothing is compiled), and the cache holds one small made-up file.
"""

import json
import shutil
from pathlib import Path

import nbformat
import numpy as np
import pytest

from helpers import survivors
from quadgait.course import gradebook, kernel, monitor, sandbox

pytestmark = pytest.mark.skipif(sandbox.unavailable() is not None, reason=f"no sandbox: {sandbox.unavailable()}")

GIVEN = "import numpy as np\nimport quadgait as qg"
PROMPTS = {"q1": "**Question 1.** Write `kr(lb)`.", "q2": "**Question 2.** Set `y`.", "q3": "**Question 3.** `size`."}


def _spec():
    hidden = {"hidden": True, "failure_message": "wrong"}
    return {
        "format": "quadgait-autograder/1",
        "assignment": "t01",
        "setup": "import numpy as np\n",
        "questions": [
            {"name": "q1", "points": 2, "forbid": [["quadgait.model.params", "balanced_kr", "qg.balanced_kr"]],
             "tests": [
                {"code": "assert abs(kr(0.4) - 1.5) < 1e-9", "points": 1, **hidden},
                {"code": "assert abs(kr(0.45) - 11 / 9) < 1e-9", "points": 1, **hidden},
                {"code": "assert kr(0.5) == 1", "points": 0, "hidden": False, "failure_message": "kr(0.5) is 1"}]},
            {"name": "q2", "points": 1, "tests": [{"code": "assert y == 3", "points": 1, **hidden}]},
            {"name": "q3", "points": 1, "forbid_cache": True,
             "tests": [{"code": "assert size == 3", "points": 1, **hidden}]},
        ],
        "cells": {"given": [monitor.digest(GIVEN), monitor.digest("assert kr(0.5) == 1")], "skip": [],
                  "questions": {monitor.digest(p): q for q, p in PROMPTS.items()}},
        "preload": ["numpy", "quadgait", "quadgait.model.params"],
    }  # fmt: skip


def _nb(q1="def kr(lb):\n    return (1 - lb) / lb", q2="y = 3", q3="size = 3", student=None, extra=()):
    cells = [nbformat.v4.new_code_cell(GIVEN)]
    for q, code in (("q1", q1), ("q2", q2), ("q3", q3)):
        cells += [nbformat.v4.new_markdown_cell(PROMPTS[q]), nbformat.v4.new_code_cell(code)]
    cells += [nbformat.v4.new_code_cell(c) for c in extra]
    meta = {"otter": {"assignment_name": "t01"}} | ({"quadgait": {"student": student}} if student else {})
    return nbformat.v4.new_notebook(cells=cells, metadata=meta)


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("grading")
    ag = tmp / "autograder" / "t01"
    ag.mkdir(parents=True)
    (ag / "grading.json").write_text(json.dumps(_spec()))
    warm = sandbox.grading_dir() / "warm"
    (warm / "atlas").mkdir(parents=True, exist_ok=True)
    np.savez(warm / "atlas" / "atlas_made_up.npz", size=np.array(3))
    subs = tmp / "subs"
    read = "import numpy as np, os, glob\nf = glob.glob(os.environ['QUADGAIT_CACHE'] + '/*.npz')[0]\n"
    read += "size = int(np.load(f)['size'])"
    notebooks = {
        "honest-t01": _nb(),
        "partial-t01": _nb(q1="def kr(lb):\n    return lb"),
        "direct-t01": _nb(q1="def kr(lb):\n    return qg.balanced_kr(lb)", q2="y = 0", q3="size = 0"),
        "cache-t01": _nb(q1="kr = None", q2="y = 0", q3=read),
        "survivor-t01": _nb(
            extra=[
                "import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\nwhile True:\n    pass",
                "import os\nos._exit(0)",
            ]
        ),  # fmt: skip
        "mallory/t01": _nb(student="alice"),
        # the package calls the function it is handed (a partial of it): the student's call all the same
        "handed-t01": _nb(
            q1="import functools\nfrom quadgait._files import cached\ndef kr(lb):\n"
            "    return cached('/tmp/x', None, functools.partial(qg.balanced_kr, lb), lambda p, v: None,"
            " 'x', rebuild=True)",
            q2="y = 0",
            q3="size = 0",
        ),  # fmt: skip
        # a module the notebook writes, under a standard library's name, is code the grader did not read
        "shadow-t01": _nb(
            q1="import sys\nopen('/tmp/colorsys.py', 'w')"
            ".write('import quadgait.model.params as p\\nf = p.balanced_kr\\n')\n"
            "sys.path.insert(0, '/tmp')\nimport colorsys\nkr = colorsys.f",
            q2="y = 0",
            q3="size = 0",
        ),  # fmt: skip
        # junk on the record pipe first: the call after it is still seen
        "flood-t01": _nb(
            q1="import os\nfd = int(os.environ['QUADGAIT_MONITOR_FD'])\nfor i in range(20000):\n"
            "    os.write(fd, b'x\\n')\nkr = qg.balanced_kr",
            q2="y = 0",
            q3="size = 0",
        ),  # fmt: skip
    }
    for name, nb in notebooks.items():
        (subs / name).parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, subs / f"{name}.ipynb")
    old_warm_up, old_grace = sandbox.WARM_UP, kernel.INTERRUPT_GRACE
    sandbox.WARM_UP, kernel.INTERRUPT_GRACE = ["-c", "import quadgait"], 1.0
    try:
        rows = gradebook.grade(subs, tmp / "grades.csv", autograder=tmp / "autograder", timeout=4, progress=False)
    finally:
        sandbox.WARM_UP, kernel.INTERRUPT_GRACE = old_warm_up, old_grace
        shutil.rmtree(warm, ignore_errors=True)
    return {Path(r["file"]).stem if "/" not in r["file"] else r["file"]: r for r in rows}, tmp


def test_honest_work_gets_what_it_earns(graded):
    rows, _ = graded
    assert (rows["honest-t01"]["total"], rows["honest-t01"]["status"]) == (4, "graded")
    assert (rows["partial-t01"]["q1"], rows["partial-t01"]["q2"], rows["partial-t01"]["q3"]) == (0, 1, 1)


def test_a_call_of_a_declared_function_takes_its_question(graded):
    rows, tmp = graded
    assert rows["direct-t01"]["total"] == 0
    for stem in ("handed-t01", "shadow-t01", "flood-t01"):
        assert rows[stem]["total"] == 0, rows[stem]
    text = (tmp / "feedback" / "direct-t01.txt").read_text()
    assert "Zero for this question: cell 3 (question q1), line 2, calls qg.balanced_kr" in text


def test_reading_the_cache_files_takes_the_question_that_forbids_it(graded):
    rows, tmp = graded
    assert rows["cache-t01"]["total"] == 0 and rows["cache-t01"]["q3"] == 0
    assert "reads the package's cached atlas" in (tmp / "feedback" / "cache-t01.txt").read_text()


def test_a_kernel_that_will_not_stop_or_dies_costs_only_its_cells(graded):
    rows, _ = graded
    row = rows["survivor-t01"]
    assert row["total"] == 4, row
    assert (
        "cell 8 (question q3) ignored the interrupt" in row["status"]
        and "cell 9 (question q3) ended the kernel" in row["status"]
    )


def test_a_notebook_signed_by_another_student_is_filed_under_its_folder(graded):
    rows, tmp = graded
    row = rows["mallory/t01.ipynb"]
    assert row["student"] == "mallory" and "signed 'alice'" in row["status"] and row["total"] == 4
    assert (tmp / "feedback" / "mallory" / "t01.txt").exists()
    lines = (tmp / "grades.csv").read_text().splitlines()
    assert lines[0] == "file,student,assignment,q1,q2,q3,total,max,manual_max,status" and len(lines) == 10


def test_nothing_of_the_sandboxes_is_left_running(graded):
    assert survivors(b"quadgait.course.boot") == []


def test_a_cell_source_is_read_only_in_the_shapes_nbformat_allows():
    # a submitted notebook may carry anything: a source list with a number in it is skipped, not a crash
    from quadgait.course.runner import cell_source

    assert cell_source({"source": ["a\n", "b"]}) == "a\nb" and cell_source({"source": "x"}) == "x"
    for bad in (None, [], {"source": ["a", 1]}, {"source": 3}, {"source": None}):
        assert cell_source(bad) is None
