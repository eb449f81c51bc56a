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
  manual_max, status``, and ``late`` after them when a deadline is given;
- **personal bodies**: with the autograder of a personal build
  (``course/build.py --personal``), each notebook is graded against the
  body of the student it is filed under, drawn again from that id
  (:func:`.personal.body_of`; the body in the notebook's metadata is only
  compared with it, and the status says when they differ); the references
  of that body are computed here, outside the sandbox, and kept per body
  in the autograder's ``bodies`` folder; the gradebook has a ``body``
  column.

The teacher's side (:mod:`.teacher` reads the teacher's files, each checked
whole, one error line, before any notebook runs):

- **regrading**: ``only`` (students) and ``assignment`` (assignments) grade
  just those notebooks into the existing gradebook: its rows of those
  students and assignments are replaced, every other row is written back
  as it was read, cell for cell;
- **deadline**: with ``deadline`` (ISO 8601, local time), a notebook
  collected after it has ``yes`` in the ``late`` column and its status
  says when it was collected. The time is the file's modification time in
  the folder of submissions, or its row in ``collected`` (a
  ``collected.csv`` of ``file, time``), never anything in the notebook;
- **hand-graded points**: ``manual`` (a ``manual.csv`` of ``student,
  assignment, question, points, comment``) fills the cells of questions
  graded by hand; ``total`` then includes them and ``manual_max`` keeps
  their maximum (so ``total`` is out of ``max + manual_max``). The file is
  the record of the hand grading: give it to every grading, a regrading
  included;
- **feedback**: the student's file has points, failed tests' messages and
  the hand grader's comment; a copy for the instructor, in a folder
  ``<feedback>-instructor`` beside it, adds each hand-graded question's
  rubric;
- **executed notebooks**: each notebook as the grader ran it, with the
  outputs its cells showed then (text and PNG images only,
  :func:`.kernel.output`), in a folder ``executed`` beside the gradebook,
  at the notebook's own relative path: the TA's packet shows them;
- **export**: :func:`export` turns a gradebook and a roster into the CSV
  that Canvas or Gradescope imports.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
import shutil
import sys
import tempfile
import threading
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from .. import _interrupt
from .._checks import jobs as check_jobs
from .._checks import positive_float
from .._files import atomic_write, check_writable
from . import personal, runner, sandbox, spec, teacher

#: Seconds each cell of a submission may run by default.
TIMEOUT = 60.0
#: Where ``make course`` writes the autograder.
DEFAULT_AUTOGRADER = Path("_build") / "course" / "autograder"
COLUMNS_HEAD = ["file", "student", "assignment"]
COLUMNS_TAIL = ["total", "max", "manual_max", "status"]
#: The column a grading with a deadline adds after the others (``yes`` or empty).
LATE = "late"
#: The column a grading against personal bodies adds (:func:`.personal.label`).
BODY = "body"
_FORMULA = teacher.FORMULA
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


@dataclass
class Plan:
    """What a grading is asked besides the folder: which notebooks, the deadline, the teacher's files."""

    only: tuple = ()  # students (casefolded) to regrade; empty: every student
    assignments: tuple = ()  # assignments to regrade; empty: every assignment
    deadline: float | None = None  # POSIX timestamp
    collected: dict | None = None  # {file: POSIX timestamp}, from collected.csv
    manual: dict = field(default_factory=dict)  # teacher.read_manual
    kept: list = field(default_factory=list)  # rows of the existing gradebook that this grading leaves as they are

    @property
    def partial(self) -> bool:
        return bool(self.only or self.assignments)

    def selects(self, student: str, assignment: str) -> bool:
        return (not self.only or _plain(student).casefold() in self.only) and (
            not self.assignments or assignment in self.assignments
        )


class _Class:
    """One grading of a folder: the notebooks, their rows as they come in, the gradebook written each time."""

    def __init__(self, folder: Path, paths: list, get_spec, out: Path, fb_dir: Path, plan: Plan | None = None,
                 bodies: Path | None = None):  # fmt: skip
        self.folder, self.paths, self.get_spec, self.out, self.fb_dir = folder, paths, get_spec, out, fb_dir
        self.cache = bodies  # where the references of personal bodies are kept
        self.plan = plan if plan is not None else Plan()
        self.fb_teacher = fb_dir.with_name(fb_dir.name + "-instructor")
        self.executed = out.parent / "executed"  # the notebooks as the grader ran them (for the TA's packet)
        self.rows: list = [None] * len(paths)
        self.lock = threading.Lock()
        self.head = {}
        for i, p in enumerate(paths):
            self.head[i] = self._identify(p)
        self._flag_duplicates()

    def selected(self) -> list:
        """The notebooks to grade (the plan's students and assignments); ``ValueError`` for a name that has none."""
        plan = self.plan
        have = {(info["student"].casefold(), info["assignment"]) for info in self.head.values()}
        for s in plan.only:
            if not any(k[0] == s for k in have):
                raise ValueError(f"--only {s}: no notebook of that student in {display(str(self.folder))}")
        for a in plan.assignments:
            if not any(k[1] == a for k in have):
                raise ValueError(f"--assignment {a}: no notebook of that assignment in {display(str(self.folder))}")
        chosen = [i for i, info in self.head.items() if plan.selects(info["student"], info["assignment"])]
        if not chosen:
            raise ValueError("--only and --assignment together select no notebook")
        return chosen

    def check_teacher_files(self, chosen: list, manual_path, collected_path) -> None:
        """The teacher's files against the class: every time the deadline needs, every hand-graded point."""
        plan = self.plan
        if plan.collected is not None:
            files = {info["file"] for info in self.head.values()}
            for name in plan.collected:
                if name not in files:
                    raise ValueError(f"--collected {collected_path}: {name} is not a notebook of the submissions")
            for i in chosen:
                if plan.deadline is not None and self.head[i]["file"] not in plan.collected:
                    raise ValueError(f"--collected {collected_path}: no time for {self.head[i]['file']}")
        keys = {(self.head[i]["student"].casefold(), self.head[i]["assignment"]) for i in chosen}
        keys |= {(_plain(r.get("student", "")).casefold(), r.get("assignment", "")) for r in plan.kept}
        teacher.check_manual(plan.manual, manual_path, self.get_spec, keys)
        for row in plan.kept:
            hand = plan.manual.get((_plain(row["student"]).casefold(), row["assignment"]))
            if hand:
                _merge_kept(row, self.get_spec(row["assignment"]), hand)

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
        info = {"file": display(rel.as_posix()), "rel": rel, "path": path, "notes": []}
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

    def _late(self, info: dict, row: dict) -> None:
        """The ``late`` cell, from the time the notebook was collected (never from what is in it)."""
        plan = self.plan
        if plan.deadline is None:
            return
        if plan.collected is not None:
            when = plan.collected[info["file"]]
        else:
            when = info["path"].stat().st_mtime
        row[LATE] = "yes" if when > plan.deadline else ""
        if row[LATE]:
            stamp = datetime.fromtimestamp(when).isoformat(timespec="minutes")
            info["notes"].append(f"late: collected {stamp}, {_span(when - plan.deadline)} after the deadline")

    def grade_one(self, i: int, opts: runner.Options) -> dict:
        info = self.head[i]
        row = {"file": info["file"], "student": info["student"], "assignment": info["assignment"]}
        questions = None
        try:
            if "error" in info:
                raise ValueError(info["error"])
            s = self.get_spec(info["assignment"])
            questions = s.questions
            if s.personal is not None:
                s = self._personal(info, row, s)
            result = runner.grade_submission(info.pop("nb"), s, opts)
        except ValueError as exc:
            result = {"status": f"not graded: {exc}"}
        except Exception as exc:  # noqa: BLE001 - one notebook's failure is reported in its row, never fatal
            result = {"status": f"not graded: the grader failed ({type(exc).__name__}: {str(exc)[:200]})"}
        got = result.get("questions") or {
            q.name: {"points": None if q.manual else 0, "max": q.points, "manual": q.manual, "feedback": []}
            for q in questions or ()
        }
        hand = self.plan.manual.get((info["student"].casefold(), info["assignment"]), {})
        for name, q in got.items():
            if q["manual"]:  # empty until graded by hand
                row[name] = _number(hand[name][0]) if name in hand else ""
            else:
                row[name] = _number(q["points"])
        automatic = sum(q["points"] for q in got.values() if not q["manual"])
        row["total"] = _number(automatic + sum(hand[n][0] for n, q in got.items() if q["manual"] and n in hand))
        row["max"] = _number(sum(q["max"] for q in got.values() if not q["manual"]))
        row["manual_max"] = _number(sum(q["max"] for q in got.values() if q["manual"]))
        self._late(info, row)
        row["status"] = one_line("; ".join([result["status"], *info["notes"]]))
        self._feedback(info, row, got, questions, hand)
        if "executed" in result:
            path = self.executed / info["rel"]
            path.parent.mkdir(parents=True, exist_ok=True)
            data = json.dumps(result["executed"], indent=1).encode("utf-8", "surrogateescape")
            atomic_write(path, lambda fh: fh.write(data))
        with self.lock:
            self.rows[i] = row
            self.write()
        return row

    def _personal(self, info: dict, row: dict, s: spec.Spec) -> spec.Spec:
        """``s`` with the references of the body of the student ``info`` is filed under (from the id, never
        from the notebook); the row gets its ``body``, the status a note if the notebook says another body."""
        body = personal.body_of(info["student"])
        row[BODY] = personal.label(body)
        meta = info.get("nb", {}).get("metadata", {})
        own = meta.get("quadgait", {}) if isinstance(meta, dict) else {}
        said = own.get("body") if isinstance(own, dict) else None
        if said is None:
            info["notes"].append("its metadata has no body; graded against the body of its student")
        elif not isinstance(said, dict) or not personal.same(said, body):
            info["notes"].append(f"its metadata gives another body than {info['student']}'s; graded against "
                                 f"{info['student']}'s")  # fmt: skip
        return dataclasses.replace(s, values=personal.references(s.personal, body, self.cache))

    def _feedback(self, info: dict, row: dict, got: dict, questions, hand: dict) -> None:
        """The student's feedback file, and the instructor's copy (the same, with the rubrics)."""
        rubric = {q.name: q.rubric for q in questions or ()}
        lines = [f"{row['file']}: {row['assignment']}, {row['student']}", f"status: {row['status']}", ""]
        extra = {}  # line index -> the rubric lines the instructor's copy has there
        for name, q in got.items():
            if q["manual"] and name in hand:
                lines.append(f"{name}: {hand[name][0]:g} / {q['max']:g} (graded by hand)")
                lines += ["  " + one_line(hand[name][1])] if hand[name][1] else []
            elif q["manual"]:
                lines.append(f"{name}: graded by hand, out of {q['max']:g}")
            else:
                lines.append(f"{name}: {q['points']:g} / {q['max']:g}")
                lines += ["  " + one_line(text) for text in q["feedback"]]
            if q["manual"]:
                extra[len(lines)] = [f"  rubric: {r}" for r in rubric.get(name, ())]
            lines.append("")
        hand_total = sum(hand[n][0] for n, q in got.items() if q["manual"] and n in hand)
        by_hand = ""
        if row["manual_max"] and hand:
            by_hand = f"; by hand: {hand_total:g} / {row['manual_max']:g}"
        elif row["manual_max"]:
            by_hand = f"; by hand: out of {row['manual_max']:g}, not graded yet"
        lines.append(f"total: {row['total']:g} (automatic: {row['total'] - hand_total:g} / {row['max']:g}{by_hand})")
        full = []
        for k, line in enumerate(lines):
            full += extra.get(k, [])
            full.append(line)
        for folder, text in ((self.fb_dir, lines), (self.fb_teacher, full)):
            path = folder / info["rel"].with_suffix(".txt")
            path.parent.mkdir(parents=True, exist_ok=True)
            data = ("\n".join(text) + "\n").encode("utf-8", "surrogateescape")
            atomic_write(path, lambda fh, data=data: fh.write(data))

    def write(self) -> None:
        new = [r for r in self.rows if r is not None]
        rows = new + self.plan.kept
        late = [LATE] if self.plan.deadline is not None or any(LATE in r for r in rows) else []
        late += [BODY] if any(BODY in r for r in rows) else []
        fixed = set(COLUMNS_HEAD) | set(COLUMNS_TAIL) | {LATE, BODY}
        names = sorted({k for r in rows for k in r} - fixed, key=_question_order)
        text = io.StringIO(newline="")
        w = csv.DictWriter(text, COLUMNS_HEAD + names + COLUMNS_TAIL + late, restval="")
        w.writeheader()
        out = [{k: safe_cell(v) for k, v in r.items()} for r in new] + self.plan.kept  # kept: as they were read
        if self.plan.partial:
            out.sort(key=lambda r: r["file"])
        w.writerows(out)
        atomic_write(self.out, lambda fh: fh.write(text.getvalue().encode("utf-8", "surrogateescape")))


def _merge_kept(row: dict, s: spec.Spec, hand: dict) -> None:
    """Hand-graded points into a row of the existing gradebook (its automatic points as they are)."""
    total = 0.0
    for q in s.questions:
        if q.manual and q.name in hand:
            row[q.name] = str(_number(hand[q.name][0]))
        cell = row.get(q.name, "")
        try:
            total += float(cell) if cell else 0.0
        except ValueError:  # a cell the teacher wrote by hand that is not a number: counted as nothing
            continue
    row["total"] = str(_number(total))


_plain = teacher.plain


def _span(seconds: float) -> str:
    minutes = math.ceil(seconds / 60)
    days, rest = divmod(minutes, 24 * 60)
    hours, minutes = divmod(rest, 60)
    parts = [f"{days} d"] * bool(days) + [f"{hours} h"] * bool(hours) + [f"{minutes} min"] * bool(minutes)
    return " ".join(parts) or "0 min"


def read_gradebook(path) -> tuple:
    """The header and rows (dicts of text) of a gradebook this module wrote; ``ValueError`` if it is not one."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8", "surrogateescape")
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except OSError as exc:
        raise ValueError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except csv.Error as exc:
        raise ValueError(f"{path}: not a gradebook ({exc})") from None
    head = rows[0] if rows else []
    if head[:3] != COLUMNS_HEAD or not set(COLUMNS_TAIL) <= set(head):
        raise ValueError(f"{path}: not a gradebook (its columns are not {', '.join(COLUMNS_HEAD)}, ..., status)")
    if any(len(r) != len(head) for r in rows[1:]):
        raise ValueError(f"{path}: not a gradebook (a row has more or fewer cells than the header)")
    return head, [dict(zip(head, r, strict=True)) for r in rows[1:]]


def _question_order(name: str):
    return (len(name), name)


def _number(x):
    return int(x) if isinstance(x, float) and x.is_integer() else x


def _names(value) -> tuple:
    return () if value is None else (value,) if isinstance(value, str) else tuple(value)


def _plan(out: Path, only, assignment, deadline, collected, manual) -> Plan:
    """The plan of a grading, every file of the teacher's read and checked in its form (before anything runs)."""
    plan = Plan(
        only=tuple(dict.fromkeys(s.strip().casefold() for s in _names(only))),
        assignments=tuple(dict.fromkeys(a.strip() for a in _names(assignment))),
    )
    if deadline is not None:
        plan.deadline = teacher.deadline(deadline)
    if collected is not None:
        if plan.deadline is None:
            raise ValueError("--collected gives the times a deadline is compared with: give --deadline too")
        plan.collected = teacher.read_collected(collected)
    if manual is not None:
        plan.manual = teacher.read_manual(manual)
    if plan.partial and out.is_file():
        _head, rows = read_gradebook(out)
        plan.kept = [r for r in rows if not plan.selects(r["student"], r["assignment"])]
    return plan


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
    only=None,
    assignment=None,
    deadline=None,
    collected=None,
    manual=None,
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
    ``.ipynb``; the instructor's copies to ``<feedback>-instructor``.
    ``only`` (a student or a list of them) and ``assignment`` (one or a
    list) grade just those notebooks into the existing gradebook;
    ``deadline`` (ISO 8601 text), ``collected`` (``collected.csv``) and
    ``manual`` (``manual.csv``) are described in the module's docstring.
    Returns the rows graded now.
    """
    folder, autograder, out = Path(submissions), Path(autograder), Path(out)
    timeout, jobs = positive_float("timeout", timeout), check_jobs(jobs)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder of submissions")
    if out.suffix != ".csv":
        raise ValueError(f"--out {out}: the gradebook's name must end in .csv")
    plan = _plan(out, only, assignment, deadline, collected, manual)
    if not autograder.is_dir():
        raise ValueError(f"{autograder}: no autograder there (run `make course` first, or pass --autograder)")
    paths = _notebooks(folder)
    if not paths:
        raise ValueError(f"{folder}: no .ipynb notebooks in it")
    check_writable(out)  # before the class is graded, not after
    fb_dir = Path(feedback) if feedback is not None else out.parent / "feedback"
    klass = _Class(folder, paths, _autograders(autograder), out, fb_dir, plan, bodies=autograder / "bodies")
    chosen = klass.selected()
    klass.check_teacher_files(chosen, manual, collected)
    for where in (fb_dir, klass.fb_teacher, klass.executed):
        try:
            where.mkdir(parents=True, exist_ok=True)
            check_writable(where / "x.txt")
        except (OSError, ValueError) as exc:
            raise ValueError(f"feedback folder {where}: cannot write there ({exc})") from None
    return _run(klass, chosen, _launcher(no_sandbox), timeout, jobs, progress)


def _run(klass: _Class, chosen: list, launcher, timeout: float, jobs: int, progress: bool) -> list[dict]:
    """Grade the notebooks ``chosen`` of ``klass``, ``jobs`` at once; the gradebook is written as each comes in."""
    bar = _bar(len(chosen), progress)
    warm = sandbox.warm_caches(launcher, log=bar.write if progress else None, bodies=klass.bodies())
    root = Path(tempfile.mkdtemp(prefix="quadgait-grade-"))
    opts = runner.Options(launcher=launcher, warm=warm, root=root, timeout=timeout)
    pool = ThreadPoolExecutor(jobs)
    try:
        todo = {pool.submit(klass.grade_one, i, opts) for i in chosen}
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


#: The formats of the gradebooks that export writes for a learning system.
FORMATS = ("canvas", "gradescope")


def export(gradebook, roster, format: str, warn=None) -> str:  # noqa: A002 - the name the command line uses
    """The gradebook ``gradebook`` (a path, or rows) as the CSV text ``format`` imports, for the students of ``roster``.

    ``roster`` is a ``roster.csv`` (or its rows, :func:`.teacher.read_roster`):
    one row per student, ``student`` as the gradebook files them (without
    regard to case), with their ``name``, ``email`` and the learning
    system's ``lms_id``. The export has one row per student of the roster,
    in its order, and one column per assignment of the gradebook: the
    assignment's ``total`` (hand-graded points included), out of ``max +
    manual_max``.

    - ``canvas``: the layout of Canvas's gradebook import. Its guide
      (Instructure, "How do I import grades in the Gradebook?",
      https://community.canvaslms.com/t5/Instructor-Guide/How-do-I-import-grades-in-the-Gradebook/ta-p/807)
      is summed up by Ohio State's "Import a CSV File into Carmen Grades"
      (https://teaching.resources.osu.edu/toolsets/carmencanvas/guides/calculating-final-grades/import-csv-file-carmen-grades:
      a student's name, ID or SIS User ID, then SIS Login ID, Section and
      one column per assignment) and by a test of it reported in
      PrairieLearn's issue 4547 (Student, SIS Login ID and Section must be
      there, Section may be blank; an assignment column is matched by its
      name). Columns ``Student, ID, SIS User ID, SIS Login ID, Section``,
      then one per assignment, and a second row ``Points Possible`` with
      each assignment's maximum, as Canvas's own export has it.
      ``Student`` is the roster's name, ``ID`` its ``lms_id`` (Canvas's
      user id), ``SIS Login ID`` its email; ``SIS User ID`` and
      ``Section`` are left empty;
    - ``gradescope``: the columns of a Gradescope roster, as its guide gives
      them (Gradescope, "Adding Students and Staff",
      https://guides.gradescope.com/hc/en-us/articles/21926598776333-Adding-Students-and-Staff:
      a header, the full name and a unique email for each student, an
      optional student id): ``Name, Email, SID`` (the roster's ``lms_id``),
      then one column of points per assignment. The guide describes the
      roster's columns, not a layout of scores: the email, unique per
      student, is what to match the scores on when they are brought in.

    Never silent: ``warn`` (default: standard error) gets one line for each
    student graded but not in the roster (left out), each student of the
    roster with an assignment not graded (an empty cell: an import leaves
    it as it was), each row not graded (an empty cell) and each student with
    two rows for one assignment (the higher total is exported).
    """
    if format not in FORMATS:
        raise ValueError(f"--format {format!r}: expected one of {', '.join(FORMATS)}")
    warn = warn if warn is not None else _warn
    rows = read_gradebook(gradebook)[1] if isinstance(gradebook, (str, Path)) else list(gradebook)
    people = teacher.read_roster(roster) if isinstance(roster, (str, Path)) else list(roster)
    scores, possible = _scores(rows, warn)
    assignments = sorted(possible)
    listed = {p["student"].casefold() for p in people}
    for student in sorted({s for s, _ in scores} - listed):
        warn(f"export: {student} has grades but is not in the roster; left out")
    text = io.StringIO(newline="")
    w = csv.writer(text)
    if format == "canvas":
        w.writerow(["Student", "ID", "SIS User ID", "SIS Login ID", "Section", *assignments])
        w.writerow(["Points Possible", "", "", "", "", *(_number(possible[a]) for a in assignments)])
    else:
        w.writerow(["Name", "Email", "SID", *assignments])
    for p in people:
        key = p["student"].casefold()
        missing = [a for a in assignments if (key, a) not in scores]
        if missing:
            warn(f"export: {p['student']} (roster) has no grade for {', '.join(missing)}; left empty")
        cells = [_number(scores[(key, a)]) if (key, a) in scores else "" for a in assignments]
        ids = (
            [p["name"], p["lms_id"], "", p["email"], ""] if format == "canvas" else [p["name"], p["email"], p["lms_id"]]
        )
        w.writerow([safe_cell(c) for c in (*ids, *cells)])
    return text.getvalue()


def _scores(rows: list, warn) -> tuple:
    """``{(student, assignment): total}`` and ``{assignment: points possible}`` of a gradebook's rows."""
    scores, possible, seen = {}, {}, set()
    for r in rows:
        student, assignment = _plain(str(r.get("student", ""))).casefold(), str(r.get("assignment", ""))
        if not assignment:
            warn(f"export: {r.get('file', '')} has no assignment (not graded); left out")
            continue
        try:
            total = float(r["total"])
            possible[assignment] = max(possible.get(assignment, 0.0), float(r["max"]) + float(r["manual_max"]))
        except (KeyError, ValueError):
            total = None
        if total is None or str(r.get("status", "")).startswith("not graded"):
            warn(f"export: {student}, {assignment} was not graded; left empty")
            continue
        if (student, assignment) in seen:
            warn(f"export: {student} has two notebooks for {assignment}; the higher total is exported")
        seen.add((student, assignment))
        scores[(student, assignment)] = max(total, scores.get((student, assignment), total))
    return scores, possible


def _warn(line: str) -> None:
    print(line, file=sys.stderr)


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
