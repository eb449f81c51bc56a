"""The teacher's files for a grading: a deadline, ``collected.csv``, ``manual.csv`` and ``roster.csv``.

Each reader checks the whole file before any notebook is graded and raises
``ValueError`` in one line that names the file, the row (counted as a
spreadsheet counts them, the header being row 1) and what is wrong.

- a deadline is ISO 8601 (``2027-01-15T23:59``); without a UTC offset it is
  in the machine's local time (:func:`deadline`);
- ``collected.csv`` has columns ``file, time``: a notebook's path relative
  to the folder of submissions, as the gradebook's ``file`` column writes
  it, and the ISO 8601 time it was collected (:func:`read_collected`);
- ``manual.csv`` has columns ``student, assignment, question, points,
  comment``: the points of a question graded by hand (:func:`read_manual`;
  :func:`check_manual` then checks them against the autograder);
- ``roster.csv`` has columns ``student, name, email, lms_id``
  (:func:`read_roster`).

A column more is allowed (a spreadsheet's own notes); a column less is not.
"""

from __future__ import annotations

import csv
import io
import math
from datetime import datetime
from pathlib import Path

COLLECTED = ("file", "time")
MANUAL = ("student", "assignment", "question", "points", "comment")
ROSTER = ("student", "name", "email", "lms_id")
#: What a cell starts with that a spreadsheet would run as a formula (the gradebook writes a ``'`` before it).
FORMULA = ("=", "+", "-", "@", "\t", "\r")
#: Rows a teacher's file may have (a class is a few hundred students; this keeps a wrong file from filling memory).
MAX_ROWS = 100_000


def plain(cell: str) -> str:
    """A cell as it was before a leading ``'`` was put before a formula's first character (a name such as
    ``-bob`` is written ``'-bob``, and read back as ``-bob``)."""
    return cell[1:] if cell.startswith("'") and cell[1:].startswith(FORMULA) else cell


def deadline(text: str) -> float:
    """The deadline ``text`` (ISO 8601; local time unless it has an offset) as a POSIX timestamp."""
    try:
        when = datetime.fromisoformat(str(text).strip())
    except ValueError:
        raise ValueError(f"--deadline {text!r}: not an ISO 8601 time such as 2027-01-15T23:59") from None
    return when.timestamp()  # a naive time is the machine's local time


def _rows(path, columns: tuple, flag: str) -> list:
    """The rows of the CSV file ``path`` as dicts with (at least) ``columns``, each with its row number."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise ValueError(f"{flag} {path}: no such file") from None
    except OSError as exc:
        raise ValueError(f"{flag} {path}: cannot be read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{flag} {path}: not UTF-8 text (save it as CSV UTF-8)") from None
    try:
        reader = csv.reader(io.StringIO(text, newline=""))  # a quoted cell may hold a line break
        head = [h.strip() for h in next(reader, [])]
        rows = []
        for number, cells in enumerate(reader, start=2):
            if not any(c.strip() for c in cells):
                continue
            if len(rows) >= MAX_ROWS:
                raise ValueError(f"{flag} {path}: more than {MAX_ROWS} rows")
            rows.append((number, dict(zip(head, (c.strip() for c in cells), strict=False)), len(cells)))
    except csv.Error as exc:
        raise ValueError(f"{flag} {path}: not a readable CSV file ({exc})") from None
    missing = [c for c in columns if c not in head]
    if missing:
        raise ValueError(f"{flag} {path}: no column {', '.join(missing)} (its columns must be {', '.join(columns)})")
    out = []
    for number, row, width in rows:
        if width > len(head):
            raise ValueError(f"{flag} {path}, row {number}: more cells than the header has columns")
        out.append((number, {c: row.get(c, "") for c in head}))
    return out


def _time(text: str, where: str) -> float:
    try:
        return datetime.fromisoformat(text).timestamp()
    except ValueError:
        raise ValueError(f"{where}: the time {text!r} is not ISO 8601 (such as 2027-01-15T23:59)") from None


def read_collected(path) -> dict:
    """``collected.csv``: ``{file: POSIX timestamp}``; a row without a file, a bad time or a file twice is refused."""
    out = {}
    for number, row in _rows(path, COLLECTED, "--collected"):
        where = f"--collected {path}, row {number}"
        if not row["file"]:
            raise ValueError(f"{where}: no file")
        if row["file"] in out:
            raise ValueError(f"{where}: {row['file']} is listed twice")
        out[row["file"]] = _time(row["time"], where)
    return out


def read_manual(path) -> dict:
    """``manual.csv``: ``{(student, assignment): {question: (points, comment)}}``, its form checked.

    The student is compared as the gradebook files students, without regard to case.
    """
    out: dict = {}
    for number, row in _rows(path, MANUAL, "--manual"):
        where = f"--manual {path}, row {number}"
        for col in ("student", "assignment", "question"):
            if not row[col]:
                raise ValueError(f"{where}: no {col}")
        try:
            points = float(row["points"])
        except ValueError:
            raise ValueError(f"{where}: the points {row['points']!r} are not a number") from None
        if not math.isfinite(points) or points < 0:
            raise ValueError(f"{where}: the points {row['points']!r} must be a number at least 0")
        key = (plain(row["student"]).casefold(), row["assignment"])
        if row["question"] in out.get(key, {}):
            raise ValueError(f"{where}: {row['student']}, {row['assignment']}, {row['question']} is given points twice")
        out.setdefault(key, {})[row["question"]] = (points, row["comment"], number)
    return out


def check_manual(manual: dict, path, get_spec, students: set) -> None:
    """Refuse points for a student or assignment the gradebook does not have, an unknown question, a question
    graded automatically, or more points than the question's maximum."""
    for (student, assignment), questions in manual.items():
        for question, (points, _comment, number) in questions.items():
            where = f"--manual {path}, row {number}"
            if (student, assignment) not in students:
                raise ValueError(f"{where}: the gradebook has no row of {student} for {assignment}")
            try:
                q = get_spec(assignment).question(question)
            except StopIteration:
                raise ValueError(f"{where}: {assignment} has no question {question!r}") from None
            if not q.manual:
                raise ValueError(f"{where}: {assignment} {question} is graded automatically, not by hand")
            if points > q.points + 1e-9:
                raise ValueError(f"{where}: {points:g} points, but {assignment} {question} is out of {q.points:g}")


def read_roster(path) -> list:
    """``roster.csv``: its rows as dicts (``student, name, email, lms_id``); a student or an id twice is refused."""
    out, seen, ids = [], set(), set()
    for number, row in _rows(path, ROSTER, "--roster"):
        where = f"--roster {path}, row {number}"
        if not row["student"] or not row["lms_id"]:
            raise ValueError(f"{where}: a student needs a name in 'student' and an id in 'lms_id'")
        row["student"] = plain(row["student"])
        if row["student"].casefold() in seen:
            raise ValueError(f"{where}: the student {row['student']} is listed twice")
        if row["lms_id"] in ids:
            raise ValueError(f"{where}: the lms_id {row['lms_id']} is listed twice")
        seen.add(row["student"].casefold())
        ids.add(row["lms_id"])
        out.append({c: row[c] for c in ROSTER})
    return out
