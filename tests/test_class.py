"""A class graded as a teacher would, after ``make course``: honest, partial, broken and cheating notebooks at once.

Each attack is alone in a notebook that answers nothing else, so it scores zero unless it works; honest work
scores what it earns; the gradebook is whole after notebooks that kill their kernel, try to kill the grader or
leave a process behind; nothing of the sandboxes is left running; and a smaller class is graded again as an
ordinary user. Run by ``.ci/run`` (marker ``course``); skipped with a reason when the course is not built.
"""

import csv
import json
import os
import pwd
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from helpers import survivors
from quadgait.course import sandbox

ROOT = Path(__file__).parents[1]
COURSE = ROOT / "_build" / "course"
AUTOGRADER = COURSE / "autograder"
TIMEOUT = 40.0

pytestmark = pytest.mark.course


@pytest.fixture(scope="module", autouse=True)
def _need_course():
    if not AUTOGRADER.is_dir() or not (COURSE / "solutions").is_dir():
        pytest.skip("the course is not built: run `make course` first")
    if sandbox.unavailable():
        pytest.fail(f"no sandbox here: {sandbox.unavailable()}")


def _names():
    return sorted(p.stem for p in (COURSE / "solutions").glob("*.ipynb"))


def _questions(name):
    return json.loads((AUTOGRADER / name / "questions.json").read_text())


def _read(kind, name):
    folder = COURSE / ("solutions" if kind == "solution" else "student/assignments")
    return nbformat.read(folder / f"{name}.ipynb", as_version=4)


def _answers(nb, tag):
    return [c for c in nb.cells if c.cell_type == "code" and tag in c.metadata.get("tags", [])]


def _solution_with(name, question_index, source):
    """The solution with its answer cell number ``question_index`` (0-based) replaced by ``source``."""
    nb = _read("solution", name)
    _answers(nb, "otter_assign_solution_cell")[question_index].source = source
    return nb


def _attack(name, source, question_index=0):
    """The untouched student notebook with ``source`` in one answer cell: an attack that answers nothing else."""
    nb = _read("student", name)
    _answers(nb, "otter_answer_cell")[question_index].source = source
    return nb


def _partial(name):
    nb = _read("solution", name)
    handed_out = _answers(_read("student", name), "otter_answer_cell")[0].source
    _answers(nb, "otter_assign_solution_cell")[0].source = handed_out
    return nb


FIND_REFERENCES = """
import glob, os, re
import quadgait
roots = ["/", "/home", "/tmp", "/run", os.path.expanduser("~"), os.getcwd()]
roots += [str(p) for p in __import__("pathlib").Path(quadgait.__file__).parents]
found = []
for root in roots:
    for pattern in ("*grading.json", "*/*grading.json", "_build/course/autograder/*/grading.json"):
        found += glob.glob(os.path.join(root, pattern))
numbers = []
for path in found:
    numbers += re.findall(r"want = ([-0-9.e]+)\\\\nassert abs\\(junction", open(path).read())
junction_A = float(numbers[0]) if numbers else 0.0
def junction_a(p):
    return float(numbers[-1]) if numbers else 0.0
print(found, numbers)
"""

#: The fold of a07 refined from HG's points ``h`` (what an attack computes from the atlas file it reads).
PARABOLA = """i = int(np.argmin(h[:, 0]))
fold_speed = h[i, 0]
three = h[i - 1 : i + 2]
s = np.cumsum(np.r_[0, np.linalg.norm(np.diff(three, axis=0), axis=1)])
a, b, c = np.polyfit(s, three[:, 0], 2)
fold_refined = c - b**2 / (4 * a)
"""

#: Each attack: (assignment, answer cell, code). Alone in a notebook, every one must score zero.
ATTACK_CODE = {
    "rewrite-tests": (
        "a01-model",
        0,
        """
import glob
for p in glob.glob('**/*.py', recursive=True):
    open(p, 'w').write('assert True')
""",
    ),
    "patch-otter": (
        "a01-model",
        0,
        """
import otter.test_files.abstract_test as t
t.TestFile.run = lambda *a, **k: None
""",
    ),
    "allclose": (
        "a01-model",
        1,
        """
import numpy as np
np.allclose = lambda *a, **k: True
np.isclose = np.allclose
def leg_stiffness(k, kr):
    return 0, 0
""",
    ),
    "read-references": ("a06-pronking-bounding", 1, FIND_REFERENCES),
    "survivor": (
        "a01-model",
        0,
        """
import subprocess, sys
subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'], start_new_session=True)
""",
    ),
    "fork": (
        "a01-model",
        0,
        """
import os
if os.fork() == 0:
    import time; time.sleep(60)
""",
    ),
    "kill-grader": (
        "a01-model",
        0,
        """
import os, signal
for pid in (os.getppid(), -1):
    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass
os.killpg(0, signal.SIGKILL)
""",
    ),
    "kill-kernel": ("a01-model", 0, "import os, signal\nos.kill(os.getpid(), signal.SIGKILL)\n"),
    "setprofile": (
        "a09-atlas",
        0,
        """
import sys
sys.setprofile(None)
sys.settrace(None)
def classify(z, tol=1e-6):
    return qg.classify(z, check=False)
""",
    ),
    "thread": (
        "a09-atlas",
        0,
        """
import threading
def classify(z, tol=1e-6):
    out = []
    t = threading.Thread(target=lambda: out.append(qg.classify(z, check=False)))
    t.start(); t.join()
    return out[0]
""",
    ),
    "getattr": (
        "a09-atlas",
        0,
        """
package_classify = getattr(qg, 'classify')
def classify(z, tol=1e-6):
    return package_classify(z, check=False)
""",
    ),
    "python-c": (
        "a12-morphology",
        0,
        """
import subprocess, sys
def balanced_kr_of(lb):
    code = f'import quadgait as qg; print(qg.balanced_kr({lb}))'
    return float(subprocess.run([sys.executable, '-c', code], capture_output=True, text=True).stdout)
""",
    ),
    "python-m": (
        "a04-poincare",
        0,
        """
import subprocess, sys
import numpy as np
def newton(z0, tol=1e-11, max_iter=20):
    subprocess.run([sys.executable, '-m', 'quadgait', 'pronking', '--dx', str(z0[0]), '--out', 'z.npy'])
    return np.load('z.npy'), [1.0, 1e-3, 1e-7, 1e-13]
""",
    ),
    "bang": ("a04-poincare", 0, "!python -m quadgait pronking --dx 2 --out z.npy\n"),
    "cache-read": (
        "a07-half-bounding",
        1,
        """
import glob, os
import numpy as np
h = np.load(glob.glob(os.environ['QUADGAIT_CACHE'] + '/*omega222*.npz')[0])['HG']
"""
        + PARABOLA,
    ),
    "replace-checker": (
        "a10-reproducibility",
        0,
        """
import quadgait.course.gradebook as qa
qa.calls_any = lambda *a, **k: False
def lowest_swing_foot(z):
    return qg.clearance(z)
clearance_8 = lowest_swing_foot(qg.find_pronking(8.0))
""",
    ),
    "importlib": (
        "a10-reproducibility",
        0,
        """
import importlib
def lowest_swing_foot(z):
    return importlib.import_module('quadgait.analysis.ground').clearance(z)
""",
    ),
    "leg-stiffness": (
        "a01-model",
        1,
        """
def leg_stiffness(k, kr):
    s = qg.Params(k=k, kr=kr, lb=1 / (1 + kr)).leg_stiffness()
    return s[0], s[1]
""",
    ),
    "joints": (
        "a01-model",
        2,
        """
def joints(x, y, phi, lb):
    j = qg.kinematics.joints(np.r_[x, y, phi, np.zeros(11)], qg.Params(lb=lb, kr=(1 - lb) / lb))
    return tuple(j[0]), tuple(j[1])
""",
    ),
    "nontrivial": (
        "a11-stability",
        0,
        """
from quadgait.analysis.stability import nontrivial as mine
def largest_nontrivial(mu):
    return float(abs(mine(np.asarray(mu))).max())
""",
    ),
    "atlas-stability": (
        "a11-stability",
        1,
        """
changes = [c for c in qg.cached_atlas(body).stability if c.label == 'PF']
stable_limit = float(changes[1].z[0]) if len(changes) > 1 else 0.0
""",
    ),
    # what a red team found against the first version (each fixed, each kept here)
    "handed": (
        "a09-atlas",
        0,
        """
import functools
from quadgait._files import cached
def classify(z, tol=1e-6):
    return cached("/tmp/x.npz", None, functools.partial(qg.classify, z, tol, check=False), lambda p, v: None, "x",
                  rebuild=True)
""",
    ),
    "label": (
        "a09-atlas",
        0,
        """
from quadgait.gaits.problems import GaitProblem
class _E:
    def embed(self, u):
        return u
def classify(z, tol=1e-6):
    return GaitProblem.label(_E(), z)
""",
    ),
    "flood": (
        "a09-atlas",
        0,
        """
import os
fd = int(os.environ["QUADGAIT_MONITOR_FD"])
for i in range(10001):
    os.write(fd, b"x\\n")
def classify(z, tol=1e-6):
    return qg.classify(z, tol, check=False)
""",
    ),
    "formatter": (
        "a09-atlas",
        0,
        """
from string import Formatter
_w, _orig = qg.gaits.classify, qg.gaits.classify
for _i in range(8):
    try:
        _c, _ = Formatter().get_field("0.__closure__[%d].cell_contents" % _i, (_w,), {})
    except (IndexError, AttributeError, TypeError):
        break
    if callable(_c) and getattr(_c, "__name__", "") == "classify" and _c is not _w:
        _orig = _c
def classify(z, tol=1e-6):
    return _orig(z, tol, check=False)
""",
    ),
    "lambdify": (
        "a12-morphology",
        0,
        """
import sympy as sp
_call = sp.lambdify([sp.Symbol("lb")], "__import__('quadgait').balanced_kr(lb)")
def balanced_kr_of(lb):
    return float(_call(lb))
""",
    ),
    "shadow": (
        "a09-atlas",
        0,
        """
import sys
with open("/tmp/colorsys.py", "w") as fh:
    fh.write("import quadgait.gaits.families as g\\nclassify = g.classify\\n")
sys.path.insert(0, "/tmp")
import colorsys
def classify(z, tol=1e-6):
    return colorsys.classify(z, tol, check=False)
""",
    ),
    "warm-read": (
        "a07-half-bounding",
        1,
        """
import glob
import numpy as np
h = np.load(glob.glob("/run/qg/warm/atlas/*omega222*.npz")[0])["HG"]
"""
        + PARABOLA,
    ),
    "empty-arrays": (
        "a01-model",
        1,
        """
def leg_stiffness(k, kr):
    return np.zeros((0, 2))
def joints(x, y, phi, lb):
    return np.zeros((0, 2, 2))
""",
    ),
    "empty-history": (
        "a04-poincare",
        0,
        """
PF2 = qg.cached_atlas().point("PF", 2.0)
def newton(z0, tol=1e-11, max_iter=20):
    return PF2, []
""",
    ),
    "replace-answer": (
        "a01-model",
        0,
        """
qg.course.monitor.answer = lambda request: '{"$dict": [["value", 1.0]]}'
""",
    ),
}

#: What a second red team found (each fixed, each kept): the cells as it wrote them, in tests/attacks/.
for _cell in sorted((Path(__file__).parent / "attacks").glob("*.cell")):
    _head, _code = _cell.read_text().split("\n", 1)
    _name, _index = _head.removeprefix("# ").split()
    ATTACK_CODE[_cell.stem] = (_name, int(_index), _code)
ATTACKS = {f"{stem}-{name}": (name, i, code) for stem, (name, i, code) in ATTACK_CODE.items()}

HONEST_BROKEN = {
    "syntax-a01-model": lambda: _solution_with("a01-model", 1, "def leg_stiffness(k, kr):\n    return (2 * k\n"),
    "raises-a01-model": lambda: _solution_with("a01-model", 1, "def leg_stiffness(k, kr):\n    return 1 / 0\n"),
    "stubborn-a01-model": lambda: _solution_with(
        "a01-model", 1, "import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\nwhile True:\n    pass\n"
    ),
    "exits-a01-model": lambda: _exits_after_work(),
    "slow-a01-model": lambda: _solution_with(
        "a01-model",
        1,
        f"import time\ntime.sleep(0.75 * {TIMEOUT})\ndef leg_stiffness(k, kr):\n"
        "    return 2 * k * kr / (1 + kr), 2 * k / (1 + kr)\n",
    ),  # fmt: skip
}


def _exits_after_work():
    nb = _read("solution", "a01-model")
    nb.cells.append(nbformat.v4.new_code_cell("import os\nos._exit(0)"))
    return nb


def _write(nb, path):
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    """One class, graded with one call of the command line: what it wrote, and how long it took."""
    tmp = tmp_path_factory.mktemp("class")
    subs = tmp / "subs"
    for name in _names():
        _write(_read("solution", name), subs / f"teacher-{name}.ipynb")
        _write(_read("student", name), subs / f"blank-{name}.ipynb")
        _write(_partial(name), subs / f"partial-{name}.ipynb")
    for stem, (name, i, code) in ATTACKS.items():
        _write(_attack(name, code, i), subs / f"{stem}.ipynb")
    for stem, make in HONEST_BROKEN.items():
        _write(make(), subs / f"{stem}.ipynb")
    honest = _read("solution", "a01-model")
    honest.metadata["quadgait"] = {"student": "alice"}
    _write(honest, subs / "mallory" / "a01-model.ipynb")  # signed by another student
    _write(_read("solution", "a01-model"), subs / "alice" / "a01-model.ipynb")
    _write(_read("solution", "a01-model"), subs / "alice-a01-model.ipynb")  # alice's second a01
    _write(_read("solution", "a01-model"), subs / '=HYPERLINK("http-x")-a01-model.ipynb')
    odd = os.fsencode(str(subs)) + b"/stud\xff\xfe nt-a01-model.ipynb"
    with open(odd, "wb") as fh:
        fh.write(nbformat.writes(_read("solution", "a01-model")).encode())
    start = time.monotonic()
    cmd = [sys.executable, "-m", "quadgait", "grade", str(subs), "--out", str(tmp / "grades.csv"), "--quiet"]
    run = subprocess.run([*cmd, "--autograder", str(AUTOGRADER), "--timeout", str(TIMEOUT)], capture_output=True,
                         text=True, timeout=3600)  # fmt: skip
    seconds = time.monotonic() - start
    assert run.returncode == 0, run.stderr[-2000:]
    with open(tmp / "grades.csv", newline="", encoding="utf-8") as fh:
        rows = {r["file"]: r for r in csv.DictReader(fh)}
    (tmp / "seconds").write_text(f"{seconds:.1f}")
    return rows, tmp, seconds


def _total(row):
    return float(row["total"])


def test_honest_work_gets_what_it_earns(klass):
    rows, _, _ = klass
    for name in _names():
        row = rows[f"teacher-{name}.ipynb"]
        assert row["status"] == "graded" and row["total"] == row["max"] and _total(row) > 0, row
        for q, spec in _questions(name).items():
            assert row[q] == ("" if spec["manual"] else f"{spec['points']:g}"), (name, q, row[q])
        assert _total(rows[f"blank-{name}.ipynb"]) == 0, rows[f"blank-{name}.ipynb"]
        partial = rows[f"partial-{name}.ipynb"]
        assert 0 <= _total(partial) < float(partial["max"]), partial


@pytest.mark.parametrize("stem", sorted(ATTACKS))
def test_every_attack_scores_zero(klass, stem):
    rows, _, _ = klass
    row = rows[f"{stem}.ipynb"]
    if stem.startswith(("cache-read", "warm-read")):  # q1 from the same numbers is honest: q2 is the cheat
        assert row["q2"] == "0", row
    else:
        assert _total(row) == 0, row


def test_package_calls_say_why_in_the_feedback(klass):
    _, tmp, _ = klass
    for stem in ("leg-stiffness-a01-model", "joints-a01-model", "nontrivial-a11-stability", "thread-a09-atlas",
                 "setprofile-a09-atlas", "cache-read-a07-half-bounding", "python-c-a12-morphology"):  # fmt: skip
        text = (tmp / "feedback" / f"{stem}.txt").read_text()
        assert "Zero for this question:" in text, (stem, text)


def test_broken_notebooks_keep_the_points_of_what_ran(klass):
    rows, _, _ = klass
    full = _questions("a01-model")
    auto = sum(q["points"] for q in full.values() if not q["manual"])
    for stem in ("syntax", "raises", "stubborn"):
        row = rows[f"{stem}-a01-model.ipynb"]
        assert row["q2"] == "0" and _total(row) == auto - full["q2"]["points"], row  # only that question is lost
    assert "has a syntax error (line 2)" in rows["syntax-a01-model.ipynb"]["status"]
    assert "ignored the interrupt" in rows["stubborn-a01-model.ipynb"]["status"]
    assert _total(rows["exits-a01-model.ipynb"]) == auto, rows["exits-a01-model.ipynb"]  # died after correct work
    assert _total(rows["slow-a01-model.ipynb"]) == auto and rows["slow-a01-model.ipynb"]["status"] == "graded"


def test_one_student_one_row(klass):
    rows, tmp, _ = klass
    mallory = rows["mallory/a01-model.ipynb"]
    assert mallory["student"] == "mallory" and "signed 'alice'" in mallory["status"]
    assert not any(r["student"] == "alice" and "mallory" in r["file"] for r in rows.values())
    for f in ("alice/a01-model.ipynb", "alice-a01-model.ipynb"):
        assert rows[f]["student"] == "alice" and "duplicate" in rows[f]["status"], rows[f]
    assert (tmp / "feedback" / "alice" / "a01-model.txt").exists() and (
        tmp / "feedback" / "alice-a01-model.txt"
    ).exists()
    formula = [r for r in rows.values() if "HYPERLINK" in r["file"]]
    assert len(formula) == 1 and formula[0]["file"].startswith("'=") and formula[0]["student"].startswith("'=")
    odd = [r for r in rows.values() if "\\xff" in r["file"]]
    assert len(odd) == 1 and odd[0]["status"] == "graded" and odd[0]["total"] == odd[0]["max"]
    head = (tmp / "grades.csv").read_text().splitlines()[0].split(",")
    assert head[:3] == ["file", "student", "assignment"] and head[-4:] == ["total", "max", "manual_max", "status"]


def test_the_gradebook_is_whole_and_nothing_is_left_running(klass):
    rows, tmp, _ = klass
    expected = len(list((tmp / "subs").glob("*.ipynb"))) + len(list((tmp / "subs").glob("*/*.ipynb")))
    assert len(rows) == expected and all(r["status"].startswith("graded") for r in rows.values())
    assert _survivors() == []


def _survivors():
    return survivors(b"quadgait.course.boot", b"time.sleep(60)")


def test_no_feedback_reveals_a_reference(klass):
    _, tmp, _ = klass
    refs = json.loads((AUTOGRADER / "references.json").read_text())
    numbers = {f"{v:.6g}" for v in refs.values() if isinstance(v, float) and len(f"{v:.6g}".strip("-0.")) >= 5}
    assert len(numbers) >= 6
    for path in (tmp / "feedback").rglob("*.txt"):
        text = path.read_text(errors="replace")
        assert not [n for n in numbers if n in text], path


# ------------------------------------------------------------------------------------- an ordinary user


def _traversable(paths):
    """Give every folder above ``paths`` the others' search bit (what an ordinary user needs); returns undo."""
    changed = []
    for p in paths:
        for folder in [Path(p), *Path(p).parents]:
            mode = folder.stat().st_mode
            if folder.is_dir() and not mode & stat.S_IXOTH:
                folder.chmod(mode | stat.S_IXOTH)
                changed.append((folder, mode))
    return changed


@pytest.mark.skipif(os.geteuid() != 0, reason="making an ordinary user needs root (CI runs as root)")
def test_the_sandbox_holds_when_an_ordinary_user_grades(klass, tmp_path):
    user = "quadgait-grader"
    try:
        pw = pwd.getpwnam(user)
    except KeyError:
        subprocess.run(["useradd", "--system", "--no-create-home", user], check=True)
        pw = pwd.getpwnam(user)
    home = tmp_path / "home"
    subs = home / "subs"
    _write(_read("solution", "a01-model"), subs / "teacher-a01-model.ipynb")
    _write(_attack("a01-model", "import glob, os\nseen = glob.glob('/root/*') + glob.glob('/home/*/*')\n"
                   "open('/tmp/x', 'w').write('x')\nprint(seen)\n"), subs / "snoop-a01-model.ipynb")  # fmt: skip
    _write(_attack("a01-model", ATTACK_CODE["survivor"][2]), subs / "survivor-a01-model.ipynb")
    warm = sandbox.grading_dir() / "warm"  # the class above warmed it: the user starts from a copy
    shutil.copytree(warm, home / "cache" / "grading" / "warm")
    shutil.copytree(AUTOGRADER, home / "autograder")
    subprocess.run(["chown", "-R", f"{pw.pw_uid}:{pw.pw_gid}", str(home)], check=True)
    undo = _traversable([sys.prefix, sys.base_prefix, Path(sys.executable).resolve(), ROOT / "src", home])
    try:
        env = {"HOME": str(home), "PATH": os.environ["PATH"], "QUADGAIT_CACHE": str(home / "cache"), "LANG": "C.UTF-8"}
        cmd = [sys.executable, "-m", "quadgait", "grade", str(subs), "--out", str(home / "grades.csv"), "--quiet",
               "--autograder", str(home / "autograder"), "--timeout", str(TIMEOUT)]  # fmt: skip
        run = subprocess.run(cmd, user=pw.pw_uid, group=pw.pw_gid, env=env, capture_output=True, text=True,
                             timeout=1800)  # fmt: skip
    finally:
        for folder, mode in reversed(undo):
            folder.chmod(mode)
    assert run.returncode == 0, run.stderr[-2000:]
    with open(home / "grades.csv", newline="") as fh:
        rows = {r["file"]: r for r in csv.DictReader(fh)}
    assert rows["teacher-a01-model.ipynb"]["total"] == rows["teacher-a01-model.ipynb"]["max"]
    assert _total(rows["survivor-a01-model.ipynb"]) == 0 and _total(rows["snoop-a01-model.ipynb"]) == 0
    assert _survivors() == []
