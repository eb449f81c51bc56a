"""Grading the course assignments: a class's notebooks in, a gradebook and feedback out.

The course's assignments are authored once each in ``course/assignments/``
(Otter-Grader's master-notebook format); ``make course`` turns them into the
student notebooks, the instructor's solutions and the autograder in
``_build/course/`` (the teacher's guide in the book explains the whole
round). This module is the grading half, behind ``python -m quadgait grade``:

- :func:`grade` runs every notebook of a folder against the autograder's
  hidden tests, each in its own process and kernel with a time limit, two
  at a time by default, and writes ``grades.csv`` (one row per notebook)
  and a feedback file per notebook;
- :func:`grade_notebook` grades one notebook in this process;
- :func:`calls_any`, for hidden tests: does a student's function call one
  of the package's functions (the assignment asks for the student's own)?

Hidden tests hold reference values computed when the course was built, and
their feedback says what is wrong without printing the reference. A hidden
test whose failure message starts with :data:`ZERO_MARK` takes the whole
question's points when it fails.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path

from . import _interrupt
from ._checks import jobs as check_jobs
from ._checks import positive_float
from ._files import atomic_write, check_writable

#: A submission's cells share this many seconds by default.
TIMEOUT = 120.0
#: Seconds the hidden tests of a submission get after its cells have run.
TEST_SECONDS = 60.0
#: Where ``make course`` writes the autograder.
DEFAULT_AUTOGRADER = Path("_build") / "course" / "autograder"
_EXPORT_MARK = "GradingResults(Checker.get_results())"  # the cell Otter appends to run every test and save the results
#: Seconds beyond the cells' and the tests' time after which a grading process is killed.
KILL_GRACE = 60.0
#: A hidden test whose failure message starts with this takes the whole question's points (a package call, say).
ZERO_MARK = "Zero for this question:"
_RUNNING: set = set()  # the grading processes now running (killed if the grading is interrupted)


def calls_any(targets, func, *args, **kwargs) -> bool:
    """Whether calling ``func(*args, **kwargs)`` runs the code of any function in ``targets``.

    Every Python call made while ``func`` runs is watched (``sys.setprofile``),
    so an alias, an ``import`` inside the function or a call through another
    helper are all seen. An exception raised by ``func`` is swallowed: the
    answer is then whether a target had been called before it.
    """
    codes = {getattr(t, "__code__", None) for t in targets} - {None}
    if not codes:
        raise ValueError("targets: expected Python functions")
    seen = []

    def watch(frame, event, arg):
        if event == "call" and frame.f_code in codes:
            seen.append(frame.f_code.co_name)

    old = sys.getprofile()
    sys.setprofile(watch)
    try:
        func(*args, **kwargs)
    except Exception:  # a student's function may fail on a case: the question here is only what it called
        pass
    finally:
        sys.setprofile(old)
    return bool(seen)


def _metadata(nb_path: Path) -> dict:
    """A notebook's metadata, read once for its assignment and its student."""
    try:
        nb = json.loads(nb_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"not a readable notebook ({type(exc).__name__})") from None
    meta = nb.get("metadata") if isinstance(nb, dict) else None
    return meta if isinstance(meta, dict) else {}


def _assignment_of(meta: dict) -> str:
    name = meta.get("otter", {}).get("assignment_name") if isinstance(meta.get("otter"), dict) else None
    if not isinstance(name, str) or not name:
        raise ValueError("no assignment name in the notebook's metadata (metadata.otter.assignment_name)")
    return name


def _student_of(nb_path: Path, meta: dict, assignment: str, folder: Path | None = None) -> str:
    own = meta.get("quadgait")
    student = own.get("student") if isinstance(own, dict) else None
    if isinstance(student, str) and student.strip():
        return student.strip()
    if folder is not None and nb_path.parent != folder:  # a folder per student: submissions/alice/a03-stride.ipynb
        return nb_path.parent.name
    stem = nb_path.stem
    for sep in ("-", "_", " ", "."):
        for cut in (sep + assignment, assignment + sep):
            if cut in stem:
                rest = stem.replace(cut, "", 1).strip(" -_.")
                if rest:
                    return rest
    return stem


def _rubric(autograder: Path, assignment: str) -> dict:
    path = autograder / assignment / "questions.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(f"no assignment {assignment!r} in the autograder {autograder} (run `make course`)") from None


def grade_notebook(path, autograder=DEFAULT_AUTOGRADER, *, timeout: float = TIMEOUT) -> dict:
    """Grade one notebook in this process (a kernel is started for it); returns its result as a dict.

    The result has ``assignment``, ``status`` (``"graded"``, or what went
    wrong), and ``questions``: for each question its ``points``, ``max``,
    ``manual`` flag and ``feedback`` lines. A cell still running when the
    notebook's ``timeout`` (seconds, shared by all its cells) is up is
    interrupted, and the rest of the notebook still runs; the hidden tests
    then get :data:`TEST_SECONDS` more.
    """
    import nbconvert.preprocessors  # start-up: nbconvert and Otter (the course extra) are imported only to grade
    from otter.execute import grade_notebook as otter_grade  # start-up: as above

    path, autograder = Path(path), Path(autograder)
    timeout = positive_float("timeout", timeout)
    assignment = _assignment_of(_metadata(path))
    questions = _rubric(autograder, assignment)
    deadline = time.monotonic() + timeout
    timed_out = []

    def cell_timeout(cell):
        if _EXPORT_MARK in cell.get("source", ""):
            return int(TEST_SECONDS)
        left = deadline - time.monotonic()
        if left <= 1:
            timed_out.append(True)
        return max(1, int(left))

    class LimitedExecute(nbconvert.preprocessors.ExecutePreprocessor):
        def __init__(self, **kw):
            super().__init__(**kw)
            self.timeout_func, self.interrupt_on_timeout = cell_timeout, True

    with tempfile.TemporaryDirectory(prefix="quadgait-grade-") as tmp:
        work = Path(tmp)
        notebook = work / f"{assignment}.ipynb"  # the name the notebook's own `otter.Notebook(...)` opens
        notebook.write_bytes(path.read_bytes())
        shutil.copytree(autograder / assignment / "tests", work / "tests")
        tests = sorted(str(p) for p in (work / "tests").glob("*.py"))
        original = nbconvert.preprocessors.ExecutePreprocessor
        nbconvert.preprocessors.ExecutePreprocessor = LimitedExecute  # Otter builds its own; this one has limits
        try:
            with contextlib.chdir(work):  # the kernel starts here, beside the notebook and its tests
                results = otter_grade(str(notebook), tests_glob=tests, cwd=str(work), test_dir=str(work / "tests"))
        finally:
            nbconvert.preprocessors.ExecutePreprocessor = original
    errors = [o for c in results.notebook.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    status = "graded"
    if timed_out or any(e.get("ename") == "KeyboardInterrupt" for e in errors):
        status = f"graded; cells still running after {timeout:g} s were stopped"
    elif errors:
        status = f"graded; {len(errors)} cell(s) raised an error (first: {errors[0].get('ename')})"
    return {"assignment": assignment, "status": status, "questions": _scores(results, questions)}


def _scores(results, questions: dict) -> dict:
    out = {}
    for name, q in questions.items():
        if q["manual"]:
            out[name] = {"points": None, "max": q["points"], "manual": True, "feedback": ["graded by hand"]}
            continue
        try:
            tf = results.get_result(name)
        except KeyError:
            out[name] = {"points": 0, "max": q["points"], "manual": False, "feedback": ["its tests did not run"]}
            continue
        lines = []
        for r in tf.test_case_results:
            case = r.test_case
            if r.passed:
                continue
            if case.hidden:  # its message is the author's, never the test's own output (it may hold a reference)
                lines.append(case.failure_message or "a hidden test failed")
            else:  # a public test: its message and the error's last line (the student can run it anyway)
                error = [ln.strip() for ln in (r.message or "").splitlines() if ln.strip()][-1:]
                lines.append(" ".join([case.failure_message or "a public test failed", *(f"({e})" for e in error)]))
        zero = any(text.startswith(ZERO_MARK) for text in lines)
        points = 0 if zero else tf.score
        out[name] = {"points": points, "max": tf.possible, "manual": False, "feedback": lines or ["all tests passed"]}
    return out


def _grade_in_subprocess(path: Path, autograder: Path, timeout: float) -> dict:
    """Grade in a new process (session) with a hard limit; a submission that cannot be stopped is killed."""
    with tempfile.TemporaryDirectory(prefix="quadgait-result-") as tmp:
        out = Path(tmp) / "result.json"
        cmd = [sys.executable, "-m", "quadgait.assignments", str(path), str(autograder), str(timeout), str(out)]
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
        _RUNNING.add(proc)
        try:
            _, err = proc.communicate(timeout=timeout + TEST_SECONDS + KILL_GRACE)
        except subprocess.TimeoutExpired:
            _kill(proc)
            proc.communicate()
            return {"status": f"not graded: still running after {timeout:g} s and could not be stopped"}
        finally:
            _RUNNING.discard(proc)
        if out.exists():
            return json.loads(out.read_text())
        last = (err.decode(errors="replace").strip().splitlines() or ["no output"])[-1]
        return {"status": f"not graded: the grader failed ({last[:200]})"}


def _kill(proc) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)  # its kernel is in the same session


def _row(path: Path, folder: Path, autograder: Path, timeout: float) -> tuple[dict, str]:
    file = path.relative_to(folder).as_posix()
    try:
        meta = _metadata(path)
        assignment = _assignment_of(meta)
        questions = _rubric(autograder, assignment)
    except ValueError as exc:
        return {"file": file, "student": path.stem, "assignment": "", "status": f"not graded: {exc}"}, str(exc)
    result = _grade_in_subprocess(path, autograder, timeout)
    got = result.get("questions") or {
        n: {"points": None if q["manual"] else 0, "max": q["points"], "manual": q["manual"], "feedback": []}
        for n, q in questions.items()
    }
    row = {"file": file, "student": _student_of(path, meta, assignment, folder), "assignment": assignment}
    for name, q in got.items():
        row[name] = "" if q["manual"] else q["points"]
    row["total"] = sum(q["points"] for q in got.values() if not q["manual"])
    row["max"] = sum(q["max"] for q in got.values() if not q["manual"])
    row["manual_max"] = sum(q["max"] for q in got.values() if q["manual"])
    row["status"] = result["status"]
    return row, _feedback_text(row, got, questions)


def _feedback_text(row: dict, got: dict, questions: dict) -> str:
    lines = [f"{row['file']}: {row['assignment']}, {row['student']}", f"status: {row['status']}", ""]
    for name, q in got.items():
        if q["manual"]:
            lines.append(f"{name}: graded by hand, out of {q['max']:g}")
            lines += [f"  rubric: {r}" for r in questions[name].get("rubric", [])]
        else:
            lines.append(f"{name}: {q['points']:g} / {q['max']:g}")
            lines += ["  " + text.replace("\n", "\n  ") for text in q["feedback"]]
        lines.append("")
    lines.append(f"total (automatic): {row['total']:g} / {row['max']:g}; by hand: out of {row['manual_max']:g}")
    return "\n".join(lines) + "\n"


def grade(
    submissions,
    out="grades.csv",
    *,
    autograder=DEFAULT_AUTOGRADER,
    timeout: float = TIMEOUT,
    jobs: int = 2,
    feedback=None,
    progress: bool = True,
) -> list[dict]:
    """Grade every ``*.ipynb`` in the folder ``submissions``; write the gradebook ``out`` (CSV) and feedback.

    The notebooks may also sit one folder down, a folder per student
    (``submissions/alice/a03-stride.ipynb``). The assignment is read from
    each notebook's metadata; the student from ``metadata.quadgait.student``,
    else the folder's name for a notebook in a folder, else the file name
    without the assignment's name (``alice-a03-stride.ipynb`` is ``alice``). Each
    notebook runs in its own process with ``timeout`` seconds for its cells;
    one that fails, raises or loops is graded for what ran, and the others
    are graded as usual. ``jobs`` notebooks run at once. The feedback files
    (``<notebook>.txt``, or ``<folder>-<notebook>.txt``) go to ``feedback`` (default: a
    folder ``feedback`` beside ``out``). Returns the gradebook's rows; the
    files are written atomically.
    """
    folder, autograder, out = Path(submissions), Path(autograder), Path(out)
    timeout, jobs = positive_float("timeout", timeout), check_jobs(jobs)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder of submissions")
    if not autograder.is_dir():
        raise ValueError(f"{autograder}: no autograder there (run `make course` first, or pass --autograder)")
    if out.suffix != ".csv":
        raise ValueError(f"--out {out}: the gradebook's name must end in .csv")
    paths = sorted(p for p in [*folder.glob("*.ipynb"), *folder.glob("*/*.ipynb")] if p.is_file())
    paths = [p for p in paths if ".ipynb_checkpoints" not in p.parts]
    if not paths:
        raise ValueError(f"{folder}: no .ipynb notebooks in it")
    check_writable(out)  # before the class is graded, not after
    fb_dir = Path(feedback) if feedback is not None else out.parent / "feedback"
    try:
        fb_dir.mkdir(parents=True, exist_ok=True)
        check_writable(fb_dir / "x.txt")
    except (OSError, ValueError) as exc:
        raise ValueError(f"feedback folder {fb_dir}: cannot write there ({exc})") from None
    rows = [None] * len(paths)
    bar = _bar(len(paths), progress)
    pool = ThreadPoolExecutor(jobs)
    try:
        todo = {pool.submit(_row, p, folder, autograder, timeout): i for i, p in enumerate(paths)}
        while todo:
            done, _ = wait(todo, timeout=0.2, return_when=FIRST_COMPLETED)
            _interrupt.check()  # a Ctrl-C under the command line's deferral is taken here
            for fut in done:
                i = todo.pop(fut)
                rows[i], text = fut.result()
                name = rows[i]["file"].replace("/", "-").removesuffix(".ipynb") + ".txt"
                atomic_write(fb_dir / name, lambda fh, t=text: fh.write(t.encode()))
                bar.update(1)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in list(_RUNNING):
            _kill(proc)
        raise
    finally:
        bar.close()
    pool.shutdown()
    _write_csv(out, rows)
    return rows


def _bar(total: int, enabled: bool):
    # start-up: tqdm is imported only when there is a class to grade
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="grading", unit="notebook", disable=not enabled)


def _write_csv(out: Path, rows: list[dict]) -> None:
    head = ["file", "student", "assignment"]
    questions = sorted({k for r in rows for k in r} - set(head) - {"total", "max", "manual_max", "status"})
    columns = head + sorted(questions, key=lambda q: (len(q), q)) + ["total", "max", "manual_max", "status"]

    text = io.StringIO(newline="")
    w = csv.DictWriter(text, columns, restval="")
    w.writeheader()
    w.writerows(rows)
    atomic_write(out, lambda fh: fh.write(text.getvalue().encode()))


def _main(argv) -> int:
    """``python -m quadgait.assignments NOTEBOOK AUTOGRADER TIMEOUT RESULT.json``: the worker of :func:`grade`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent's Ctrl-C ends the parent; it kills this session
    path, autograder, timeout, result = argv
    res = grade_notebook(path, autograder, timeout=float(timeout))
    Path(result).write_text(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1:]))
