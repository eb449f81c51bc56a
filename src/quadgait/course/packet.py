"""The TA's packet: for each assignment, a printable page of every student's answers to the questions graded by
hand, beside each question's rubric, and a ``manual.csv`` to fill in.

:func:`packet` reads the notebooks of a folder of submissions (as
:func:`~quadgait.course.gradebook.grade` finds and files them) and writes,
for each assignment with questions graded by hand,

- ``<assignment>.html``: one section per student (a page each when
  printed), and in it, per question graded by hand, its rubric and the
  cells the student wrote under its prompt (up to the next prompt or to
  Otter's ``<!-- END QUESTION -->``), Markdown and code, as text (with
  the autograder of a personal build, the student's body above them).
  Nothing of a notebook is rendered or run: the student's text is escaped,
  so the page shows it and nothing else (no script, no link, no image
  reaches the reader's browser);
- ``<assignment>-manual.csv``: the columns of ``manual.csv`` (``student,
  assignment, question, points, comment``), a row per student and
  question with the points and comment empty, for the TA to fill in and
  the teacher to give to ``grade --manual``. A file of that name that is
  already there is kept as it is (it may hold the TA's work).

With ``executed`` (the folder of the notebooks as the grader ran them,
``executed/`` beside the gradebook), each code cell has, below it, the
outputs it showed in the grading: text escaped, PNG images as ``data:``
images (after checking that they are PNG), nothing else (no HTML, no
script, no SVG). The outputs a submitted notebook carries are never shown
(the student could have written them): a notebook the grading did not run
shows its code without outputs.
"""

from __future__ import annotations

import base64
import binascii
import csv
import html
import io
from pathlib import Path

from .._files import atomic_write, check_writable
from . import gradebook, monitor, personal, runner, spec, teacher

_STYLE = """
body { font-family: sans-serif; max-width: 50em; margin: 2em auto; }
section.student { break-before: page; border-top: 1px solid #888; margin-top: 2em; }
.rubric { background: #f4f4f4; padding: 0.3em 1em; }
pre { white-space: pre-wrap; overflow-wrap: anywhere; border-left: 3px solid #bbb; padding-left: 0.7em; }
pre.code { background: #fafafa; }
pre.output { border-left-color: #6a6; color: #333; }
pre.error { border-left-color: #c66; color: #600; }
img.output { max-width: 100%; }
.empty { color: #a00; }
@media print { body { margin: 0; max-width: none; } }
"""


#: The Markdown cell with which Otter ends a question graded by hand.
END = "<!-- END QUESTION -->"


def answers(nb: dict, s: spec.Spec, outputs: bool = False) -> dict:
    """``{question: [(cell type, text, outputs), ...]}``: the cells the student wrote under each question's
    prompt (up to the next prompt, or to Otter's ``<!-- END QUESTION -->``), the handed-out and Otter's cells
    left out; each with its outputs when ``outputs`` (``nb`` is then the grader's executed notebook), else none."""
    out: dict = {}
    question = None
    for cell in nb.get("cells", []):
        source = runner.cell_source(cell)
        if source is None:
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
        shown = cell.get("outputs") if outputs and isinstance(cell.get("outputs"), list) else []
        out[question].append(("code" if cell.get("cell_type") == "code" else "markdown", source, shown))
    return out


PNG = b"\x89PNG\r\n\x1a\n"


def _png(data) -> str | None:
    """A PNG image of an output as a ``data:`` address, or ``None`` when it is not base64 of a PNG."""
    text = "".join(data) if isinstance(data, list) else data
    if not isinstance(text, str) or len(text) > 4 << 20:
        return None
    try:
        raw = base64.b64decode("".join(text.split()), validate=True)
    except (binascii.Error, ValueError):
        return None
    return f"data:image/png;base64,{base64.b64encode(raw).decode()}" if raw.startswith(PNG) else None


def _text(value) -> str:
    text = "".join(value) if isinstance(value, list) else value
    return text if isinstance(text, str) else ""


def render_outputs(outputs: list) -> list[str]:
    """The HTML of a cell's outputs: text escaped, PNG images as ``data:`` images, anything else left out."""
    esc, parts = html.escape, []
    for o in outputs:
        if not isinstance(o, dict):
            continue
        kind = o.get("output_type")
        if kind == "stream":
            parts.append(f'<pre class="output">{esc(_text(o.get("text")))}</pre>')
        elif kind in ("execute_result", "display_data") and isinstance(o.get("data"), dict):
            image = _png(o["data"].get("image/png"))
            if image is not None:
                parts.append(f'<img class="output" alt="an image the cell showed" src="{esc(image)}">')
            elif "text/plain" in o["data"]:
                parts.append(f'<pre class="output">{esc(_text(o["data"]["text/plain"]))}</pre>')
        elif kind == "error":
            trace = o.get("traceback") if isinstance(o.get("traceback"), list) else []
            text = "\n".join(_text(t) for t in trace) or f"{_text(o.get('ename'))}: {_text(o.get('evalue'))}"
            parts.append(f'<pre class="error">{esc(text)}</pre>')
    return parts


def _student_section(student: str, file: str, found: dict, questions: list, personal_: bool = False) -> list:
    esc = html.escape
    parts = [f'<section class="student"><h2>{esc(student)}</h2><p>{esc(file)}</p>']
    if personal_:  # a personal build's: the body the student's numbers are of (from the id, as grading takes it)
        parts.append(f"<p>body: {esc(personal.label(personal.body_of(student)))}</p>")
    for q in questions:
        parts.append(f"<h3>{esc(q.name)} (out of {q.points:g})</h3>")
        parts.append('<div class="rubric"><ul>' + "".join(f"<li>{esc(r)}</li>" for r in q.rubric) + "</ul></div>")
        cells = found.get(q.name, [])
        if not cells:
            parts.append('<p class="empty">no answer under this question</p>')
        for kind, text, outputs in cells:
            parts.append(f'<pre class="{kind}">{esc(text)}</pre>')
            parts += render_outputs(outputs)
    parts.append("</section>")
    return parts


def _page(s: spec.Spec, questions: list, subs: list, executed: Path | None = None) -> str:
    title = html.escape(f"{s.assignment}: answers to grade by hand")
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{title}</title>"]
    parts += [f"<style>{_STYLE}</style></head><body>", f"<h1>{title}</h1>"]
    parts.append(f"<p>{len(subs)} notebooks; questions {html.escape(', '.join(q.name for q in questions))}.</p>")
    for student, file, nb in subs:
        ran = _executed(executed, file)
        found = answers(ran, s, outputs=True) if ran is not None else answers(nb, s)
        parts += _student_section(student, file, found, questions, s.personal is not None)
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _executed(folder: Path | None, file: str) -> dict | None:
    """The grader's executed copy of the notebook ``file`` (relative to the submissions), if there is one."""
    if folder is None:
        return None
    try:
        return runner.load_notebook(folder / file)
    except ValueError:
        return None


def _template(s: spec.Spec, questions: list, subs: list) -> str:
    text = io.StringIO(newline="")
    w = csv.writer(text)
    w.writerow(teacher.MANUAL)
    for student in dict.fromkeys(student for student, _file, _nb in subs):
        for q in questions:
            w.writerow([gradebook.safe_cell(student), s.assignment, q.name, "", ""])
    return text.getvalue()


def packet(submissions, out, *, autograder=gradebook.DEFAULT_AUTOGRADER, only=None, assignment=None, warn=None,
           executed=None) -> list:  # fmt: skip
    """Write the TA's packet of the folder ``submissions`` into the folder ``out``; returns the files written.

    ``only`` and ``assignment`` (a name or a list of them) keep the packet to
    those students and assignments, as they do for grading. A notebook that
    cannot be read, or whose assignment the autograder does not have, is
    left out (the gradebook's row says why). A ``manual.csv`` sheet that is
    already there is kept, and ``warn`` (default: standard error) says so.
    ``executed`` is the folder of the notebooks as the grader ran them (the
    ``executed`` folder beside the gradebook): their outputs are shown.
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
        ran = None if executed is None else Path(executed)
        page = _page(s, questions, subs, ran).encode("utf-8", "surrogateescape")
        written.append(atomic_write(out / f"{name}.html", lambda fh, page=page: fh.write(page)))
        sheet = out / f"{name}-manual.csv"
        if sheet.exists():
            warn(f"packet: {sheet} is already there; kept as it is (it may hold the TA's points)")
        else:
            data = _template(s, questions, subs).encode("utf-8", "surrogateescape")
            written.append(atomic_write(sheet, lambda fh, data=data: fh.write(data)))
    return written
