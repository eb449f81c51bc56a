"""Build the course edition from one source per assignment (``make course``).

    python course/build.py            # everything, into _build/course/
    python course/build.py a05        # one assignment (or more: a05 a07-half-bounding), see below
    python course/build.py --pages    # only the course pages of the book (book/course/*.md)
    python course/build.py --check    # fail if those committed pages are not what the sources give
    python course/build.py --root DIR # the same on the copy in DIR (DIR/course, DIR/book, ...; default: here)

Each assignment is one file in ``course/assignments/`` (Jupytext's percent
format of an Otter-Grader master notebook: Otter's ``# BEGIN QUESTION`` /
``SOLUTION`` / ``TESTS`` blocks, plus a ``# COURSE`` cell with its learning
goal, prerequisites and time). From it come

- the reader's page in the book (``book/course/<name>.md``, committed, the
  one ``make book`` shows): the text, the student's starting cells (made by
  Otter's rules, :func:`starting_code`) and the public tests;
- the instructor's page (only in the instructor's edition): text,
  solutions, model answers, rubrics and every test, hidden ones included;
- ``_build/course/student/assignments/<name>.ipynb``: the notebook to hand
  out, with its public tests (``grader.check("q1")``);
- ``_build/course/solutions/<name>.ipynb``: the same, completed;
- ``_build/course/autograder/<name>/grading.json``: what grading needs
  (``course/autograder.py``): the tests, with the reference values of
  ``course/references.py`` written in as literals, the package functions
  each question's answer must not call, and the digests of the handed-out
  cells; and ``questions.json``, the questions' points and rubrics;

and the two editions of the book: ``_build/course/student/html/`` is a copy
of the reader's book that ``make book`` built in ``_build/html``, in which
no solution exists (its chapters' exercise solutions are taken out by
``book/_ext/editions.py``); ``_build/course/instructor/html/`` is the
instructor's edition, built from the chapters ``make book`` executed, with
their exercises' solutions, the instructor's pages and the teacher's guide.

The build then checks what it made, and fails if a check does not hold:
no number in the reader's book or in the student edition answers a hidden
test (``course/leaks.py``), and every solution, graded in its sandbox as a
student's notebook would be, gets full marks.

Naming assignments (``a05`` or ``a05-continuation``) rebuilds only theirs:
their pages (and the index and the guide, which list every
assignment), notebooks, solutions and autograders, with the references
they use; then their solutions are graded. The two books, the student
kit and the check for printed answers are left as the last full build made
them: run the full build before handing the course out.

The committed pages are ``book/course/index.md`` and one page per
assignment (the reader's), and the table of what each assignment needs in
``book/course/guide.md`` (between its ``BEGIN TABLE`` and ``END TABLE``
lines; the rest of the guide is written by hand).
"""

from __future__ import annotations

import argparse
import copy
import json
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import jupytext
import nbformat
import yaml

ROOT = SOURCES = PAGES = OUT = Path()  # set by use_root, below: every path of the build is under ROOT
REF = re.compile(r'REF\["(\w+)"\]')
#: A number of the student's own body in a source: ``[[kr=1.5]]`` is the body parameter ``kr``, 1.5 in the course
#: everyone gets (written as it is), the student's own value in a personal build (``--personal``; see personal.py).
MARK = re.compile(r"\[\[(\w+)=([^\]\s]+)\]\]")
KERNEL = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}


def use_root(root: Path) -> None:
    """Build the project in ``root``: its sources, pages and output (the module's own folder by default)."""
    global ROOT, SOURCES, PAGES, OUT  # the paths every function below reads
    ROOT = Path(root).resolve()
    SOURCES, PAGES, OUT = ROOT / "course" / "assignments", ROOT / "book" / "course", ROOT / "_build" / "course"
    here = str(ROOT / "course")  # autograder.py, leaks.py, references.py: imported when they are needed
    sys.path[:] = [here] + [p for p in sys.path if p not in (here, *_ROOTS)]
    _ROOTS.append(here)


_ROOTS: list = []  # the course folders use_root put on sys.path (the one in use first)


use_root(Path(__file__).resolve().parents[1])


@dataclass
class Question:
    name: str
    points: int | float
    manual: bool
    rubric: list = field(default_factory=list)
    forbid: list = field(default_factory=list)  # the package functions its answer must not call, as written


def _not_allowed(names: list) -> str:
    """The sentence a question's prompt ends with when it declares package functions (student and teacher read it)."""
    shown = ", ".join("the package's cache files" if n == "cache" else f"`{n}`" for n in names)
    return (
        f"*Not allowed in this question:* {shown}, and the functions of the package that use them. An answer "
        "whose code uses one of them, anywhere in the notebook, scores zero (the cells handed out may)."
    )


@dataclass
class Assignment:
    name: str
    path: Path
    info: dict
    cells: list
    questions: list

    @property
    def points(self):
        return sum(q.points for q in self.questions)

    @property
    def number(self):
        return int(self.name[1:3])


def _raw(cell, head):
    return cell.cell_type == "raw" and cell.source.lstrip().startswith(head)


def _yaml(cell):
    return yaml.safe_load(cell.source) or {}


def _test_points(source: str, where: str) -> int | float:
    """A test's points: the ``points:`` of its ``# BEGIN TEST CONFIG`` block (none, or no block: 0)."""
    head, sep, _ = source.partition("# END TEST CONFIG")
    if not sep or "# BEGIN TEST CONFIG" not in head:
        return 0
    body = head.split("# BEGIN TEST CONFIG", 1)[1].rstrip().removesuffix('"""')
    points = (yaml.safe_load(body) or {}).get("points", 0)
    if isinstance(points, bool) or not isinstance(points, (int, float)):
        raise ValueError(f"{where}: a test has points: {points!r}, not a number")
    return points


def _personal_test(cell) -> bool:
    """Whether ``cell`` is a test only a personal build has (``personal: true`` in its test configuration)."""
    head = cell.source.split("# END TEST CONFIG", 1)[0]
    return cell.cell_type == "code" and "# BEGIN TEST CONFIG" in head and re.search(r"^personal: true$", head, re.M)


def _mark(cell, body: dict | None, where: str) -> None:
    """The marked numbers of ``cell`` (``[[kr=1.5]]``) as the course writes them: as marked, or of ``body``."""
    from quadgait.course.personal import NAMES  # start-up: only the names, which the pages need too

    def number(m):
        name, default = m.groups()
        if name not in NAMES:
            raise ValueError(f"{where}: [[{name}=...]] is not a personal body parameter ({', '.join(NAMES)})")
        if body is None:
            return default
        value = float(body[name])
        return repr(value) if cell.cell_type == "code" else f"{value:.6g}"

    if MARK.search(cell.source) and _personal_test(cell):
        raise ValueError(f"{where}: a test cannot hold a marked number (its reference is personal instead)")
    cell.source = MARK.sub(number, cell.source)


def load(path: Path, body: dict | None = None) -> Assignment:
    """Read one assignment's source; checks that it is complete (info, questions, rubric for manual ones).

    Its marked numbers (:data:`MARK`) are written as marked, or, with ``body``
    (a personal build's), as that body's; the tests only a personal build has
    (:func:`_personal_test`) are kept only with ``body``.
    """
    nb = jupytext.read(path)
    cells = [c for c in nb.cells if body is not None or not _personal_test(c)]
    for c in cells:
        _mark(c, body, path.name)
    if not _raw(cells[0], "# COURSE"):
        raise ValueError(f"{path.name}: the first cell must be the # COURSE cell")
    info = _yaml(cells.pop(0))
    for key in ("title", "chapters", "goal", "prerequisites", "minutes"):
        if key not in info:
            raise ValueError(f"{path.name}: the # COURSE cell has no {key!r}")
    config = _yaml(next(c for c in cells if _raw(c, "# ASSIGNMENT CONFIG")))
    questions, current, in_solution, in_tests, prompt = [], None, False, False, False
    tested = {}  # question name: the sum of its tests' points
    for c in cells:
        if _raw(c, "# BEGIN TESTS"):
            in_tests = True
        elif _raw(c, "# END TESTS"):
            in_tests = False
        elif in_tests and c.cell_type == "code" and current is not None:
            tested[current.name] = tested.get(current.name, 0) + _test_points(c.source, f"{path.name} {current.name}")
        elif _raw(c, "# BEGIN QUESTION"):
            q = _yaml(c)
            forbid = q.get("forbid") if isinstance(q.get("forbid"), list) else []
            current = Question(q["name"], q["points"], bool(q.get("manual", False)), forbid=[str(f) for f in forbid])
            questions.append(current)
            prompt = bool(forbid)
        elif prompt and c.cell_type == "markdown":  # the question's prompt says what it does not allow
            c.source = c.source.rstrip() + "\n\n" + _not_allowed(current.forbid)
            prompt = False
        elif _raw(c, "# BEGIN SOLUTION"):
            in_solution = True
        elif _raw(c, "# END SOLUTION"):
            in_solution = False
        elif in_solution and c.cell_type == "markdown" and current is not None and current.manual:
            lines = c.source.split("**Rubric**", 1)
            current.rubric += (
                [ln[2:].strip() for ln in lines[1].splitlines() if ln.startswith("- ")] if len(lines) > 1 else []
            )
    for q in questions:
        got = tested.get(q.name, 0)
        if not q.manual and abs(got - q.points) > 1e-9:
            raise ValueError(f"{path.name} {q.name}: the question has points: {q.points:g} but its tests' points "
                             f"add up to {got:g}")  # fmt: skip
        if q.manual and not q.rubric:
            raise ValueError(f"{path.name}: manual question {q.name} has no **Rubric** list in its model answer")
    return Assignment(config["name"], path, info, cells, questions)


def assignments() -> list[Assignment]:
    return [load(p) for p in sorted(SOURCES.glob("a[0-9][0-9]-*.py"))]


# ----------------------------------------------------------------------------------------- book pages


def _info_box(a: Assignment, student: bool) -> str:
    auto = sum(q.points for q in a.questions if not q.manual)
    manual = a.points - auto
    pre = a.info["prerequisites"]
    lines = [
        f"**Learning goal.** {a.info['goal']}",
        "",
        f"**Chapters.** {a.info['chapters']}. **Prerequisites.** {pre}",
        "",
        f"**Time.** About {a.info['minutes']} minutes. **Points.** {a.points:g} "
        f"({auto:g} graded automatically, {manual:g} by hand).",
    ]
    if student:
        lines += ["", f"**Notebook.** `{a.name}.ipynb`, handed out with the course (`make course` writes it into "
                  "`_build/course/student/assignments/`)."]  # fmt: skip
    return "\n".join(lines)


def _fence(code: str, n: int = 3) -> str:
    return "`" * n + "python\n" + code.rstrip() + "\n" + "`" * n


def _drop_title(src: str) -> str:
    """A cell's text without its leading ``# Title`` line (the page has its own numbered title)."""
    return src.split("\n", 1)[1].strip() if src.startswith("# ") else src


def _solution_code(src: str) -> str:
    """A solution cell as the instructor reads it: without Otter's markers."""
    lines = [ln.replace("  # SOLUTION", "") for ln in src.splitlines()]
    return "\n".join(ln for ln in lines if ln.strip() not in ("# BEGIN SOLUTION", "# END SOLUTION"))


def _hidden(test: str) -> bool:
    return "# BEGIN TEST CONFIG" in test and "hidden: true" in test.split("# END TEST CONFIG")[0]


# Otter's rules for the student's copy of a solution cell (otter/assign/solutions.py, replace_solutions): a line
# ending in ``# SOLUTION`` keeps only its assignment (``x = ...``) or its indentation (``...``); a ``# BEGIN
# SOLUTION`` ... ``# END SOLUTION`` block becomes one ``...`` (nothing with ``NO PROMPT``); a Markdown model answer
# becomes the prompt below.
_ASSIGNED = re.compile(r"(\s*(?:[\w.]+(?=[^\w.])(?:\[['\"]?.*['\"]?\])*(?:,\s*)?)+\s*=).* ?# ?SOLUTION")
_SOLUTION_LINE = re.compile(r"(\s*).* ?# ?SOLUTION")
_BEGIN = re.compile(r"(\s*)# BEGIN SOLUTION( NO PROMPT)?")
_SKIPPED = ("# SOLUTION NO PROMPT", "# BEGIN PROMPT", "# END PROMPT", "# SEED")
ANSWER_PROMPT = "_Type your answer here, replacing this text._"


def starting_code(src: str) -> str:
    """The student's starting cell for a solution cell ``src``: what ``otter assign`` hands out in its place."""
    out, inside = [], False
    for line in src.splitlines():
        end = line.rstrip()
        if end.endswith(_SKIPPED) or (inside and not end.endswith("# END SOLUTION")):
            continue
        if end.endswith("# END SOLUTION"):
            inside = False
            continue
        begin = _BEGIN.match(line)
        if begin:
            inside = True
            if begin.group(2):
                continue
            line = begin.group(1) + "..."
        m = _ASSIGNED.match(line) or _SOLUTION_LINE.match(line)
        if m:
            line = m.group(1) + (" ..." if m.re is _ASSIGNED else "...")
        out.append(line)
    if inside:
        raise ValueError(f"a # BEGIN SOLUTION without its # END SOLUTION in:\n{src}")
    return "\n".join(out)


def instructor_page(a: Assignment, student: bool = False) -> str:
    """The assignment as a page of the instructor's edition: everything, hidden tests included.

    With ``student``, the page of the reader's edition (:func:`student_page`)
    instead: each solution is replaced by the student's starting cell
    (:func:`starting_code`), and the tests by the public ones, with the
    ``grader.check`` call the student runs.
    """
    out = [f"<!-- Generated by course/build.py from course/assignments/{a.path.name}: edit that file. -->", ""]
    out += [f"(course-{a.name})=", f"# Assignment {a.number}: {a.info['title']}", "", _info_box(a, student), ""]
    block, q = None, None
    for c in a.cells:
        src = c.source.strip()
        if _raw(c, "# ASSIGNMENT CONFIG") or _raw(c, "# END QUESTION"):
            continue
        if _raw(c, "# BEGIN QUESTION"):
            q = next(q for q in a.questions if q.name == _yaml(c)["name"])
            how = "graded by hand" if q.manual else "graded automatically"
            out += [f"## Question {q.name} ({q.points:g} points, {how})", ""]
        elif _raw(c, "# BEGIN SOLUTION"):
            block = "solution"
            out += [] if student else ["`````{admonition} Solution", ":class: tip", ""]
        elif _raw(c, "# BEGIN TESTS"):
            block, public = "tests", False
            if not student:
                out += [
                    "`````{admonition} Tests (public ones are in the student's notebook; hidden ones only here)",
                    "",
                ]
        elif _raw(c, "# END SOLUTION") or _raw(c, "# END TESTS"):
            if student and block == "tests" and public:  # Otter gives the student a check cell for public tests
                out += ["Check your answer in the notebook (it runs the public tests above):", ""]
                out += [_fence(f'grader.check("{q.name}")'), ""]
            block = None
            out += [] if student else ["`````", ""]
        elif student and block == "tests" and _hidden(src):
            continue
        elif student and block == "tests":
            public = True
            body = src.split('""" # END TEST CONFIG', 1)[-1].strip()
            out += ["public test:", "", _fence(body), ""]
        elif student and block == "solution":
            out += [_fence(starting_code(src)) if c.cell_type == "code" else ANSWER_PROMPT, ""]
        elif c.cell_type == "markdown":
            out += [_drop_title(src), ""]
        elif c.cell_type == "code" and block == "tests":
            body = src.split('""" # END TEST CONFIG', 1)[-1].strip()
            out += ["hidden test:" if _hidden(src) else "public test:", "", _fence(body), ""]
        elif c.cell_type == "code":
            out += [_fence(_solution_code(src) if block == "solution" else src), ""]
    if not student and any('REF["' in line for line in out):
        out += ["", '`REF["name"]` in a hidden test is the reference value `name()` of `course/references.py`,']
        out += ["computed and written in when the course is built."]
    return "\n".join(out).rstrip() + "\n"


def student_page(a: Assignment) -> str:
    """The assignment as the reader's page (the student's): its text, the starting cells and the public tests."""
    return instructor_page(a, student=True)


def index_page(all_: list[Assignment], student: bool) -> str:
    rows = [
        f"| {a.number} | {{ref}}`{a.info['title']} <course-{a.name}>` | {a.info['chapters']} | "
        f"{a.info['minutes']} min | {a.points:g} |"
        for a in all_
    ]
    intro = (STUDENT_INTRO if student else TEACHER_INTRO).strip()
    table = ["| | assignment | chapters | time | points |", "|---|---|---|---|---|", *rows]
    return "\n".join(["(course-index)=", "# Course assignments", "", intro, "", *table, ""])


TEACHER_INTRO = """
Twelve assignments, one per part of the book, from a closed form checked by
hand to three open questions graded with a rubric. This is the instructor's
edition (`make course` builds it into `_build/course/instructor/html/`):
each page shows the solution, the model answers, the rubrics and the hidden
tests, and the chapters show their exercises' solutions. The reader's
edition, built by `make course` and handed to students, has none of these.
The {ref}`teacher's guide <course-guide>` says how to build the editions,
hand them out, collect the notebooks and grade a class with one command.
"""

STUDENT_INTRO = """
Twelve assignments, one per part of the book. Each page says what the
assignment teaches, what it needs and how long it takes, and shows the
assignment as its notebook hands it out: the text, the cells to complete
and the public tests. Work in the notebook, run its public tests with
`grader.check("q1")` (and so on), and hand it in. Questions marked "graded
by hand" ask you to explain in words: write your answer in the Markdown
cell below the question. Hidden tests grade the notebooks handed in.

This is the reader's edition of the book, also the students'. The
instructor's edition, with the solutions, the model answers, the rubrics,
the hidden tests, the chapters' worked exercise solutions and a teacher's
guide, is built from the book's sources by `make course`, into
`_build/course/instructor/html/`.
"""


GUIDE_TABLE = ("<!-- BEGIN TABLE: written by `python course/build.py --pages` from course/assignments/ -->",
               "<!-- END TABLE -->")  # fmt: skip


def guide_table(all_: list[Assignment]) -> str:
    """The guide's table of what each assignment needs: chapters, time, points and run time, from the sources."""
    rows = ["| | assignment | chapters | time | points (automatic + by hand) | runs for about |",
            "|---|---|---|---|---|---|"]  # fmt: skip
    for a in all_:
        auto = sum(q.points for q in a.questions if not q.manual)
        runs = f"{a.info['seconds']} s" if "seconds" in a.info else ""
        rows.append(f"| {a.number} | {{ref}}`{a.info['title']} <course-{a.name}>` | {a.info['chapters']} | "
                    f"{a.info['minutes']} min | {auto:g} + {a.points - auto:g} | {runs} |")  # fmt: skip
    return "\n".join(rows)


def guide_page(all_: list[Assignment], text: str) -> str:
    """The teacher's guide ``text`` with its table of assignments written from the sources."""
    begin, end = GUIDE_TABLE
    head, sep, rest = text.partition(begin)
    _, sep2, tail = rest.partition(end)
    if not sep or not sep2:
        raise ValueError(f"{PAGES.name}/guide.md has no {begin} ... {end} lines for the table of assignments")
    return f"{head}{begin}\n\n{guide_table(all_)}\n\n{end}{tail}"


def _pages(all_: list[Assignment], folder: Path) -> dict:
    """The committed pages the sources give, by file name: the reader's (index and assignments) and the teacher's
    guide (from its text in ``folder``), which only the instructor's edition shows."""
    out = {"index.md": index_page(all_, student=True)} | {f"{a.name}.md": student_page(a) for a in all_}
    out |= {"guide.md": guide_page(all_, (folder / "guide.md").read_text())}
    return {name: chapter_refs(text) for name, text in out.items()}


def instructor_pages(all_: list[Assignment]) -> dict:
    """The course pages of the instructor's edition, by file name (beside the guide): written only in its build."""
    pages = {"index.md": index_page(all_, student=False)} | {f"{a.name}.md": instructor_page(a) for a in all_}
    return {name: chapter_refs(text) for name, text in pages.items()}


_CHAPTER = re.compile(r"(?<![\w`<])([Cc]hapters?) (1[0-5]|[1-9])\b(?!\.\d)")
_LISTED = re.compile(r"(?<![\w`<.])(1[0-5]|[1-9])(?= \()")  # "3 (one stride)" in an info box's chapters


#: The label of each chapter's title, by chapter number, as the course pages cite them. Kept here, not read from the
#: notebooks, so that a copied course/ folder builds alone; tests/test_course_build.py checks it against the book.
CHAPTER_LABELS = {
    1: "ch-model", 2: "ch-derivation", 3: "ch-stride", 4: "ch-poincare", 5: "ch-continuation",
    6: "ch-pronking-bounding", 7: "ch-half-bounding", 8: "ch-galloping", 9: "ch-atlas", 10: "ch-reproducibility",
    11: "course-index", 12: "ch-stability-morphology", 13: "ch-complete-atlas", 14: "ch-body-map", 15: "ch-period-two",
    16: "ch-curves",
}  # fmt: skip


def chapter_refs(text: str) -> str:
    """A page's "chapter 4" and its info box's chapter numbers as numref roles (code blocks left alone), so that the
    book's build checks them and they follow the book's numbering."""
    labels = CHAPTER_LABELS

    def role(word: str, n: str) -> str:
        return f"{{numref}}`{word}%s <{labels[int(n)]}>`" if int(n) in labels else f"{word}{n}"

    parts = re.split(r"(^```.*?^```)", text, flags=re.S | re.M)
    for i in range(0, len(parts), 2):
        lines = parts[i].split("\n")
        for k, line in enumerate(lines):
            line = _CHAPTER.sub(lambda m: role(m.group(1) + " ", m.group(2)), line)
            if line.startswith("**Chapters.**"):
                head, _, rest = line.partition(" **Prerequisites.**")
                line = _LISTED.sub(lambda m: role("", m.group(1)), head) + (f" **Prerequisites.**{rest}" if _ else "")
            lines[k] = line
        parts[i] = "\n".join(lines)
    return "".join(parts)


def write_pages(all_: list[Assignment], folder: Path, only: list[Assignment] | None = None) -> None:
    """Write the committed course pages (the index, the guide and, of ``only`` or every assignment, its page)."""
    folder.mkdir(parents=True, exist_ok=True)
    names = {"index.md", "guide.md"} | {f"{a.name}.md" for a in (all_ if only is None else only)}
    for name, text in _pages(all_, folder).items():
        if name in names and (not (folder / name).exists() or (folder / name).read_text() != text):
            _write(folder / name, text)


def check_pages(all_: list[Assignment]) -> list[str]:
    """Names of the committed course pages that differ from what the sources give."""
    want = _pages(all_, PAGES)
    return [n for n, text in want.items() if not (PAGES / n).exists() or (PAGES / n).read_text() != text]


def _write(path: Path, text: str) -> None:
    """Write ``text`` into ``path`` atomically (a reader sees the old file or the new one, never a part)."""
    with tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=f".{path.name}.", delete=False) as f:
        f.write(text)
    Path(f.name).replace(path)


# ----------------------------------------------------------------------------------- otter assign


def _references(all_: list[Assignment]) -> dict:
    import references  # the package is imported only when the course is built, not for the pages

    names = sorted({m for a in all_ for c in a.cells if c.cell_type == "code" for m in REF.findall(c.source)})
    return {n: getattr(references, n)() for n in names}


_OURS = ("forbid", "why")  # keys of a question's configuration that are the course's own, not Otter's


def _otter_question(cell) -> None:
    """A ``# BEGIN QUESTION`` cell as Otter reads it: without the course's own keys."""
    config = {k: v for k, v in _yaml(cell).items() if k not in _OURS}
    cell.source = "# BEGIN QUESTION\n" + yaml.safe_dump(config, sort_keys=False).strip()


def _master(a: Assignment, refs: dict):
    nb = nbformat.v4.new_notebook(metadata={"kernelspec": KERNEL, "language_info": {"name": "python"}})
    cells = copy.deepcopy(a.cells)  # the references are written into a copy: the loaded source stays as it is
    for c in cells:
        c.source = REF.sub(lambda m: repr(refs[m.group(1)]), c.source)
        if _personal_test(c):  # Otter's test configuration has no such key
            c.source = re.sub(r"^personal: true\n", "", c.source, flags=re.M)
        if _raw(c, "# BEGIN QUESTION"):
            _otter_question(c)
        elif _raw(c, "# ASSIGNMENT CONFIG"):  # the solutions are graded by the course's own grader, below
            c.source = c.source.replace("run_tests: true", "run_tests: false")
    title = next(i for i, c in enumerate(cells) if c.cell_type == "markdown")
    cells.insert(title + 1, nbformat.v4.new_markdown_cell(_info_box(a, student=False)))
    nb.cells = cells
    return nb


def _public_tests_only(nb) -> None:
    """Keep only the public tests in a notebook's Otter metadata: the hidden ones run in the grader, with its own
    helpers (``close``, ``student_eval``), and their references stay in the autograder."""
    for test in (nb.metadata.get("otter", {}).get("tests") or {}).values():
        for suite in test.get("suites", []):
            suite["cases"] = [c for c in suite.get("cases", []) if not c.get("hidden")]


def _otter(a: Assignment, refs: dict, work: Path) -> tuple:
    """``otter assign`` on one assignment, in the folder ``work``: its student notebook and its solution."""
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    nbformat.write(_master(a, refs), work / f"{a.name}.ipynb")
    cmd = [str(Path(sys.executable).parent / "otter"), "assign", "--no-pdfs", f"{a.name}.ipynb", "dist"]
    run = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"otter assign {a.name} failed:\n{run.stdout[-2000:]}\n{run.stderr[-3000:]}")
    student = nbformat.read(work / "dist" / "student" / f"{a.name}.ipynb", as_version=4)
    solution = nbformat.read(work / "dist" / "autograder" / f"{a.name}.ipynb", as_version=4)
    _public_tests_only(solution)
    return student, solution


def assign(a: Assignment, refs: dict) -> None:
    """Run ``otter assign`` on one assignment and put its pieces where the course wants them."""
    import autograder  # start-up: needs the package, which the pages alone do not

    student, solution = _otter(a, refs, OUT / "work" / a.name)
    student.metadata["quadgait"] = {"assignment": a.name}
    nbformat.write(student, OUT / "student" / "assignments" / f"{a.name}.ipynb")
    nbformat.write(solution, OUT / "solutions" / f"{a.name}.ipynb")
    grader = OUT / "autograder" / a.name
    grader.mkdir(parents=True)
    autograder.write(a, refs, student, grader)


def check_leaks(all_: list[Assignment], refs: dict) -> list[str]:
    """Numbers in the reader's book and the student edition that answer a hidden test."""
    import autograder  # start-up: as in assign
    import leaks  # start-up: as above

    tolerances = {}
    for a in all_:
        tolerances |= autograder.tolerances(a)
    return leaks.leaks(refs, tolerances, [ROOT / "_build" / "html", OUT / "student" / "html"])


def secrets(a: Assignment) -> list[str]:
    """What only the instructor's edition may show of ``a``: its solutions (as the instructor reads them), model
    answers with their rubrics, and hidden tests."""
    out, block = [], None
    for c in a.cells:
        if _raw(c, "# BEGIN SOLUTION") or _raw(c, "# BEGIN TESTS"):
            block = "solution" if _raw(c, "# BEGIN SOLUTION") else "tests"
        elif _raw(c, "# END SOLUTION") or _raw(c, "# END TESTS"):
            block = None
        elif block == "solution":
            out.append(_solution_code(c.source) if c.cell_type == "code" else c.source)
        elif block == "tests" and _hidden(c.source):
            out.append(c.source)
    return out


def check_secrets(all_: list[Assignment], folders: list[Path]) -> list[str]:
    """Lines of a solution, a model answer, a rubric or a hidden test that a book in ``folders`` prints."""
    import leaks  # start-up: as in check_leaks

    given = [student_page(a) for a in all_] + [p.read_text() for p in (ROOT / "book").rglob("*.md")
                                                 if p != PAGES / "guide.md"]  # fmt: skip
    given += [p.read_text() for p in (ROOT / "src").rglob("*.py")]  # the API reference, from the docstrings
    for chapter in sorted((ROOT / "notebooks").glob("*.ipynb")):  # the chapters' cells (their solutions have none)
        given += [c.source for c in nbformat.read(chapter, as_version=4).cells]
    lines = leaks.secret_lines([t for a in all_ for t in secrets(a)], given)
    return leaks.printed_lines(lines, folders)


def check_solutions(jobs: int, only: list[Assignment] | None = None) -> list[str]:
    """Every solution (or those of ``only``) graded as a student's notebook: those short of full marks, with why."""
    from quadgait.course.gradebook import grade  # start-up: grading is needed for this check only

    with tempfile.TemporaryDirectory() as tmp:
        folder = OUT / "solutions"
        if only is not None:
            folder = Path(tmp) / "solutions"
            folder.mkdir()
            for a in only:
                shutil.copy(OUT / "solutions" / f"{a.name}.ipynb", folder)
        rows = grade(folder, Path(tmp) / "grades.csv", autograder=OUT / "autograder", jobs=jobs,
                     progress=False)  # fmt: skip
    return [f"{r['file']}: {r['total']}/{r['max']} ({r['status']})" for r in rows
            if r["total"] != r["max"] or r["status"] != "graded"]  # fmt: skip


# ----------------------------------------------------------------------------------- personal bodies

#: What a student id of a personal build may be: it names the student's folder.
STUDENT_ID = re.compile(r"[\w@+-][\w.@+-]{0,79}")


class _Personal(str):
    """A reference of the student's own body: written into a test as ``PERSONAL["name"]``, which the grader fills."""

    def __repr__(self):
        return f'PERSONAL["{self}"]'


def read_class(path: Path) -> dict:
    """``{student: body}`` of the roster ``path``; ``SystemExit`` with one line for a roster that will not do."""
    from quadgait.course import personal, teacher  # start-up: the package, as for the build

    try:
        rows = teacher.read_roster(path)
    except ValueError as exc:
        raise SystemExit(str(exc).replace("--roster", "--personal", 1)) from None
    if not rows:
        raise SystemExit(f"--personal {path}: no students in it (one row per student: student, name, email, lms_id)")
    for r in rows:
        if not STUDENT_ID.fullmatch(r["student"]):
            raise SystemExit(f"--personal {path}: the student id {r['student']!r} cannot name a folder (letters, "
                             "digits and . _ @ + -, not starting with a dot, at most 80)")  # fmt: skip
    return {r["student"]: personal.body_of(r["student"]) for r in rows}


#: How close two students' parameters may be before the build warns: closer, a test cannot tell their numbers apart
#: (assignment 1's gate checks k_hind to 1e-4, about 2e-5 in lb; assignment 6's junction_A to 1e-5, about 2e-4 in k).
CLOSE = {"lb": 2e-5, "k": 5e-4, "J": 1e-2}


def _shared(bodies: dict) -> list[str]:
    """Warnings for students of the class whose drawn parameters are too close for a test to tell apart."""
    out, items = [], list(bodies.items())
    for name, tol in CLOSE.items():
        for i, (a, body_a) in enumerate(items):
            out += [f"warning: {a} and {b} have nearly the same {name} ({body_a[name]:g}, {body_b[name]:g}): "
                    "a test cannot tell their numbers apart" for b, body_b in items[i + 1:]
                    if abs(body_a[name] - body_b[name]) < tol]  # fmt: skip
    return out


def is_personal(a: Assignment) -> bool:
    """Whether ``a`` has numbers of the student's body: marked numbers, personal tests or references."""
    from quadgait.course.personal import REFERENCES  # start-up: as above

    text = a.path.read_text()
    return bool(MARK.search(text)) or any(n in REFERENCES for n in REF.findall(text))


def _assign_personal(a: Assignment, student: str, body: dict, refs: dict) -> dict:
    """One student's notebook and solution of ``a``, with their body; the autograder's data of that notebook."""
    import autograder  # start-up: as in assign

    mine = load(a.path, body)
    nb, solution = _otter(mine, refs, OUT / "work" / "personal" / student / a.name)
    for x, folder in ((nb, "personal"), (solution, "personal-solutions")):
        x.metadata["quadgait"] = {"assignment": a.name, "student": student, "body": dict(body)}
        (OUT / folder / student).mkdir(parents=True, exist_ok=True)
        nbformat.write(x, OUT / folder / student / f"{a.name}.ipynb")
    return autograder.grading(mine, refs, nb)


def _merge(built: list) -> dict:
    """One autograder for every student's notebook of an assignment: the same tests, the cells of each."""
    out = copy.deepcopy(built[0])
    for d in built[1:]:
        if d["questions"] != out["questions"]:
            raise ValueError(f"{out['assignment']}: its tests differ between students (a marked number in a test?)")
        for key in ("given", "skip"):
            out["cells"][key] = sorted(set(out["cells"][key]) | set(d["cells"][key]))
        out["cells"]["questions"] |= d["cells"]["questions"]
    out.setdefault("personal", [])
    return out


def _copy_common(a: Assignment, bodies: dict) -> None:
    """An assignment without personal numbers: everyone's notebook, with the student's body in its metadata."""
    nb = nbformat.read(OUT / "student" / "assignments" / f"{a.name}.ipynb", as_version=4)
    for student, body in bodies.items():
        nb.metadata["quadgait"] = {"assignment": a.name, "student": student, "body": dict(body)}
        (OUT / "personal" / student).mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, OUT / "personal" / student / f"{a.name}.ipynb")
    data = json.loads((OUT / "autograder" / a.name / "grading.json").read_text())
    folder = OUT / "autograder-personal" / a.name
    folder.mkdir(parents=True, exist_ok=True)
    import autograder  # start-up: as in assign

    autograder.save(data | {"personal": []}, folder)


def build_personal(all_: list[Assignment], chosen: list[Assignment], roster: Path, jobs: int) -> list[str]:
    """Each student of ``roster`` their own notebooks of ``chosen`` (``personal/<student>/``), the teacher their
    solutions (``personal-solutions/``) and one autograder (``autograder-personal/``); the problems found."""
    from quadgait.course import personal  # start-up: as above

    bodies = read_class(roster)
    refs_file = OUT / "autograder" / "references.json"
    if not refs_file.is_file() or any(not (OUT / "autograder" / a.name).is_dir() for a in chosen):
        raise SystemExit(f"--personal: build the course for everyone first (python course/build.py): {OUT} lacks it")
    refs = json.loads(refs_file.read_text()) | {n: _Personal(n) for n in personal.REFERENCES}
    for sub in ("personal", "personal-solutions", "autograder-personal"):
        for a in chosen:  # what a former personal build left of these assignments goes
            for old in [*(OUT / sub).glob(f"*/{a.name}.ipynb"), OUT / sub / a.name]:
                shutil.rmtree(old) if old.is_dir() else old.unlink() if old.exists() else None
    jobs_ = [(a, s) for a in chosen if is_personal(a) for s in bodies]
    with ThreadPoolExecutor(jobs) as pool:
        built = list(pool.map(lambda job: _assign_personal(job[0], job[1], bodies[job[1]], refs), jobs_))
    shutil.rmtree(OUT / "work", ignore_errors=True)
    import autograder  # start-up: as in assign

    for a in chosen:
        if not is_personal(a):
            _copy_common(a, bodies)
            continue
        folder = OUT / "autograder-personal" / a.name
        folder.mkdir(parents=True)
        autograder.save(_merge([d for (b, _), d in zip(jobs_, built, strict=True) if b is a]), folder)
    return _shared(bodies) + _personal_references(chosen, bodies) + _check_personal(chosen, jobs)


def _personal_references(chosen: list[Assignment], bodies: dict) -> list[str]:
    """Every student's references computed (and kept for the grader): a body where one does not exist fails."""
    from quadgait.course import personal, spec  # start-up: as above

    names = set()
    for a in chosen:
        names |= set(spec.load(OUT / "autograder-personal" / a.name / spec.FILE).personal or ())
    problems = []
    for student, body in bodies.items():
        try:
            personal.references(sorted(names), body, OUT / "autograder-personal" / "bodies")
        except Exception as exc:  # noqa: BLE001 - a body whose reference fails is reported, with its student
            problems.append(f"the body of {student} ({personal.label(body)}) will not do: {exc}")
    return problems


def _check_personal(chosen: list[Assignment], jobs: int) -> list[str]:
    """Every student's solutions graded against their own body: those short of full marks."""
    from quadgait.course.gradebook import grade  # start-up: grading is needed for this check only

    mine = [a.name for a in chosen if is_personal(a)]
    if not mine:
        return []
    with tempfile.TemporaryDirectory() as tmp:
        rows = grade(OUT / "personal-solutions", Path(tmp) / "grades.csv", autograder=OUT / "autograder-personal",
                     jobs=jobs, progress=False, assignment=mine)  # fmt: skip
    return [f"a personal solution does not get full marks: {r['file']}: {r['total']}/{r['max']} ({r['status']})"
            for r in rows if r["total"] != r["max"] or r["status"] != "graded"]  # fmt: skip


# ----------------------------------------------------------------------------------- the two books


def student_book() -> None:
    """The student's book: a copy of the reader's (``_build/html``, made by ``make book``), which has no solution."""
    html = ROOT / "_build" / "html"
    if not (html / "index.html").exists():
        raise SystemExit("the reader's book is missing: run `make book` first (make course does)")
    shutil.rmtree(OUT / "student" / "html", ignore_errors=True)
    shutil.copytree(html, OUT / "student" / "html")


def _instructor_toc() -> str:
    """The book's table of contents with the teacher's guide first in the course chapter."""
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    for part in toc["parts"]:
        for ch in part["chapters"]:
            if ch["file"] == "book/course/index":
                ch["sections"] = [{"file": "book/course/guide"}] + [
                    s for s in ch["sections"] if s["file"] != "book/course/guide"
                ]
    return yaml.safe_dump(toc, sort_keys=False)


def _instructor_config() -> str:
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    cfg["title"] += " (instructor's edition)"
    cfg["execute"]["execute_notebooks"] = "off"  # the chapters come executed from `make book`
    cfg["sphinx"].setdefault("config", {})["quadgait_edition"] = "instructor"  # book/_ext/editions.py
    return yaml.safe_dump(cfg, sort_keys=False)


def _with_glue(executed: Path, out: Path) -> None:
    """Copy a chapter executed by ``make book`` to ``out`` with its glued values back among its outputs.

    MyST-NB takes the glue outputs out of the notebooks it writes and keeps them beside each one in
    ``<name>.glue.json``; a build that does not execute (the instructor's edition) reads them from the outputs."""
    glued = executed.with_name(executed.stem + ".glue.json")
    if not glued.exists():
        shutil.copy(executed, out)
        return
    nb = json.loads(executed.read_text())
    outputs = []
    for output in json.loads(glued.read_text()).values():
        prefix = output.get("metadata", {}).get("scrapbook", {}).get("mime_prefix", "")
        outputs.append({**output, "data": {prefix + k: v for k, v in output.get("data", {}).items()}})
    first = next(c for c in nb["cells"] if c["cell_type"] == "code")
    first["outputs"] = [*first.get("outputs", []), *outputs]
    out.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n")


def instructor_book(all_: list[Assignment]) -> None:
    """The instructor's edition in ``_build/course/instructor/html``: the chapters executed by ``make book`` with
    their exercises' solutions, the instructor's course pages and the teacher's guide."""
    executed = ROOT / "_build" / "jupyter_execute" / "notebooks"
    if not executed.is_dir():
        raise SystemExit("the executed chapters are missing: run `make book` first (make course does)")
    src = OUT / "instructor-src"  # the edition's sources (the tests read them)
    shutil.rmtree(src, ignore_errors=True)
    shutil.copytree(ROOT / "book", src / "book", ignore=shutil.ignore_patterns("__pycache__"))
    (src / "notebooks").mkdir(parents=True)
    for nb_path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        _with_glue(executed / nb_path.name, src / "notebooks" / nb_path.name)
    for page in sorted((executed.parent / "book").glob("*.ipynb")):  # pages with code (the introduction)
        _with_glue(page, src / "book" / page.name)
        (src / "book" / f"{page.stem}.md").unlink(missing_ok=True)
    (src / "benchmarks").mkdir()  # the Performance page includes the benchmarks' results
    shutil.copy(ROOT / "benchmarks" / "RESULTS.md", src / "benchmarks" / "RESULTS.md")
    for name, text in instructor_pages(all_).items():
        (src / "book" / "course" / name).write_text(text)
    (src / "_toc.yml").write_text(_instructor_toc())
    (src / "_config.yml").write_text(_instructor_config())
    build = OUT / "instructor" / "_jb"
    shutil.rmtree(build, ignore_errors=True)
    cmd = [str(Path(sys.executable).parent / "jupyter-book"), "build", str(src), "--path-output", str(build)]
    run = subprocess.run([*cmd, "-W", "-n", "--keep-going", "-q"], capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"the instructor's edition did not build:\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}")
    html = OUT / "instructor" / "html"
    shutil.rmtree(html, ignore_errors=True)
    shutil.move(build / "_build" / "html", html)
    shutil.rmtree(build)


def student_kit() -> None:
    """What a student needs beside the notebooks: the package as a wheel, the pins, a Makefile and a README."""
    kit = OUT / "student"
    for old in kit.glob("quadgait-*.whl"):
        old.unlink()
    with tempfile.TemporaryDirectory() as tmp:  # built from a copy: setuptools leaves build/ beside what it builds
        for name in ("pyproject.toml", "README.md", "LICENSE"):
            shutil.copy(ROOT / name, Path(tmp) / name)
        shutil.copytree(ROOT / "src", Path(tmp) / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        pip = [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(kit), tmp]
        subprocess.run(pip, check=True, capture_output=True)
    shutil.copy(ROOT / "course" / "student" / "requirements.txt", kit / "requirements.txt")
    shutil.copy(ROOT / "course" / "student" / "Makefile", kit / "Makefile")
    (wheel,) = kit.glob("quadgait-*.whl")
    readme = (ROOT / "course" / "student" / "README.md").read_text()
    (kit / "README.md").write_text(readme.replace("quadgait-0.2.0-py3-none-any.whl", wheel.name))


def select(all_: list[Assignment], names: list[str]) -> list[Assignment]:
    """The assignments ``names`` asks for, each by its full name or its number (``a05``); all of them for none."""
    if not names:
        return all_
    chosen = []
    for name in names:
        found = [a for a in all_ if name in (a.name, a.name.split("-", 1)[0])]
        if not found:
            raise SystemExit(f"no assignment {name!r} in {SOURCES} (there are {', '.join(a.name for a in all_)})")
        chosen += [a for a in found if a not in chosen]
    return chosen


def _references_of(chosen: list[Assignment], every: bool) -> dict:
    """The references the ``chosen`` assignments use, with those a full build wrote before for the others."""
    path = OUT / "autograder" / "references.json"
    refs = {} if every or not path.exists() else json.loads(path.read_text())
    refs |= _references(chosen)
    return refs


def build(all_: list[Assignment], chosen: list[Assignment], jobs: int) -> list[str]:
    """Build the ``chosen`` assignments (the whole edition when they are all of them); the problems found."""
    every = len(chosen) == len(all_)
    for sub in ("student/assignments", "solutions", "autograder", "work"):
        if every and sub != "autograder":
            shutil.rmtree(OUT / sub, ignore_errors=True)
        (OUT / sub).mkdir(parents=True, exist_ok=True)
    import autograder  # start-up: the build needs the package

    for a in chosen:
        autograder.check(a)
    refs = _references_of(chosen, every)
    if every:  # what a former build left for an assignment that is no longer there goes
        shutil.rmtree(OUT / "autograder")
        (OUT / "autograder").mkdir()
    for a in chosen:
        shutil.rmtree(OUT / "autograder" / a.name, ignore_errors=True)
    _write(OUT / "autograder" / "references.json", json.dumps(refs, indent=1))
    with ThreadPoolExecutor(jobs) as pool:
        list(pool.map(lambda a: assign(a, refs), chosen))
    shutil.rmtree(OUT / "work")
    if not every:
        return [f"a solution does not get full marks: {x}" for x in check_solutions(jobs, chosen)]
    student_kit()
    student_book()
    instructor_book(all_)
    problems = [f"a book prints the answer of a hidden test: {x}" for x in check_leaks(all_, refs)]
    problems += [f"a book prints a line only the instructor's edition may: {x}"
                 for x in check_secrets(all_, [ROOT / "_build" / "html", OUT / "student" / "html"])]  # fmt: skip
    return problems + [f"a solution does not get full marks: {x}" for x in check_solutions(jobs)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("names", nargs="*", help="only these assignments (a05 or a05-continuation; default: all)")
    parser.add_argument("--pages", action="store_true", help="only write the course pages in book/course/")
    parser.add_argument("--check", action="store_true", help="fail if the committed pages are out of date")
    parser.add_argument("--jobs", type=int, default=2, help="assignments built at once (default 2)")
    parser.add_argument("--root", type=Path, help="the project to build (default: the one this file is in)")
    parser.add_argument("--personal", type=Path, metavar="ROSTER",
                        help="each student of ROSTER (roster.csv) their own body: notebooks in personal/<student>/, "
                        "after a build for everyone")  # fmt: skip
    args = parser.parse_args(argv)
    if args.root is not None:
        use_root(args.root)
    if not SOURCES.is_dir():
        raise SystemExit(f"no {SOURCES.relative_to(ROOT)} folder in {ROOT}")
    all_ = assignments()
    chosen = select(all_, args.names)
    if args.check:
        stale = check_pages(all_)
        if stale:
            print(f"out of date: {', '.join(stale)} (run `python course/build.py --pages`)", file=sys.stderr)
        return 1 if stale else 0
    if args.personal is not None:
        problems = build_personal(all_, chosen, args.personal, args.jobs)
        print("\n".join(problems), file=sys.stderr) if problems else None
        failed = [p for p in problems if not p.startswith("warning:")]
        print(f"personal notebooks in {OUT / 'personal'}, their autograder in {OUT / 'autograder-personal'}")
        return 1 if failed else 0
    write_pages(all_, PAGES, only=chosen)
    if args.pages:
        return 0
    problems = build(all_, chosen, args.jobs)
    if problems:
        print("\n".join(problems), file=sys.stderr)
        return 1
    every = f"{len(all_)} assignments, the student's book in student/html, the instructor's in instructor/html"
    what = every if chosen == all_ else ", ".join(a.name for a in chosen)
    print(f"course built in {OUT}: {what}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
