"""The TA's packet: for each assignment, a printable page of every student's answers to the questions graded by
hand, beside each question's rubric, and a ``manual.csv`` to fill in.

:func:`packet` reads the notebooks of a folder of submissions (as
:func:`~quadgait.course.gradebook.grade` finds and files them) and writes,
for each assignment with questions graded by hand,

- ``<assignment>.html``: one section per student (a page each when
  printed), and in it, per question graded by hand, its rubric and the
  cells the student wrote under its prompt (up to the next prompt or to
  Otter's ``<!-- END QUESTION -->``), Markdown and code, as text.
  Nothing of a notebook is rendered or run: the student's text is escaped,
  so the page shows it and nothing else (no script, no link, no image
  reaches the reader's browser);
- ``<assignment>-manual.csv``: the columns of ``manual.csv`` (``student,
  assignment, question, points, comment``), a row per student and
  question with the points and comment empty, for the TA to fill in and
  the teacher to give to ``grade --manual``. A file of that name that is
  already there is kept as it is (it may hold the TA's work).

Not in the page yet: the outputs of the student's cells as the grader ran
them (the grading does not keep them).
"""

from __future__ import annotations

import csv
import html
import io
from pathlib import Path

from .._files import atomic_write, check_writable
from . import gradebook, monitor, runner, spec, teacher

_STYLE = """
body { font-family: sans-serif; max-width: 50em; margin: 2em auto; }
section.student { break-before: page; border-top: 1px solid #888; margin-top: 2em; }
.rubric { background: #f4f4f4; padding: 0.3em 1em; }
pre { white-space: pre-wrap; overflow-wrap: anywhere; border-left: 3px solid #bbb; padding-left: 0.7em; }
pre.code { background: #fafafa; }
.empty { color: #a00; }
@media print { body { margin: 0; max-width: none; } }
"""


#: The Markdown cell with which Otter ends a question graded by hand.
END = "<!-- END QUESTION -->"


def answers(nb: dict, s: spec.Spec) -> dict:
    """``{question: [(cell type, text), ...]}``: the cells the student wrote under each question's prompt (up
    to the next prompt, or to Otter's ``<!-- END QUESTION -->``), the handed-out and Otter's cells left out."""
    out: dict = {}
    question = None
    for cell in nb.get("cells", []):
        if not isinstance(cell, dict):
            continue
        source = cell.get("source", "")
        source = "".join(source) if isinstance(source, list) else source
        if not isinstance(source, str):
            continue
        digest = monitor.digest(source)
        if cell.get("cell_type") == "markdown" and source.strip().startswith(END):
            question = None  # Otter's end of a question graded by hand: what follows is the notebook's again
            continue
        if cell.get("cell_type") == "markdown" and digest in s.marks:
            question = s.marks[digest]
            out.setdefault(question, [])
            continue
        if question is None or digest in s.given or digest in s.skip or not source.strip():
            continue
        out[question].append(("code" if cell.get("cell_type") == "code" else "markdown", source))
    return out


def _student_section(student: str, file: str, found: dict, questions: list) -> list:
    esc = html.escape
    parts = [f'<section class="student"><h2>{esc(student)}</h2><p>{esc(file)}</p>']
    for q in questions:
        parts.append(f"<h3>{esc(q.name)} (out of {q.points:g})</h3>")
        parts.append('<div class="rubric"><ul>' + "".join(f"<li>{esc(r)}</li>" for r in q.rubric) + "</ul></div>")
        cells = found.get(q.name, [])
        if not cells:
            parts.append('<p class="empty">no answer under this question</p>')
        for kind, text in cells:
            parts.append(f'<pre class="{kind}">{esc(text)}</pre>')
    parts.append("</section>")
    return parts


def _page(s: spec.Spec, questions: list, subs: list) -> str:
    title = html.escape(f"{s.assignment}: answers to grade by hand")
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{title}</title>"]
    parts += [f"<style>{_STYLE}</style></head><body>", f"<h1>{title}</h1>"]
    parts.append(f"<p>{len(subs)} notebooks; questions {html.escape(', '.join(q.name for q in questions))}.</p>")
    for student, file, nb in subs:
        parts += _student_section(student, file, answers(nb, s), questions)
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _template(s: spec.Spec, questions: list, subs: list) -> str:
    text = io.StringIO(newline="")
    w = csv.writer(text)
    w.writerow(teacher.MANUAL)
    for student in dict.fromkeys(student for student, _file, _nb in subs):
        for q in questions:
            w.writerow([gradebook.safe_cell(student), s.assignment, q.name, "", ""])
    return text.getvalue()


def packet(submissions, out, *, autograder=gradebook.DEFAULT_AUTOGRADER, only=None, assignment=None, warn=None) -> list:
    """Write the TA's packet of the folder ``submissions`` into the folder ``out``; returns the files written.

    ``only`` and ``assignment`` (a name or a list of them) keep the packet to
    those students and assignments, as they do for grading. A notebook that
    cannot be read, or whose assignment the autograder does not have, is
    left out (the gradebook's row says why). A ``manual.csv`` sheet that is
    already there is kept, and ``warn`` (default: standard error) says so.
    """
    warn = warn if warn is not None else gradebook._warn
    folder, out = Path(submissions), Path(out)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder of submissions")
    check_writable(out / "x.html")
    students = {s.strip().casefold() for s in gradebook._names(only)}
    wanted = {a.strip() for a in gradebook._names(assignment)}
    get_spec = gradebook._autograders(Path(autograder))
    by_assignment: dict = {}
    for path in gradebook._notebooks(folder):
        rel = path.relative_to(folder)
        try:
            nb = runner.load_notebook(path)
            name = gradebook.assignment_of(nb)
        except ValueError:
            continue
        student = gradebook.student_of(rel, name)
        if (students and student.casefold() not in students) or (wanted and name not in wanted):
            continue
        by_assignment.setdefault(name, []).append((student, gradebook.display(rel.as_posix()), nb))
    written = []
    for name, subs in sorted(by_assignment.items()):
        try:
            s = get_spec(name)
        except ValueError:
            continue
        questions = [q for q in s.questions if q.manual]
        if not questions:
            continue
        page = _page(s, questions, subs).encode("utf-8", "surrogateescape")
        written.append(atomic_write(out / f"{name}.html", lambda fh, page=page: fh.write(page)))
        sheet = out / f"{name}-manual.csv"
        if sheet.exists():
            warn(f"packet: {sheet} is already there; kept as it is (it may hold the TA's points)")
        else:
            data = _template(s, questions, subs).encode("utf-8", "surrogateescape")
            written.append(atomic_write(sheet, lambda fh, data=data: fh.write(data)))
    return written
