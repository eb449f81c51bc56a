"""The autograder of one assignment (``_build/course/autograder/<name>/grading.json``), from its source.

``course/build.py`` calls :func:`write`. What goes in is described in
:mod:`quadgait.course.spec`; here is where each part comes from:

- the tests are the code cells between ``# BEGIN TESTS`` and ``# END TESTS``
  of each question, with their ``# BEGIN TEST CONFIG`` header, and every
  ``REF["name"]`` replaced by the value of ``name()`` in
  ``course/references.py``;
- ``forbid`` is the question's own declaration in its ``# BEGIN QUESTION``
  cell: the package functions its answer must not call, written as the
  student would (``qg.Params.leg_stiffness``, ``quadgait.engine.corrector.correct``),
  and resolved here to where they are defined; ``cache`` stands for the
  package's cache files. A question declares ``forbid: none`` with a
  ``why:`` when the package has nothing that answers it;
- the cells' digests come from the student notebook that ``otter assign``
  made: its code cells that are not answer cells are handed out (and
  Otter's own set-up and check cells are skipped), its question prompts
  (in order) say which question a cell belongs to; the public tests' texts
  count as handed out too (they run in the kernel);
- ``setup`` is the ``# COURSE`` cell's ``grader_setup`` (default: NumPy and
  the package);
- in a personal build (``course/build.py --personal``), a reference that
  depends on the student's body is written ``PERSONAL["name"]`` (the
  grader computes it) and listed in ``personal``, and a test with
  ``personal: true`` is a ``gate``.

:func:`check` fails for a question that asks for the student's own code and
declares nothing (its text says "do not use", "yourself", "not from the
package", or it asks to write a function the package has a function of the
same name for).
"""

from __future__ import annotations

import ast
import functools
import importlib
import json
import re

import yaml

from quadgait.course import monitor, spec

DEFAULT_SETUP = "import numpy as np\nimport quadgait as qg\n"
PRELOAD = ["numpy", "quadgait"]
REF = re.compile(r'REF\["(\w+)"\]')
PERSONAL = re.compile(r'PERSONAL\["(\w+)"\]')  # a personal build's references (quadgait.course.personal)
_OWN_WORDS = re.compile(r"do not use|yourself|not from the package|your own", re.I)


def _raw(cell, head: str) -> bool:
    return cell.cell_type == "raw" and cell.source.lstrip().startswith(head)


def _config(src: str) -> tuple[dict, str]:
    head, _, body = src.partition('""" # END TEST CONFIG')
    return yaml.safe_load(head.split('""" # BEGIN TEST CONFIG', 1)[1]) or {}, body.strip()


def questions(a) -> list[dict]:
    """Each question of the assignment: its configuration, its prompt's text and its tests (REF unreplaced)."""
    out, current, in_tests = [], None, False
    for c in a.cells:
        if _raw(c, "# BEGIN QUESTION"):
            current = {"config": yaml.safe_load(c.source.split("\n", 1)[1]) or {}, "prompt": None, "tests": []}
            out.append(current)
        elif _raw(c, "# BEGIN TESTS"):
            in_tests = True
        elif _raw(c, "# END TESTS"):
            in_tests = False
        elif current is not None and current["prompt"] is None and c.cell_type == "markdown":
            current["prompt"] = c.source
        elif in_tests and c.cell_type == "code" and "# BEGIN TEST CONFIG" in c.source:
            config, body = _config(c.source)
            current["tests"].append({"config": config, "code": body})
    return out


def resolve(name: str):
    """``qg.Params.leg_stiffness`` -> ``[module, qualified name, label]`` of the function it names."""
    parts = name.replace("qg.", "quadgait.", 1).split(".") if name.startswith("qg.") else name.split(".")
    if parts[0] != "quadgait":
        raise ValueError(f"forbid: {name!r} is not a function of the package (qg.X or quadgait.X)")
    obj, i = importlib.import_module("quadgait"), 1
    while i < len(parts):
        try:
            obj = importlib.import_module(".".join(parts[: i + 1]))
        except ModuleNotFoundError:
            obj = getattr(obj, parts[i], None)
        if obj is None:
            raise ValueError(f"forbid: {name!r} does not exist")
        i += 1
    if not callable(obj) or isinstance(obj, type) or type(obj).__name__ == "module":
        raise ValueError(f"forbid: {name!r} is not a function")
    return [obj.__module__, obj.__qualname__, name]


@functools.cache
def _thin_wrappers() -> dict:
    """``{name: [(module, qualified name), ...]}``: the package functions whose body is ``return name(...)``."""
    from pathlib import Path

    import quadgait

    out: dict = {}
    root = Path(quadgait.__file__).parent
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if "__pycache__" in parts:
            continue
        module = ".".join(["quadgait", *(parts[:-1] if parts[-1] == "__init__" else parts)])
        tree = ast.parse(path.read_text())
        for parent, prefix in [(tree, "")] + [(c, c.name + ".") for c in tree.body if isinstance(c, ast.ClassDef)]:
            for node in parent.body:
                if not isinstance(node, ast.FunctionDef):
                    continue
                body = [b for b in node.body if not (isinstance(b, ast.Expr) and isinstance(b.value, ast.Constant))]
                if len(body) == 1 and isinstance(body[0], ast.Return) and isinstance(body[0].value, ast.Call):
                    func = body[0].value.func
                    called = func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)
                    if called:
                        out.setdefault(called, []).append((module, prefix + node.name))
    return out


def with_wrappers(functions: list) -> list:
    """``functions`` and, again and again, the package functions that only call one of them (their thin wrappers:
    ``GaitProblem.label`` is ``return classify(...)``), which would hand out the same answer."""
    table, out, todo = _thin_wrappers(), list(functions), list(functions)
    while todo:
        module, qualname, label = todo.pop()
        for mod, qual in table.get(qualname.split(".")[-1], []):
            if not any(f[0] == mod and f[1] == qual for f in out):
                entry = [mod, qual, f"{mod}.{qual} (it calls {label})"]
                out.append(entry)
                todo.append(entry)
    return out


def forbidden(config: dict, where: str) -> tuple[list, bool]:
    """A question's declaration: ``(functions, cache)``; ``ValueError`` if it declares nothing."""
    value = config.get("forbid")
    if value is None:
        raise ValueError(f"{where}: no 'forbid:' (the package functions its answer must not call, or none)")
    if value == "none":
        if not str(config.get("why", "")).strip():
            raise ValueError(f"{where}: 'forbid: none' needs a 'why:' (why the package cannot answer it)")
        return [], False
    if not isinstance(value, list) or not value:
        raise ValueError(f"{where}: 'forbid:' must be a list of package functions (or none)")
    names = [str(v) for v in value]
    return with_wrappers([resolve(n) for n in names if n != "cache"]), "cache" in names


def check(a) -> None:
    """The build's rule: a question that asks for the student's own code declares what it must not call."""
    import quadgait as qg

    public = {n for n in dir(qg) if callable(getattr(qg, n, None))}
    for q in questions(a):
        cfg = q["config"]
        where = f"{a.path.name} {cfg.get('name')}"
        if cfg.get("manual"):
            continue
        functions, cache = forbidden(cfg, where)
        if functions or cache:
            continue
        asked = set(re.findall(r"`(\w+)\(", q["prompt"] or ""))
        if _OWN_WORDS.search(q["prompt"] or "") or asked & public:
            raise ValueError(f"{where}: asks for the student's own {', '.join(sorted(asked)) or 'work'} "
                             "but declares no package function (forbid:)")  # fmt: skip


def _otter_cells(nb):
    """Otter's own cells in a student notebook (its set-up and the ``grader.check`` calls)."""
    for c in nb.cells:
        if c.cell_type == "code" and (c.source.startswith("# Initialize Otter") or "grader.check" in c.source):
            yield c


def cell_digests(nb, names: list) -> dict:
    """The handed-out, skipped and question-prompt digests of the student notebook ``nb``."""
    skip = {monitor.digest(c.source) for c in _otter_cells(nb)}
    given = {
        monitor.digest(c.source)
        for c in nb.cells
        if c.cell_type == "code" and "otter_answer_cell" not in c.metadata.get("tags", []) and c.source.strip()
    } - skip
    prompts = [
        c for c in nb.cells
        if c.cell_type == "markdown" and c.metadata.get("deletable") is False
        and not c.source.lstrip().startswith("<!-- END QUESTION")
    ]  # fmt: skip
    if len(prompts) != len(names):
        raise ValueError(f"{len(prompts)} question prompts in the student notebook, {len(names)} questions")
    marks = {monitor.digest(c.source): n for c, n in zip(prompts, names, strict=True)}
    return {"given": sorted(given), "skip": sorted(skip), "questions": marks}


def _defined(source: str) -> set:
    """Names a cell binds (assignments, functions, classes, imports)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return set()
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            out.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
    return out


def check_given_cells(a, student_nb) -> None:
    """Where a question must not read the cache files: no handed-out cell runs the student's code.

    The cache is watched from outside, and what a handed-out cell opens is not the student's; a handed-out
    cell that called a student's function would hand that function the handed-out cell's freedom.
    """
    answers = [c for c in student_nb.cells if "otter_answer_cell" in c.metadata.get("tags", [])]
    theirs = set().union(*(_defined(c.source) for c in answers if c.cell_type == "code"))
    for c in student_nb.cells:
        if c.cell_type != "code" or any(c is x for x in answers) or c.source.startswith("# Initialize Otter"):
            continue
        try:
            used = {n.id for n in ast.walk(ast.parse(c.source)) if isinstance(n, ast.Name)}
        except SyntaxError:
            continue
        if used & theirs:
            raise ValueError(f"{a.name}: a handed-out cell uses the student's {', '.join(sorted(used & theirs))}, "
                             "and a question forbids the cache files")  # fmt: skip


def grading(a, refs: dict, student_nb) -> dict:
    """The autograder of ``a`` as a dict (the content of ``grading.json``)."""
    qs, out, public = questions(a), [], set()
    for q in qs:
        cfg = q["config"]
        functions, cache = ([], False) if cfg.get("manual") else forbidden(cfg, f"{a.path.name} {cfg['name']}")
        tests = []
        for t in q["tests"]:
            code = REF.sub(lambda m: repr(refs[m.group(1)]), t["code"])
            hidden = bool(t["config"].get("hidden", False))
            if not hidden:
                public.add(monitor.digest(code))
            tests.append({"code": code, "hidden": hidden, "points": t["config"].get("points", 0),
                          "failure_message": str(t["config"].get("failure_message", ""))})  # fmt: skip
            if t["config"].get("personal"):  # a personal build's check of the student's own numbers
                tests[-1]["gate"] = True
        rubric = next((x.rubric for x in a.questions if x.name == cfg["name"]), [])
        out.append({"name": cfg["name"], "points": cfg["points"], "manual": bool(cfg.get("manual")),
                    "rubric": rubric, "forbid": functions, "forbid_cache": cache, "tests": tests})  # fmt: skip
    if any(q["forbid_cache"] for q in out):
        check_given_cells(a, student_nb)
    cells = cell_digests(student_nb, [q["config"]["name"] for q in qs])
    cells["given"] = sorted(set(cells["given"]) | public)
    preload = list(dict.fromkeys(PRELOAD + [f[0] for q in out for f in q["forbid"]]))
    setup = a.info.get("grader_setup", DEFAULT_SETUP)
    atlases = [dict(b) for b in a.info.get("atlases", [])]
    data = {"format": spec.FORMAT, "assignment": a.name, "setup": setup, "questions": out, "cells": cells,
            "preload": preload, "atlases": atlases}  # fmt: skip
    personal = sorted({n for q in out for t in q["tests"] for n in PERSONAL.findall(t["code"])})
    return data | ({"personal": personal} if personal else {})


def write(a, refs: dict, student_nb, folder) -> None:
    """Write ``grading.json`` (validated by loading it back) and ``questions.json`` into ``folder``."""
    save(grading(a, refs, student_nb), folder)


def save(data: dict, folder) -> None:
    """Write the autograder ``data`` (:func:`grading`'s) into ``folder``: ``grading.json``, validated by loading it
    back, and ``questions.json``."""
    (folder / spec.FILE).write_text(json.dumps(data, indent=1))
    spec.load(folder / spec.FILE)
    questions_ = {q["name"]: {"points": q["points"], "manual": q["manual"], "rubric": q["rubric"]}
                  for q in data["questions"]}  # fmt: skip
    (folder / "questions.json").write_text(json.dumps(questions_, indent=1))


# ------------------------------------------------------------------------------- tolerances of references


def _tolerance(test: ast.AST, want: dict) -> dict:
    """``{reference: tolerance}`` from comparisons ``abs(x - R) < tol``, ``x == R`` and ``allclose(..., atol=)``."""
    out = {}
    for node in ast.walk(test):
        if isinstance(node, ast.Compare) and len(node.ops) == 1:
            left, right = node.left, node.comparators[0]
            if isinstance(node.ops[0], (ast.Lt, ast.LtE)) and isinstance(right, ast.Constant):
                if isinstance(left, ast.Call) and getattr(left.func, "id", "") == "abs" and left.args:
                    arg = left.args[0]
                    if isinstance(arg, ast.BinOp) and isinstance(arg.op, ast.Sub):
                        for side in (arg.left, arg.right):
                            name = _ref_name(side, want)
                            if name:
                                out[name] = float(right.value)
                        ratio = arg.left  # abs(x / want - 1) < tol: relative
                        if isinstance(ratio, ast.BinOp) and isinstance(ratio.op, ast.Div):
                            name = _ref_name(ratio.right, want)
                            if name:
                                out[name] = ("relative", float(right.value))
            elif isinstance(node.ops[0], ast.Eq):
                for side in (left, right):
                    name = _ref_name(side, want)
                    if name:
                        out[name] = 0.0
    return out


def _ref_name(node, want: dict):
    if isinstance(node, ast.Name) and node.id in want:
        return want[node.id]
    if isinstance(node, ast.Subscript) and getattr(node.value, "id", "") == "REF":
        key = node.slice
        return key.value if isinstance(key, ast.Constant) else None
    return None


def tolerances(a) -> dict:
    """``{reference name: tolerance}`` of every hidden test of ``a`` that compares a value with a reference."""
    out = {}
    for q in questions(a):
        for t in q["tests"]:
            tree = ast.parse(t["code"])
            want = {}
            for node in ast.walk(tree):  # want = REF["name"]
                if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
                    name = _ref_name(node.value, {})
                    if name:
                        want[node.targets[0].id] = name
            for name, tol in _tolerance(tree, want).items():
                old = out.get(name, 0.0)
                out[name] = tol if isinstance(tol, tuple) or isinstance(old, tuple) else max(old, tol)
    return out
