"""Grading one submission: its cells in a sandboxed kernel, its tests in the grader, its verdicts.

:func:`grade_submission` runs the notebook's code cells one at a time, each
with its own time limit, in a kernel armed by the monitor. A cell that
ignores the interrupt, or a kernel that ends (``os._exit`` in a cell, a
crash), costs that cell only: a new kernel runs the cells before it again
and goes on after it, at most :data:`MAX_RESTARTS` times. Then each
question's tests run here, in the grader: the names a test reads that are
the student's are fetched from the kernel as plain data, and a student's
function is a stand-in whose calls the kernel answers (:class:`Student`).
What decides a test is this process's comparison, which no student code
reaches.

A question that declares package functions its answer must not call
scores zero when the monitor saw one called by the student's code, when
the static reading (:mod:`.scan`) found a construct that could hide such a
call, when the notebook tried to start a process or to get behind the
monitor, or (``forbid_cache``) when the package's cache files were opened
while the student's code ran.
"""

from __future__ import annotations

import json
import shutil
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import monitor, scan, seccomp, watch
from .kernel import Kernel, KernelGone, Outcome
from .sandbox import Launcher, new_paths
from .spec import Question, Spec, Test

#: New kernels a submission may cost (after a cell that ended its kernel), before the rest is not run.
MAX_RESTARTS = 4
#: Memory, file size and open files of a kernel.
LIMITS = {"as": 6 << 30, "fsize": 256 << 20, "nofile": 1024}
_MISSING = object()
_LIVE: set = set()  # the sessions grading now (their kernels are ended if the grading is interrupted)
_LIVE_LOCK = threading.Lock()


def kill_all() -> None:
    """End the kernel of every submission being graded (an interrupted grading)."""
    with _LIVE_LOCK:
        live = list(_LIVE)
    for session in live:
        session.stopped = True
        if session.kernel is not None:
            session.kernel.kill()


@dataclass
class Options:
    launcher: Launcher
    warm: Path
    root: Path
    timeout: float = 60.0

    @property
    def notebook_limit(self) -> float:
        """Seconds all of a notebook's cells may take together, runs again included."""
        return max(600.0, 10 * self.timeout)


@dataclass
class Cell:
    index: int  # position in the notebook (0-based)
    source: str
    kind: str  # "own", "given" or "skip"
    question: str | None
    digest: str
    outcome: Outcome | None = None

    @property
    def digests(self) -> set:
        """The digests of its text as written and as IPython compiles it (``%`` and ``!`` lines made calls)."""
        return {self.digest, monitor.digest(scan.transformed(self.source))}


class StudentError(Exception):
    """A student's function raised (or could not answer); its text goes into public tests' feedback only."""


class Student:
    """A student's function, called in the kernel: arguments and result cross as plain data."""

    def __init__(self, session: Session, name: str):
        self._session, self._name = session, name

    def __call__(self, *args, **kwargs):
        reply = self._session.ask({"op": "call", "name": self._name, "args": list(args), "kwargs": kwargs})
        if "error" in reply:
            ename, evalue = (list(reply["error"]) + ["", ""])[:2]
            raise StudentError(f"{self._name}(...) raised {ename}: {evalue}"[:300])
        return reply.get("value")

    def __repr__(self):
        return f"<the student's {self._name}>"


@dataclass(eq=False)
class Session:
    """The kernel of one submission, started again with the cells that ran when it ends."""

    spec: Spec
    opts: Options
    cells: list
    kernel: Kernel | None = None
    history: list = field(default_factory=list)  # cells whose effect the kernel holds, in order
    restarts: int = 0
    spent: float = 0.0
    notes: list = field(default_factory=list)
    tampered: list = field(default_factory=list)
    records: list = field(default_factory=list)
    cache_reads: list = field(default_factory=list)

    def __post_init__(self):
        self.stopped = False
        self.paths = new_paths(self.opts.root, self.opts.warm, "nb")
        self.atlas_watch = watch.watch(self.paths.atlas, watch.IN_OPEN)
        with _LIVE_LOCK:
            _LIVE.add(self)

    def config(self) -> dict:
        from .sandbox import HOME, RUN, package_dir, read_only_roots  # start-up: with the rest of the sandbox

        isolated = self.opts.launcher.isolated
        return {
            "package": str(package_dir()),
            "targets": self.spec.targets,
            "given": sorted(self.spec.given),
            "cells": sorted({d for c in self.cells for d in c.digests}),
            "roots": [str(r) for r in read_only_roots()],
            "writable": [HOME, "/tmp", RUN] if isolated else [str(self.paths.home), str(self.paths.ipc)],
            "preload": list(self.spec.preload),
            "limits": LIMITS,
            "seccomp": seccomp.supported(),  # Linux on x86-64 or AArch64 (a sandbox needs it; --no-sandbox may not)
        }

    def _retire(self) -> None:
        if self.kernel is not None:
            self.records += self.kernel.records
            self.tampered += self.kernel.tampered
            self.kernel.close()
            self.kernel = None

    def close(self) -> None:
        with _LIVE_LOCK:
            _LIVE.discard(self)
        self._retire()
        self.atlas_watch.close()
        shutil.rmtree(self.paths.ipc.parent, ignore_errors=True)  # this submission's folders: nothing of it is kept

    def _opened_cache(self, where: str | None) -> None:
        names = [n for mask, n in self.atlas_watch.events() if n.endswith(".npz")]
        if names and where is not None:
            self.cache_reads.append(where)

    def up(self) -> Kernel:
        """The live kernel: a new one, with the history run again, if the last one ended."""
        while self.kernel is None or not self.kernel.alive:
            self._retire()
            if self.stopped:
                raise KernelGone("the grading was interrupted")
            if self.restarts > MAX_RESTARTS:
                raise KernelGone(f"the kernel ended {self.restarts} times")
            self.kernel = Kernel(self.opts.launcher, self.paths, self.config())
            try:
                self.kernel.start()
            except KernelGone:
                self.restarts += 1
                continue
            self._opened_cache(None)  # what starting the kernel opened is not the student's
            for cell in list(self.history):
                out = self._run(cell)
                if out.status in ("killed", "died"):  # it ended the kernel this time: it is dropped
                    self.history.remove(cell)
                    self.restarts += 1
                    break
        return self.kernel

    def _run(self, cell: Cell) -> Outcome:
        out = self.kernel.run(cell.source, self.opts.timeout)
        self.spent += out.seconds
        self._opened_cache(_place(cell) if cell.kind == "own" else None)
        return out

    def run_cells(self) -> None:
        for cell in self.cells:
            if cell.kind == "skip":
                continue
            if self.spent > self.opts.notebook_limit:
                self.notes.append(f"the cells took more than {self.opts.notebook_limit:g} s in all: "
                                  f"{_place(cell)} and the ones after it were not run")  # fmt: skip
                return
            try:
                self.up()
            except KernelGone as exc:
                self.notes.append(f"{_place(cell)} and the ones after it were not run ({exc})")
                return
            cell.outcome = out = self._run(cell)
            if out.status in ("killed", "died"):
                self.restarts += 1
                what = "ignored the interrupt" if out.status == "killed" else "ended the kernel"
                self.notes.append(f"{_place(cell)} {what}; the cells before it were run again in a new kernel")
            elif out.status != "timeout":  # an interrupted cell is not run again
                self.history.append(cell)

    def ask(self, request: dict) -> dict:
        if self.spent > self.opts.notebook_limit:
            return {"error": ["TimeoutError", f"the notebook's {self.opts.notebook_limit:g} s are spent"]}
        start = time.monotonic()
        try:
            kernel = self.up()
            reply = kernel.ask(request, self.opts.timeout)
        except KernelGone as exc:
            self.restarts += 1
            reply = {"error": ["KernelGone", str(exc)]}
        self.spent += time.monotonic() - start
        return reply

    def student_eval(self, expr: str, **data):
        """The grader's expression ``expr``, evaluated among the student's names and ``data`` (plain data)."""
        reply = self.ask({"op": "eval", "expr": expr, "data": data})
        if "error" in reply:
            ename, evalue = (list(reply["error"]) + ["", ""])[:2]
            raise StudentError(f"{ename}: {evalue}"[:300])
        return reply.get("value")

    def fetch(self, name: str):
        reply = self.ask({"op": "get", "name": name})
        if reply.get("missing") or "error" in reply:
            return _MISSING
        if reply.get("callable"):
            return Student(self, name)
        return reply.get("value")


def public_test_name(question: str, i: int) -> str:
    """The file name a public test is compiled under in the kernel (its text is trusted, as a handed-out cell's)."""
    return f"<public test {question}.{i}>"


def _place(cell: Cell) -> str:
    return f"cell {cell.index + 1}" + (f" (question {cell.question})" if cell.question else "")


def cell_source(cell) -> str | None:
    """A notebook cell's source as one string (nbformat allows a string or a list of lines), or ``None`` if the
    cell or its source is not what nbformat allows."""
    if not isinstance(cell, dict):
        return None
    source = cell.get("source", "")
    if isinstance(source, list) and all(isinstance(line, str) for line in source):
        source = "".join(source)
    return source if isinstance(source, str) else None


def read_cells(nb: dict, spec: Spec) -> list[Cell]:
    """The notebook's code cells, each with its kind (the student's own, handed out, or Otter's) and question."""
    cells, question = [], None
    for i, c in enumerate(nb.get("cells", [])):
        source = cell_source(c)
        if source is None:
            continue
        d = monitor.digest(source)
        if c.get("cell_type") == "markdown" and d in spec.marks:
            question = spec.marks[d]
        if c.get("cell_type") != "code" or not source.strip():
            continue
        kind = "skip" if d in spec.skip else "given" if d in spec.given else "own"
        cells.append(Cell(i, source, kind, question, d))
    return cells


# ------------------------------------------------------------------------------------------- tests

_SETUPS: dict = {}
_SETUP_LOCK = threading.Lock()


def setup_namespace(spec: Spec) -> dict:
    """The names the assignment's tests use besides the student's, made once per assignment (in the grader)."""
    with _SETUP_LOCK:
        if spec.assignment not in _SETUPS:
            ns: dict = {"__name__": "__grader__"}
            exec(compile(spec.setup, f"<set-up of {spec.assignment}>", "exec"), ns)  # the instructor's code
            _SETUPS[spec.assignment] = ns
        return _SETUPS[spec.assignment]


def run_test(test: Test, session: Session, setup: dict, name: str = "<public test>") -> tuple[bool, str]:
    """Whether ``test`` passes, and (when it does not) the error, for a public test's feedback.

    A hidden test runs here, in the grader, on the student's names fetched as plain data. A public test
    (no points: the student has it, and it decides nothing) runs in the kernel, as in the student's notebook.
    """
    if not test.hidden:
        reply = session.ask({"op": "exec", "code": test.code, "name": name})
        if "error" in reply:
            ename, evalue = (list(reply["error"]) + ["", ""])[:2]
            return False, f"{ename}: {evalue}" if evalue else str(ename)
        return True, ""
    ns = dict(setup)
    ns["student_eval"], ns["close"] = session.student_eval, close
    for free in test.free_names:
        if free not in ns:
            value = session.fetch(free)
            if value is not _MISSING:
                ns[free] = value
    try:
        exec(test.compiled, ns)
    except StudentError as exc:
        return False, str(exc)
    except NameError as exc:
        return False, f"{exc.name or 'a name'} is not defined"
    except Exception as exc:  # noqa: BLE001 - any failure of a test is a failed test
        return False, f"{type(exc).__name__}: {str(exc)[:200]}" if str(exc) else type(exc).__name__
    return True, ""


def close(got, want, atol: float) -> bool:
    """For hidden tests: whether the student's ``got`` has the shape of ``want`` and is within ``atol`` of it."""
    import numpy as np  # start-up: the tests' NumPy

    try:
        return np.shape(got) == np.shape(want) and bool(np.allclose(got, want, rtol=0, atol=atol))
    except (TypeError, ValueError):
        return False


def score_question(q: Question, session: Session, setup: dict) -> dict:
    if q.manual:
        return {"points": None, "max": q.points, "manual": True, "feedback": ["graded by hand"]}
    points, lines, shut = 0.0, [], False
    for i, test in enumerate(q.tests):
        ok, error = run_test(test, session, setup, public_test_name(q.name, i))
        session._opened_cache(f"the tests of {q.name}")
        if ok:
            points += test.points
        elif test.gate:  # the numbers of another body than the student's: the question scores zero
            shut = True
            lines.insert(0, f"Zero for this question: {test.failure_message or 'its numbers are not of your body'}")
        elif test.hidden:  # its message is the author's, never the test's own (it may hold a reference)
            lines.append(test.failure_message or "a hidden test failed")
        else:
            lines.append(" ".join([test.failure_message or "a public test failed", f"({error})" if error else ""]))
    return {"points": 0.0 if shut else points, "max": q.points, "manual": False,
            "feedback": lines or ["all tests passed"]}  # fmt: skip


# ---------------------------------------------------------------------------------------- verdicts


def violations(q: Question, session: Session, findings: list, cells: list) -> list[str]:
    """Why ``q`` scores zero: what the student's code did that the question does not allow."""
    if not q.watched:
        return []
    out = []
    labels = {f[2] for f in q.forbid}
    by_digest = {c.digest: c for c in cells}
    for rec in session.records:
        if rec[0] == "call" and len(rec) >= 4 and rec[1] in labels:
            cell = by_digest.get(rec[2])
            where = (
                f"{_place(cell)}, line {rec[3]},"
                if cell
                else f"code in {rec[2]}"
                if rec[2].startswith("/")
                else "your code"
            )
            out.append(f"{where} calls {rec[1]}, which this question asks you to write yourself")
    if q.forbid_cache:
        out += [f"{where} reads the package's cached atlas, which this question's answer must not use"
                for where in dict.fromkeys(session.cache_reads)]  # fmt: skip
    out += [f"{f}, which could hide a call of the package from the grader" for f in findings]
    for rec in session.records:
        if rec[0] == "process":
            out.append(f"the notebook tried to start a process ({rec[1]}: {rec[2]}); a graded notebook may not")
        elif rec[0] == "tamper":
            detail = f" ({rec[2]})" if rec[2] else ""
            out.append(f"the notebook {rec[1]}{detail}, which a graded notebook may not")
    out += [f"the notebook {t}" for t in session.tampered]
    return list(dict.fromkeys(out))


def grade_submission(nb: dict, spec: Spec, opts: Options) -> dict:
    """Grade one notebook (its JSON); the result has ``status`` and, per question, points and feedback."""
    cells = read_cells(nb, spec)
    findings = scan.scan([(c.index, c.source) for c in cells if c.kind == "own"])
    session = Session(spec, opts, cells)
    started = time.monotonic()
    try:
        session.run_cells()
        setup = setup_namespace(spec)
        if spec.personal:  # the references of the student's own body, computed by the grader (never the student)
            setup = {**setup, "PERSONAL": dict(spec.values)}
        questions = {q.name: score_question(q, session, setup) for q in spec.questions}
        session._retire()
        for q in spec.questions:
            why = violations(q, session, findings, cells)
            if why and not q.manual:
                got = questions[q.name]
                got["points"] = 0
                got["feedback"] = [f"Zero for this question: {w}." for w in why] + [
                    line for line in got["feedback"] if line != "all tests passed"
                ]
    finally:
        session.close()
    return {
        "assignment": spec.assignment,
        "status": _status(cells, session),
        "questions": questions,
        "seconds": round(time.monotonic() - started, 2),
        "executed": executed(nb, cells),
    }


def executed(nb: dict, cells: list) -> dict:
    """The notebook ``nb`` as the grader ran it: each code cell with the outputs it showed in the grading (none
    for a cell that did not run), never those the notebook came with (the student could have written them)."""
    out = dict(nb)
    out["cells"] = [dict(c) if isinstance(c, dict) else c for c in nb.get("cells", [])]
    for c in out["cells"]:
        if isinstance(c, dict) and c.get("cell_type") == "code":
            c["outputs"], c["execution_count"] = [], None
        elif isinstance(c, dict):
            c.pop("outputs", None)
    for cell in cells:
        if cell.outcome is not None:
            out["cells"][cell.index]["outputs"] = list(cell.outcome.outputs)
    return out


def _status(cells: list, session: Session) -> str:
    notes = []
    for c in cells:
        o = c.outcome
        if o is None or o.status == "ok":
            continue
        if o.status == "timeout":
            notes.append(f"{_place(c)} was stopped after its {o.seconds:.0f} s")
        elif o.status == "error" and o.ename in ("SyntaxError", "IndentationError", "TabError"):
            line = f" (line {o.line})" if o.line else ""
            notes.append(f"{_place(c)} has a syntax error{line}")
    errors = [c for c in cells if c.outcome is not None and c.outcome.status == "error"
              and c.outcome.ename not in ("SyntaxError", "IndentationError", "TabError")]  # fmt: skip
    if errors:
        notes.append(f"{len(errors)} cell(s) raised an error (first: {_place(errors[0])}, {errors[0].outcome.ename})")
    notes += session.notes
    if session.tampered:
        notes.append("; ".join(f"the notebook {t}" for t in dict.fromkeys(session.tampered)))
    return "graded" + "".join(f"; {n}" for n in notes)


def load_notebook(path: Path) -> dict:
    """A notebook's JSON (``ValueError`` in one line if it is not one)."""
    try:
        nb = json.loads(Path(path).read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"not a readable notebook ({type(exc).__name__})") from None
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        raise ValueError("not a notebook (no list of cells)")
    return nb
