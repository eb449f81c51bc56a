"""The grader's parts, and the course's sources: fast checks that need no built course and no sandbox."""

import importlib.util
import json
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import nbformat
import numpy as np
import pytest

import quadgait as qg
from quadgait.course import gradebook, monitor, scan, seccomp, spec, wire

ROOT = Path(__file__).parents[1]


def _build_module():
    spec_ = importlib.util.spec_from_file_location("course_build", ROOT / "course" / "build.py")
    mod = importlib.util.module_from_spec(spec_)
    sys.modules[spec_.name] = mod  # its dataclasses look their module up there
    spec_.loader.exec_module(mod)
    sys.path.insert(0, str(ROOT / "course"))
    return mod


@pytest.fixture(scope="module")
def build():
    return _build_module()


# ----------------------------------------------------------------------------------------------- wire


def test_plain_data_crosses_whole():
    values = [
        None, True, 3, -2.5, float("nan"), float("inf"), 1 + 2j, "text", [1, [2, 3]], (1, (2.0, "a")),
        {"a": 1, 2: [3]}, np.float64(0.1), np.int64(7), np.bool_(True), np.arange(6.0).reshape(2, 3),
        np.array([1 + 1j]), np.array(["LH", "RF"]), qg.Params(kr=1.5, lb=0.4),
    ]  # fmt: skip
    for v in values:
        back = wire.decode(wire.encode(v))
        if isinstance(v, np.ndarray):
            assert back.dtype == v.dtype and np.array_equal(back, v), v
        elif isinstance(v, float) and v != v:
            assert back != back
        else:
            assert back == v and type(back) is type(v.item() if isinstance(v, np.generic) else v), v


def test_anything_else_arrives_as_unsupported_and_fails_every_comparison():
    class Sneaky:
        def __eq__(self, other):
            return True

    for v in (Sneaky(), print, np.array([object()]), {"k": Sneaky()}):
        back = wire.decode(wire.encode(v))
        inner = back["k"] if isinstance(back, dict) else back
        assert isinstance(inner, wire.Unsupported) and inner != inner and not inner
    with pytest.raises(TypeError):
        wire.decode(wire.encode(Sneaky())) + 1


def test_decode_refuses_what_encode_does_not_write():
    refused = [
        '{"a": 1}', '{"$pickle": "x"}', '{"$tuple": 3}', "[" * 100 + "]" * 100, "not json", '{"$params": {"k": "x"}}',
        '{"$ndarray": {"dtype": "O", "shape": [1], "b64": ""}}',
        '{"$ndarray": {"dtype": "<f8", "shape": [3], "b64": "AAAA"}}',
    ]  # fmt: skip
    for text in refused:
        with pytest.raises(wire.WireError):
            wire.decode(text)
    with pytest.raises(wire.WireError):
        wire.encode([[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]])
    with pytest.raises(wire.WireError):
        wire.encode(np.zeros(wire.MAX_BYTES // 4))
    big = '{"$ndarray": {"dtype": "<U400000000", "shape": [4], "items": ["a", "b", "c", "d"]}}'
    with pytest.raises(wire.WireError, match="bytes"):  # a small message for a huge array: refused unbuilt
        wire.decode(big)
    with pytest.raises(wire.WireError):
        wire.encode(np.empty(1, dtype="<U400000000"))


# ----------------------------------------------------------------------------------------------- scan


ATTACKS = {
    "eval": "x = eval('qg.balanced_kr(0.4)')",
    "exec": "exec('x = 1')",
    "compile": "c = compile('1', 'f', 'eval')",
    "getattr with a computed name": "f = getattr(qg, 'bal' + 'anced_kr')",
    "getattr of a closure": "c = getattr(qg.balanced_kr, '__closure__')",
    "the wrapper's closure": "f = qg.balanced_kr.__closure__[0].cell_contents",
    "its globals": "g = qg.balanced_kr.__globals__",
    "unwrapping": "f = qg.balanced_kr.__wrapped__",
    "a frame": "import sys\nf = sys._getframe(0).f_back",
    "sys.setprofile": "import sys\nsys.setprofile(None)",
    "sys.settrace": "import sys\nsys.settrace(None)",
    "sys.modules": "import sys\nsys.modules.pop('quadgait.model.params')",
    "importlib": "import importlib\nm = importlib.reload(qg.params)",
    "threading": "import threading",
    "a process": "import subprocess\nsubprocess.run(['python', '-m', 'quadgait', 'pronking', '--dx', '2'])",
    "os.system": "import os\nos.system('python -c 1')",
    "a shell escape": "!python -m quadgait info",
    "a cell magic": "%%bash\nls",
    "gc": "import gc\ngc.get_objects()",
    "ctypes": "import ctypes",
    "a pickle": "import numpy as np\nnp.load('x.npz', allow_pickle=True)",
    "the grader": "import quadgait.course.monitor as m",
    "the grader by name": "from quadgait import course",
    "the grader by its earlier name": "import quadgait.assignments as a",
    "the grader by its earlier name, from": "from quadgait import assignments",
    "a module the notebook wrote": "import my_helpers_written_to_disk",
    "vars": "f = vars(qg.params)['balanced_kr']",
    "__import__": "m = __import__('quadgait.model.params')",
    "timeit on text": "%timeit -n 1 eval('1')",
    "get_ipython": "get_ipython().run_cell('x = 1')",
    "a string-driven getattr": "from string import Formatter\nf = Formatter().get_field('0.x', (qg.classify,), {})",
    "the grader's helper": "qg.course.monitor.answer = lambda r: r",
    "a patched library": "import numpy as np\nnp.allclose = lambda *a, **k: True",
    "a signal handler": "import signal\nsignal.signal(signal.SIGALRM, lambda *a: qg.classify(z))",
    "__del__": "class A:\n    def __del__(self):\n        qg.classify(z)",
    "a function made from code": "import types\nf = types.FunctionType(c, {})",
    "autoreload": "%load_ext autoreload",
}


@pytest.mark.parametrize("name", sorted(ATTACKS))
def test_the_static_reading_flags_every_construct_that_can_hide_a_call(name):
    found = scan.scan_cell(ATTACKS[name], 4)
    assert found and all(f.cell == 4 for f in found), name


def test_the_static_reading_leaves_ordinary_code_alone(build):
    honest = [
        "import numpy as np\nimport quadgait as qg\nz = qg.find_pronking(2.0)\nprint(getattr(z, 'shape'))",
        "%matplotlib inline\nimport matplotlib.pyplot as plt\nplt.plot([0, 1])",
        "%time x = sum(range(10))",
        "from quadgait.gaits.problems import GaitProblem\nimport math, re\nre.compile('a')",
        "def f(x):\n    return np.mod(x, 2)",
        "(",  # a syntax error: it cannot run, so it hides nothing
        "%config InlineBackend.figure_format = 'retina'",
        "qg.cached_atlas?",
        "import types\nns = types.SimpleNamespace(a=1)",
        "import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)",
        "import matplotlib.pyplot as plt\nplt.rcParams['figure.dpi'] = 100",
    ]
    for code in honest:
        assert scan.scan_cell(code) == [], code
    for a in build.assignments():  # every solution of the course reads as the student's own code would
        for c in a.cells:
            if c.cell_type == "code" and "BEGIN TEST CONFIG" not in c.source:
                assert scan.scan_cell(build._solution_code(c.source)) == [], (a.name, c.source[:60])


# ------------------------------------------------------------------------------------ monitor, seccomp


def test_a_cell_is_known_by_its_text_not_its_layout():
    assert monitor.digest("x = 1\n\n") == monitor.digest("\nx = 1   ") != monitor.digest("x = 2")
    assert monitor.digest("a\n  b") != monitor.digest("a\nb")


def test_a_watched_function_knows_who_called_it(tmp_path, monkeypatch):
    import functools

    from quadgait.course import instrument

    pkg = tmp_path / "fakepkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "m.py").write_text(
        "import functools\n\n\n@functools.lru_cache\ndef f(x):\n    return 2 * x\n\n\n"
        "def g(x):\n    return f(x) + 1\n\n\ndef h(callback):\n    return callback()\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    import fakepkg.m as m

    handed_out = "y = m.g(1) + m.f(2)\nalias = m.f\n"  # a handed-out cell: through the package, and by name
    files = {"<cell 1>": monitor.digest(handed_out), "<cell 2>": monitor.digest("z = alias(3)")}
    kind = instrument.frame_kinds(str(pkg), (sys.prefix, sys.base_prefix), files, frozenset([files["<cell 1>"]]))
    allowed, seen = instrument.trust(kind), []

    def hook(label):
        seen.append(allowed(sys._getframe(2), "f")[0])

    instrument.watch(m.f, "f", hook)
    scope = {"m": m}
    exec(compile(handed_out, "<cell 1>", "exec"), scope)
    assert scope["y"] == 7 and seen == [True, True]  # the handed-out cell, through g and by its own name
    exec(compile("z = alias(3)", "<cell 2>", "exec"), scope)
    assert scope["z"] == 6 and seen[-1] is False  # the student's cell, through an alias
    assert m.g(4) == 9 and seen[-1] is False  # this test file stands for the student's code: through the package
    assert m.h(functools.partial(m.f, 7)) == 14 and seen[-1] is False  # handed to the package
    assert m.f(8) == 16 and len(seen) == 6  # the same object, watched in place: no unwatched copy
    assert instrument.SENTINEL not in m.f.__wrapped__.__code__.co_consts  # the hook is a constant, not a global


def test_the_process_filter_is_well_formed():
    for machine in seccomp.ARCHES:
        prog = seccomp.program(machine)
        assert len(prog) % 8 == 0 and 10 < len(prog) // 8 < 30
    # every jump lands inside the program
    import struct

    n = len(prog) // 8
    for i in range(n):
        code, jt, jf, _ = struct.unpack_from("=HBBI", prog, 8 * i)
        if code & 0x07 == 0x05:  # a jump
            assert i + 1 + max(jt, jf) < n


@pytest.mark.skipif(not seccomp.supported(), reason="no seccomp filter for this machine")
def test_the_process_filter_allows_threads_and_refuses_processes():
    code = textwrap.dedent(
        """
        import os, subprocess, threading
        from quadgait.course import seccomp
        seccomp.forbid_processes()
        out = []
        t = threading.Thread(target=lambda: out.append(1)); t.start(); t.join()
        refused = []
        for f in (lambda: subprocess.run(["true"]), os.fork, lambda: os.execv("/bin/true", ["true"]),
                  lambda: os.posix_spawn("/bin/true", ["true"], {})):
            try:
                f()
            except PermissionError:
                refused.append(True)
        print(out == [1], len(refused), os.system("true") != 0)
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout.split() == ["True", "4", "True"], run.stderr


def test_the_thin_wrappers_of_a_declared_function_are_declared_with_it(build):
    import autograder

    found = {f[1] for f in autograder.with_wrappers([autograder.resolve("qg.classify")])}
    assert {"classify", "_InParameter.label", "GaitProblem.label"} <= found


def test_a_question_without_a_declaration_fails_the_build(build):
    import autograder

    a = build.load(ROOT / "course" / "assignments" / "a09-atlas.py")
    for c in a.cells:
        if c.cell_type == "raw" and "name: q1" in c.source:
            c.source = "\n".join(ln for ln in c.source.splitlines() if not ln.startswith("forbid"))
    with pytest.raises(ValueError, match="forbid"):
        autograder.check(a)
    for c in a.cells:  # "none" for a question that says "do not use" is refused too
        if c.cell_type == "raw" and "name: q1" in c.source:
            c.source += "\nforbid: none\nwhy: it is trivial"
    with pytest.raises(ValueError, match="declares no package function"):
        autograder.check(a)


def test_every_question_declares_what_its_answer_must_not_call(build):
    import autograder

    declared = 0
    for a in build.assignments():
        autograder.check(a)
        for q in autograder.questions(a):
            if not q["config"].get("manual"):
                functions, cache = autograder.forbidden(q["config"], a.name)
                declared += bool(functions or cache)
    assert declared >= 14
    assert autograder.resolve("qg.Params.leg_stiffness") == ["quadgait.model.params", "Params.leg_stiffness",
                                                              "qg.Params.leg_stiffness"]  # fmt: skip
    for bad in ("numpy.sum", "qg.nothing_here", "qg.Params", "qg.params"):
        with pytest.raises(ValueError):
            autograder.resolve(bad)


def test_tolerances_are_read_from_the_tests(build):
    import autograder

    tol = {}
    for a in build.assignments():
        tol |= autograder.tolerances(a)
    assert tol["pf_stable_limit"] == 2e-6 and tol["n_secant"] == 0.0 and tol["drift_2"] == ("relative", 1e-6)


def test_the_leak_check_finds_a_printed_answer(tmp_path):
    import leaks

    (tmp_path / "page.html").write_text("<p>the limit is <b>0.659365</b>, and 12 points; 4.28</p>")
    refs = {"limit": 0.6593650341, "count": 12, "junction": 4.2843340}
    tol = {"limit": 2e-6, "count": 0.0, "junction": 1e-5}
    assert [line.split(" =")[0] for line in leaks.leaks(refs, tol, [tmp_path])] == ["limit"]
    assert leaks.leaks({"d": 8.9e-15}, {"d": ("relative", 1e-6)}, [tmp_path]) == []


# ---------------------------------------------------------------------------------------------- specs


def _spec(tmp_path, **change):
    data = {
        "format": spec.FORMAT, "assignment": "t01", "setup": "import numpy as np\n",
        "questions": [{"name": "q1", "points": 2, "manual": False, "tests": [
            {"code": "assert f(1) == 2", "hidden": True, "points": 2, "failure_message": "f is wrong"},
            {"code": "assert f(0) == 0", "hidden": False, "points": 0, "failure_message": "f(0)"}]}],
        "cells": {"given": [], "skip": [], "questions": {}},
    }  # fmt: skip
    data |= change
    path = tmp_path / "grading.json"
    path.write_text(json.dumps(data))
    return path


def test_an_autograder_is_validated_when_it_loads(tmp_path):
    s = spec.load(_spec(tmp_path))
    assert s.question("q1").tests[0].free_names == ("f",)
    bad = [
        {"format": "other"},
        {"questions": []},
        {"setup": "def ("},
        {"questions": [{"name": "q1", "points": 3, "tests": [{"code": "pass", "hidden": True, "points": 2}]}]},
        {"questions": [{"name": "q1", "points": 1, "tests": [{"code": "pass", "hidden": False, "points": 1}]}]},
        {"questions": [{"name": "q1", "points": 0, "forbid": [["a", "b"]], "tests": []}]},
        {"atlases": [{"k": -1.0}]},
    ]
    for change in bad:
        with pytest.raises(ValueError):
            spec.load(_spec(tmp_path, **change))
    with pytest.raises(ValueError, match="missing"):
        spec.load(tmp_path / "nowhere.json")


def test_free_names_are_the_students():
    code = "cases = [1, 2]\nwant = 3\nassert all(f(c) == g for c in cases) and np.isclose(x, want)\nimport math"
    assert spec.free_names(code) == ("f", "g", "np", "x")


# ------------------------------------------------------------------------------------ names and rows


@pytest.mark.parametrize(
    ("rel", "student"),
    [
        ("alice-a03-stride.ipynb", "alice"),
        ("a03-stride_bob.ipynb", "bob"),
        ("carol.ipynb", "carol"),
        ("a03-stride.ipynb", "a03-stride"),
        ("Dan Smith - a03-stride.ipynb", "Dan Smith"),
        ("alice/a03-stride.ipynb", "alice"),
        ("mallory/alice-a03-stride.ipynb", "mallory"),  # the folder wins over the file name
    ],
)
def test_the_student_is_the_folder_or_the_file_name(rel, student):
    assert gradebook.student_of(Path(rel), "a03-stride") == student


def test_names_that_are_not_utf8_and_cells_that_look_like_formulas():
    name = b"na\xefve \xff-a01.ipynb".decode("utf-8", "surrogateescape")
    shown = gradebook.display(name)
    assert shown == "na\\xefve \\xff-a01.ipynb" and shown.encode("utf-8")
    assert gradebook.display("tab\there") == "tab\\x09here"
    for cell in ('=HYPERLINK("http://x")', "+1", "-2+3", "@SUM(A1)", "\tx"):
        assert gradebook.safe_cell(cell) == "'" + cell
    assert gradebook.safe_cell("alice") == "alice" and gradebook.safe_cell(3) == 3


def _autograder(tmp_path):
    ag = tmp_path / "autograder" / "a01-model"
    ag.mkdir(parents=True)
    _spec(ag, assignment="a01-model")
    return tmp_path / "autograder"


def _nb(path, assignment="a01-model", student=None):
    meta = {"otter": {"assignment_name": assignment}}
    if student:
        meta["quadgait"] = {"student": student}
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nbformat.v4.new_notebook(metadata=meta), path)


def test_one_student_one_row(tmp_path):
    subs = tmp_path / "subs"
    _nb(subs / "mallory" / "a01-model.ipynb", student="alice")  # signed as someone else
    _nb(subs / "alice" / "a01-model.ipynb")
    _nb(subs / "alice-a01-model.ipynb")  # alice again: a duplicate
    _nb(subs / "bob-a01-model.ipynb", student="Bob")  # the same name in another case is no claim
    paths = gradebook._notebooks(subs)
    klass = gradebook._Class(subs, paths, lambda n: None, tmp_path / "g.csv", tmp_path / "fb")
    rows = {info["file"]: info for info in klass.head.values()}
    assert rows["mallory/a01-model.ipynb"]["student"] == "mallory"
    assert any("signed 'alice'" in n for n in rows["mallory/a01-model.ipynb"]["notes"])
    assert any("duplicate" in n for n in rows["alice/a01-model.ipynb"]["notes"])
    assert any("duplicate" in n for n in rows["alice-a01-model.ipynb"]["notes"])
    assert rows["bob-a01-model.ipynb"]["notes"] == []


# ------------------------------------------------------------------------------------------ bad input


def test_grade_refuses_bad_arguments(tmp_path):
    ag = _autograder(tmp_path)
    subs = tmp_path / "subs"
    subs.mkdir()
    with pytest.raises(ValueError, match="no .ipynb"):
        gradebook.grade(subs, tmp_path / "g.csv", autograder=ag, progress=False)
    with pytest.raises(ValueError, match="not a folder"):
        gradebook.grade(tmp_path / "nowhere", tmp_path / "g.csv", autograder=ag)
    with pytest.raises(ValueError, match="no autograder"):
        gradebook.grade(subs, tmp_path / "g.csv", autograder=tmp_path / "none")
    with pytest.raises(ValueError, match=r"\.csv"):
        gradebook.grade(subs, tmp_path / "g.txt", autograder=ag)
    with pytest.raises(ValueError, match="jobs"):
        gradebook.grade(subs, tmp_path / "g.csv", autograder=ag, jobs=0)
    with pytest.raises(ValueError, match="timeout"):
        gradebook.grade(subs, tmp_path / "g.csv", autograder=ag, timeout=-1)
    _nb(subs / "one.ipynb")
    (tmp_path / "plain-file").write_text("")
    with pytest.raises(ValueError, match="feedback folder"):  # a folder that cannot be made: under a file
        gradebook.grade(
            subs, tmp_path / "g.csv", autograder=ag, feedback=tmp_path / "plain-file" / "fb", progress=False
        )
    (tmp_path / "dir.csv").mkdir()
    with pytest.raises(ValueError, match="is a folder"):
        gradebook.grade(subs, tmp_path / "dir.csv", autograder=ag, progress=False)


def test_no_sandbox_is_refused_in_one_line_unless_asked(tmp_path, monkeypatch):
    ag = _autograder(tmp_path)
    subs = tmp_path / "subs"
    _nb(subs / "one.ipynb")
    monkeypatch.setattr(
        gradebook.sandbox, "unavailable", lambda: "bubblewrap is not installed (apt install bubblewrap)"
    )
    with pytest.raises(ValueError, match="no sandbox.*--no-sandbox"):
        gradebook.grade(subs, tmp_path / "g.csv", autograder=ag, progress=False)
    assert not (tmp_path / "g.csv").exists()


def test_cli_grade_errors_are_one_line(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "quadgait", "grade", str(tmp_path / "nowhere"), "--out", str(tmp_path / "g.csv")],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2 and run.stderr.strip().count("\n") == 0 and "not a folder" in run.stderr
    run = subprocess.run([sys.executable, "-m", "quadgait", "grade", "x", "--out", "g.csv", "--timeout", "-3"],
                         capture_output=True, text=True)  # fmt: skip
    assert run.returncode == 2 and "positive" in run.stderr


# -------------------------------------------------------------------------------------- the sources


def test_every_assignment_is_complete(build):
    all_ = build.assignments()
    assert len(all_) >= 12
    names = [a.name for a in all_]
    assert len(set(names)) == len(names) and all(a.path.stem == a.name for a in all_)
    for a in all_:
        assert a.points > 0 and a.info["minutes"] > 0 and a.info["goal"] and a.info["prerequisites"]
        qs = [q.name for q in a.questions]
        assert len(set(qs)) == len(qs), a.name
        assert any(q.manual for q in a.questions), f"{a.name}: every assignment has a 'why' part graded by hand"
        assert all(q.rubric for q in a.questions if q.manual)
    open_ended = [a for a in all_ if any("Open question" in c.source for c in a.cells if c.cell_type == "markdown")]
    assert len(open_ended) >= 3


def test_assignments_cover_every_chapter(build):
    chapters = set()
    for a in build.assignments():
        chapters |= {int(tok) for tok in a.info["chapters"].replace(",", " ").split() if tok.isdigit()}
    assert chapters >= {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12}


def test_hidden_tests_hold_no_call_for_a_reference(build):
    # a hidden test compares with REF[...] or a literal, never with the package's answer computed at grading time
    for a in build.assignments():
        for c in a.cells:
            if c.cell_type == "code" and "hidden: true" in c.source:
                for answer in (
                    "qg.classify(",
                    "qg.clearance(",
                    "balanced_kr(",
                    "first_pronking_branch_point",
                    "calls_any",
                ):
                    assert answer not in c.source, (a.name, answer)


def test_course_pages_are_current(build):
    assert build.check_pages(build.assignments()) == [], "run `python course/build.py --pages`"


def test_strip_solutions_removes_exactly_the_solutions():
    # the reader's edition's notebook sources (book/_ext/editions.py), as a dictionary and as an nbformat notebook
    spec_ = importlib.util.spec_from_file_location("editions", ROOT / "book" / "_ext" / "editions.py")
    editions = importlib.util.module_from_spec(spec_)
    spec_.loader.exec_module(editions)
    for nb in (json.loads((ROOT / "notebooks" / "01_model.ipynb").read_text()),
               nbformat.read(ROOT / "notebooks" / "01_model.ipynb", as_version=4)):  # fmt: skip
        n = len(nb["cells"])
        sols = sum(c["cell_type"] == "markdown" and "{solution-start}" in "".join(c["source"]) for c in nb["cells"])
        removed = editions.strip_solutions(nb)
        assert sols >= 1 and removed >= 2 * sols and len(nb["cells"]) == n - removed
        assert not any("{solution" in "".join(c["source"]) for c in nb["cells"])
        assert any("{exercise}" in "".join(c["source"]) for c in nb["cells"])  # the exercises stay
    broken = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("```{solution-start} x\n```")])
    with pytest.raises(ValueError, match="solution-end"):
        editions.strip_solutions(broken)


def test_the_students_starting_cells_are_what_otter_hands_out(build):
    # Otter's own rules (otter.assign.solutions.replace_solutions) on every solution cell of every assignment
    with warnings.catch_warnings():  # Otter's traitlets declarations are deprecated (not this test's concern)
        warnings.simplefilter("ignore", DeprecationWarning)
        from otter.assign.solutions import replace_solutions  # start-up: Otter is slow to import, needed here only

    cells = [c.source for a in build.assignments() for c in a.cells if c.cell_type == "code" and "SOLUTION" in c.source]
    cells += ["x = 1  # SOLUTION\nif x:\n    # BEGIN SOLUTION NO PROMPT\n    y = 2\n    # END SOLUTION\nz = 3  # SEED"]
    assert len(cells) > 20
    for src in cells:
        assert build.starting_code(src) == "\n".join(replace_solutions(src.splitlines(), "python")), src
    assert build.starting_code("    total = f(x)  # SOLUTION") == "    total = ..."
    with pytest.raises(ValueError, match="END SOLUTION"):
        build.starting_code("# BEGIN SOLUTION\nx = 1")
