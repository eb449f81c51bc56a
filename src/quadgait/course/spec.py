"""An assignment's autograder: ``autograder/<assignment>/grading.json``, written by ``course/build.py``.

It holds, for one assignment,

- ``setup``: the code that makes the names the tests use besides the
  student's (``np``, ``qg``, the atlas...); it runs in the grader;
- ``questions``: for each, its points, whether it is graded by hand, its
  rubric, the package functions its answer must not call (``forbid``:
  ``[module, qualified name, label]``), whether it must not read the
  package's cache files (``forbid_cache``), and its tests: code, points,
  hidden or public, and the message a failure shows;
- ``cells``: digests (:func:`~quadgait.course.monitor.digest`) of the
  handed-out code cells (``given``; the student's notebook may keep them as
  they are), of Otter's own cells (``skip``: its set-up and check cells,
  which grading does not run), and of each question's prompt
  (``questions``, to say which question a cell belongs to);
- ``preload``: modules the kernel imports before the student's first cell;
- ``atlases``: bodies (``Params`` fields) whose atlas the handed-out cells
  load with ``cached_atlas``: the sandbox's cache holds them;
- ``personal`` (only in a personal build's autograder, ``course/build.py
  --personal``): the names of the references that depend on the student's
  body; its tests read them as ``PERSONAL["name"]``, which the grader fills
  (:mod:`.personal`) for the body of the student a notebook is filed under.
  A test with ``gate: true`` gives no points, but when it fails its
  question scores zero (it checks the numbers of the student's own body).

:func:`load` validates the file (a ``ValueError`` in one line for anything
else); nothing in it is evaluated but the tests' code, in the grader.
"""

from __future__ import annotations

import ast
import builtins
import json
from dataclasses import dataclass, field
from pathlib import Path

FORMAT = "quadgait-autograder/1"
FILE = "grading.json"


@dataclass(frozen=True)
class Test:
    code: str
    points: float
    hidden: bool
    failure_message: str
    free_names: tuple = ()
    gate: bool = False  # failing it zeroes the question (a personal build's check of the student's own numbers)

    @property
    def compiled(self):
        return compile(self.code, "<hidden test>" if self.hidden else "<public test>", "exec")


@dataclass(frozen=True)
class Question:
    name: str
    points: float
    manual: bool
    rubric: tuple = ()
    forbid: tuple = ()  # (module, qualified name, label)
    forbid_cache: bool = False
    tests: tuple = ()

    @property
    def watched(self) -> bool:
        """Whether the question's answer must not come from the package (it declares functions or the cache)."""
        return bool(self.forbid) or self.forbid_cache


@dataclass(frozen=True)
class Spec:
    assignment: str
    setup: str
    questions: tuple
    given: frozenset = field(default_factory=frozenset)
    skip: frozenset = field(default_factory=frozenset)
    marks: dict = field(default_factory=dict)
    preload: tuple = ()
    atlases: tuple = ()  # Params fields of bodies whose atlas the sandbox's cache must hold
    personal: tuple | None = None  # a personal build's: the references that depend on the student's body (names)
    values: dict = field(default_factory=dict)  # those references, for one student's body (filled by the grader)

    @property
    def targets(self) -> list:
        """Every declared function of the assignment, once, as ``[module, qualified name, label]``."""
        seen = {}
        for q in self.questions:
            for t in q.forbid:
                seen.setdefault(tuple(t), None)
        return [list(t) for t in seen]

    def question(self, name: str) -> Question:
        return next(q for q in self.questions if q.name == name)


def free_names(code: str) -> tuple:
    """Names a test reads but neither assigns nor gets from Python itself: the student's (and the set-up's)."""
    tree = ast.parse(code)
    loaded, stored = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            (loaded if isinstance(node.ctx, ast.Load) else stored).add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
            stored.add(node.name)
        elif isinstance(node, ast.alias):
            stored.add((node.asname or node.name).split(".")[0])
        elif isinstance(node, ast.arg):
            stored.add(node.arg)
    return tuple(sorted(loaded - stored - set(dir(builtins))))


def _need(ok: bool, path: Path, what: str) -> None:
    if not ok:
        raise ValueError(f"{path}: {what}")


def load(path) -> Spec:
    """Read and validate ``grading.json``."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{path}: missing (run `make course`)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a readable autograder ({type(exc).__name__})") from None
    _need(isinstance(data, dict) and data.get("format") == FORMAT, path, f"not in the format {FORMAT}")
    questions = []
    for q in data.get("questions", []):
        questions.append(_question(q, path))
    _need(bool(questions), path, "no questions")
    cells = data.get("cells", {})
    _need(isinstance(cells, dict), path, "cells must be a mapping")
    digests = [set(cells.get(k, [])) for k in ("given", "skip")]
    marks = cells.get("questions", {})
    _need(isinstance(marks, dict) and all(isinstance(v, str) for v in marks.values()), path, "bad question marks")
    setup = data.get("setup", "")
    _need(isinstance(setup, str), path, "setup must be code")
    try:
        compile(setup, "<setup>", "exec")
    except SyntaxError as exc:
        raise ValueError(f"{path}: the set-up does not parse ({exc.msg})") from None
    return Spec(
        assignment=str(data.get("assignment", "")),
        setup=setup,
        questions=tuple(questions),
        given=frozenset(digests[0]),
        skip=frozenset(digests[1]),
        marks=dict(marks),
        preload=tuple(str(m) for m in data.get("preload", [])),
        atlases=_atlases(data.get("atlases", []), path),
        personal=_personal(data["personal"], path) if "personal" in data else None,
    )


def _personal(names, path: Path) -> tuple:
    from .personal import REFERENCES  # start-up: only a personal build's autograder has them

    _need(isinstance(names, list) and all(isinstance(n, str) for n in names), path, "personal: a list of names")
    unknown = [n for n in names if n not in REFERENCES]
    _need(not unknown, path, f"personal: no personal reference {', '.join(unknown)}")
    return tuple(names)


def _atlases(bodies, path: Path) -> tuple:
    from ..model.params import Params  # start-up: the model, only to check the bodies

    out = []
    for b in bodies if isinstance(bodies, list) else [None]:
        _need(isinstance(b, dict), path, "atlases: a list of bodies (Params fields)")
        try:
            Params(**b)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: atlases: not a body ({exc})") from None
        out.append(tuple(sorted((str(k), float(v)) for k, v in b.items())))
    return tuple(out)


def _question(q, path: Path) -> Question:
    _need(isinstance(q, dict) and isinstance(q.get("name"), str), path, "a question without a name")
    name = q["name"]
    tests = []
    for t in q.get("tests", []):
        _need(isinstance(t, dict) and isinstance(t.get("code"), str), path, f"{name}: a test without code")
        try:
            names = free_names(t["code"])
        except SyntaxError as exc:
            raise ValueError(f"{path}: {name}: a test does not parse ({exc.msg})") from None
        gate = bool(t.get("gate"))
        ok = not gate or (t.get("hidden") and not t.get("points"))
        _need(ok, path, f"{name}: a gate is a hidden test of 0 points")
        tests.append(
            Test(
                t["code"],
                float(t.get("points", 0)),
                bool(t.get("hidden")),
                str(t.get("failure_message", "")),
                names,
                gate,
            )  # fmt: skip
        )
    forbid = tuple(tuple(str(x) for x in f) for f in q.get("forbid", []))
    _need(all(len(f) == 3 for f in forbid), path, f"{name}: forbid entries are [module, name, label]")
    manual = bool(q.get("manual"))
    points = float(q.get("points", 0))
    _need(all(t.hidden or t.points == 0 for t in tests), path, f"{name}: a public test has points (they run where "
          "the student's code could change them: only hidden tests may carry points)")  # fmt: skip
    if not manual:
        total = sum(t.points for t in tests)
        _need(abs(total - points) < 1e-9, path, f"{name}: its tests' points add up to {total:g}, not {points:g}")
    return Question(
        name=name,
        points=points,
        manual=manual,
        rubric=tuple(str(r) for r in q.get("rubric", [])),
        forbid=forbid,
        forbid_cache=bool(q.get("forbid_cache")),
        tests=tuple(tests),
    )
