"""Grading a class: a folder of notebooks in, ``grades.csv`` and a feedback file per notebook out.

:func:`grade` finds every notebook of a folder (and of its sub-folders, a
folder per student), reads each one's assignment from its metadata, grades
``jobs`` of them at once (:func:`~quadgait.course.runner.grade_submission`,
each in its own sandbox), and writes the gradebook again, atomically, each
time a grade comes in: an interrupted grading keeps every grade it
finished. Rules of the gradebook:

- **one student, one row**: the student is the folder a notebook is in, or
  else its file name without the assignment's name. A name in the
  notebook's metadata never files a row under someone else: when it
  differs, the ``status`` column says so. Two notebooks of one student for
  one assignment are both graded and both flagged as duplicates;
- every file name (spaces, Unicode, bytes that are not UTF-8) is graded or
  reported in its row, never fatal; names are written with such bytes as
  ``\\xNN`` escapes;
- a cell that starts like a spreadsheet formula (``=``, ``+``, ``-``,
  ``@``) is written with a leading ``'``;
- the columns are ``file, student, assignment, q1..qN, total, max,
  manual_max, status``.
"""

from __future__ import annotations

import csv
import io
import re
import shutil
import tempfile
import threading
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path

from .. import _interrupt
from .._checks import jobs as check_jobs
from .._checks import positive_float
from .._files import atomic_write, check_writable
from . import runner, sandbox, spec

#: Seconds each cell of a submission may run by default.
TIMEOUT = 60.0
#: Where ``make course`` writes the autograder.
DEFAULT_AUTOGRADER = Path("_build") / "course" / "autograder"
COLUMNS_HEAD = ["file", "student", "assignment"]
COLUMNS_TAIL = ["total", "max", "manual_max", "status"]
_FORMULA = ("=", "+", "-", "@", "\t", "\r")
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def display(text: str) -> str:
    """``text`` (a file name, perhaps with undecodable bytes) as printable UTF-8: such bytes become ``\\xNN``."""
    raw = text.encode("utf-8", "surrogateescape")
    clean = raw.decode("utf-8", "backslashreplace")
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", clean)


def one_line(text: str) -> str:
    """A line of status or feedback as the student's code may have shaped it: printable, on one line."""
    return _CONTROL.sub(" ", str(text))[:2000]


def safe_cell(value):
    """A CSV cell that a spreadsheet will not run as a formula."""
    if isinstance(value, str) and value.startswith(_FORMULA):
        return "'" + value
    return value


def assignment_of(nb: dict) -> str:
    meta = nb.get("metadata") if isinstance(nb.get("metadata"), dict) else {}
    otter = meta.get("otter") if isinstance(meta.get("otter"), dict) else {}
    name = otter.get("assignment_name")
    if not isinstance(name, str) or not re.fullmatch(r"[\w.-]{1,80}", name):
        raise ValueError("no assignment name in the notebook's metadata (metadata.otter.assignment_name)")
    return name


def signed_name(nb: dict) -> str | None:
    meta = nb.get("metadata") if isinstance(nb.get("metadata"), dict) else {}
    own = meta.get("quadgait") if isinstance(meta.get("quadgait"), dict) else {}
    name = own.get("student")
    return name.strip()[:80] if isinstance(name, str) and name.strip() else None


def student_of(rel: Path, assignment: str) -> str:
    """The student a notebook is filed under: its folder, or its file name without the assignment's name."""
    if len(rel.parts) > 1:
        return display(rel.parts[0])
    stem = rel.stem
    for sep in ("-", "_", " ", "."):
        for cut in (sep + assignment, assignment + sep):
            if assignment and cut in stem:
                rest = stem.replace(cut, "", 1).strip(" -_.")
                if rest:
                    return display(rest)
    return display(stem)


def _notebooks(folder: Path) -> list[Path]:
    paths = [*folder.glob("*.ipynb"), *folder.glob("*/*.ipynb")]
    return sorted(p for p in paths if p.is_file() and ".ipynb_checkpoints" not in p.parts)


def _autograders(autograder: Path) -> dict:
    cache: dict = {}
    lock = threading.Lock()

    def get(name: str) -> spec.Spec:
        with lock:
            if name not in cache:
                path = autograder / name / spec.FILE
                if not path.is_file():
                    cache[name] = ValueError(f"no assignment {name!r} in the autograder {autograder} (make course)")
                else:
                    try:
                        cache[name] = spec.load(path)
                    except ValueError as exc:
                        cache[name] = exc
            found = cache[name]
        if isinstance(found, Exception):
            raise found
        return found

    return get


def _launcher(no_sandbox: bool) -> sandbox.Launcher:
    if no_sandbox:
        return sandbox.Launcher(isolated=False)
    why = sandbox.unavailable()
    if why is not None:
        raise ValueError(
            f"no sandbox for the students' code here: {why}; pass --no-sandbox to grade without one "
            "(the teacher's guide says what is then unprotected)"
        )
    return sandbox.Launcher(isolated=True)


class _Class:
    """One grading of a folder: the notebooks, their rows as they come in, the gradebook written each time."""

    def __init__(self, folder: Path, paths: list, get_spec, out: Path, fb_dir: Path):
        self.folder, self.paths, self.get_spec, self.out, self.fb_dir = folder, paths, get_spec, out, fb_dir
        self.rows: list = [None] * len(paths)
        self.lock = threading.Lock()
        self.head = {}
        for i, p in enumerate(paths):
            self.head[i] = self._identify(p)
        self._flag_duplicates()

    def bodies(self) -> list:
        """The bodies whose atlas the class's assignments hand out (for the sandbox's cache)."""
        out = set()
        for name in {info["assignment"] for info in self.head.values() if info["assignment"]}:
            try:
                out |= set(self.get_spec(name).atlases)
            except ValueError:  # an assignment that is not there: its notebooks say so in their rows
                continue
        return [dict(b) for b in sorted(out)]

    def _identify(self, path: Path) -> dict:
        rel = path.relative_to(self.folder)
        info = {"file": display(rel.as_posix()), "rel": rel, "notes": []}
        try:
            nb = runner.load_notebook(path)
            info["assignment"] = assignment_of(nb)
            info["nb"] = nb
        except ValueError as exc:
            info["assignment"], info["error"] = "", str(exc)
            info["student"] = student_of(rel, "")
            return info
        info["student"] = student_of(rel, info["assignment"])
        signed = signed_name(nb)
        if signed is not None and signed.casefold() != info["student"].casefold():
            info["notes"].append(f"signed {display(signed)!r} in its metadata; filed under {info['student']!r}")
        return info

    def _flag_duplicates(self) -> None:
        groups: dict = {}
        for i, info in self.head.items():
            if info["assignment"]:
                groups.setdefault((info["student"].casefold(), info["assignment"]), []).append(i)
        for idx in groups.values():
            if len(idx) > 1:
                for i in idx:
                    others = ", ".join(self.head[j]["file"] for j in idx if j != i)
                    self.head[i]["notes"].append(f"duplicate: {self.head[i]['student']} also handed in {others}")

    def grade_one(self, i: int, opts: runner.Options) -> dict:
        info = self.head[i]
        row = {"file": info["file"], "student": info["student"], "assignment": info["assignment"]}
        questions = None
        try:
            if "error" in info:
                raise ValueError(info["error"])
            s = self.get_spec(info["assignment"])
            questions = s.questions
            result = runner.grade_submission(info.pop("nb"), s, opts)
        except ValueError as exc:
            result = {"status": f"not graded: {exc}"}
        except Exception as exc:  # noqa: BLE001 - one notebook's failure is reported in its row, never fatal
            result = {"status": f"not graded: the grader failed ({type(exc).__name__}: {str(exc)[:200]})"}
        got = result.get("questions") or {
            q.name: {"points": None if q.manual else 0, "max": q.points, "manual": q.manual, "feedback": []}
            for q in questions or ()
        }
        for name, q in got.items():
            row[name] = "" if q["manual"] else _number(q["points"])
        row["total"] = _number(sum(q["points"] for q in got.values() if not q["manual"]))
        row["max"] = _number(sum(q["max"] for q in got.values() if not q["manual"]))
        row["manual_max"] = _number(sum(q["max"] for q in got.values() if q["manual"]))
        row["status"] = one_line("; ".join([result["status"], *info["notes"]]))
        self._feedback(info, row, got, questions)
        with self.lock:
            self.rows[i] = row
            self.write()
        return row

    def _feedback(self, info: dict, row: dict, got: dict, questions) -> None:
        rubric = {q.name: q.rubric for q in questions or ()}
        lines = [f"{row['file']}: {row['assignment']}, {row['student']}", f"status: {row['status']}", ""]
        for name, q in got.items():
            if q["manual"]:
                lines.append(f"{name}: graded by hand, out of {q['max']:g}")
                lines += [f"  rubric: {r}" for r in rubric.get(name, ())]
            else:
                lines.append(f"{name}: {q['points']:g} / {q['max']:g}")
                lines += ["  " + one_line(text) for text in q["feedback"]]
            lines.append("")
        lines.append(f"total (automatic): {row['total']:g} / {row['max']:g}; by hand: out of {row['manual_max']:g}")
        path = self.fb_dir / info["rel"].with_suffix(".txt")
        path.parent.mkdir(parents=True, exist_ok=True)
        text = "\n".join(lines) + "\n"
        atomic_write(path, lambda fh: fh.write(text.encode("utf-8", "surrogateescape")))

    def write(self) -> None:
        rows = [r for r in self.rows if r is not None]
        names = sorted({k for r in rows for k in r} - set(COLUMNS_HEAD) - set(COLUMNS_TAIL), key=_question_order)
        text = io.StringIO(newline="")
        w = csv.DictWriter(text, COLUMNS_HEAD + names + COLUMNS_TAIL, restval="")
        w.writeheader()
        w.writerows({k: safe_cell(v) for k, v in r.items()} for r in rows)
        atomic_write(self.out, lambda fh: fh.write(text.getvalue().encode()))


def _question_order(name: str):
    return (len(name), name)


def _number(x):
    return int(x) if isinstance(x, float) and x.is_integer() else x


def grade(
    submissions,
    out="grades.csv",
    *,
    autograder=DEFAULT_AUTOGRADER,
    timeout: float = TIMEOUT,
    jobs: int = 2,
    feedback=None,
    progress: bool = True,
    no_sandbox: bool = False,
) -> list[dict]:
    """Grade every notebook in the folder ``submissions``; write the gradebook ``out`` (CSV) and the feedback.

    The notebooks may sit one folder down, a folder per student
    (``submissions/alice/a03-stride.ipynb``), or carry the student's name in
    their file name (``alice-a03-stride.ipynb``). Each cell has ``timeout``
    seconds. ``jobs`` notebooks are graded at once, each in its own sandbox
    (``no_sandbox=True`` runs them as plain processes; the teacher's guide
    says what that leaves unprotected). The feedback files go to
    ``feedback`` (default: a folder ``feedback`` beside ``out``), one per
    notebook, at the notebook's own relative path with ``.txt`` for
    ``.ipynb``. Returns the gradebook's rows.
    """
    folder, autograder, out = Path(submissions), Path(autograder), Path(out)
    timeout, jobs = positive_float("timeout", timeout), check_jobs(jobs)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder of submissions")
    if not autograder.is_dir():
        raise ValueError(f"{autograder}: no autograder there (run `make course` first, or pass --autograder)")
    if out.suffix != ".csv":
        raise ValueError(f"--out {out}: the gradebook's name must end in .csv")
    paths = _notebooks(folder)
    if not paths:
        raise ValueError(f"{folder}: no .ipynb notebooks in it")
    check_writable(out)  # before the class is graded, not after
    fb_dir = Path(feedback) if feedback is not None else out.parent / "feedback"
    try:
        fb_dir.mkdir(parents=True, exist_ok=True)
        check_writable(fb_dir / "x.txt")
    except (OSError, ValueError) as exc:
        raise ValueError(f"feedback folder {fb_dir}: cannot write there ({exc})") from None
    launcher = _launcher(no_sandbox)
    klass = _Class(folder, paths, _autograders(autograder), out, fb_dir)
    bar = _bar(len(paths), progress)
    warm = sandbox.warm_caches(launcher, log=bar.write if progress else None, bodies=klass.bodies())
    root = Path(tempfile.mkdtemp(prefix="quadgait-grade-"))
    opts = runner.Options(launcher=launcher, warm=warm, root=root, timeout=timeout)
    pool = ThreadPoolExecutor(jobs)
    try:
        todo = {pool.submit(klass.grade_one, i, opts) for i in range(len(paths))}
        while todo:
            done, todo = wait(todo, timeout=0.2, return_when=FIRST_COMPLETED)
            _interrupt.check()  # a Ctrl-C under the command line's deferral is taken here
            for fut in done:
                fut.result()
                bar.update(1)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        runner.kill_all()
        raise
    finally:
        bar.close()
        pool.shutdown()
        shutil.rmtree(root, ignore_errors=True)
    klass.write()
    return [r for r in klass.rows if r is not None]


def grade_notebook(path, autograder=DEFAULT_AUTOGRADER, *, timeout: float = TIMEOUT, no_sandbox: bool = False):
    """Grade one notebook; returns its result (``assignment``, ``status``, ``questions``: points, feedback)."""
    path, autograder = Path(path), Path(autograder)
    timeout = positive_float("timeout", timeout)
    nb = runner.load_notebook(path)
    s = _autograders(autograder)(assignment_of(nb))
    launcher = _launcher(no_sandbox)
    warm = sandbox.warm_caches(launcher, bodies=[dict(b) for b in s.atlases])
    root = Path(tempfile.mkdtemp(prefix="quadgait-grade-"))
    try:
        return runner.grade_submission(nb, s, runner.Options(launcher=launcher, warm=warm, root=root, timeout=timeout))
    finally:
        shutil.rmtree(root, ignore_errors=True)


def _bar(total: int, enabled: bool):
    # start-up: tqdm is imported only when there is a class to grade
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="grading", unit="notebook", disable=not enabled)
