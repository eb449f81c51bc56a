"""The package as users install it: the built wheel in fresh virtual environments, outside the repository.

Marked ``wheel``: ``make test`` leaves it out and ``.ci/run`` runs it. The
wheel is built (``python -m build --wheel``) from a copy of the
repository's tracked files, so the working tree is untouched and nothing
untracked gets in. It is installed with pip into new virtual environments
in a temporary folder, the pins of ``requirements.txt`` as constraints
(the same versions as the project's environment; pip downloads them), and
every command runs there, in that folder, with an empty atlas cache:

- the core install (numpy, scipy, numba, tqdm) runs ``python -m quadgait
  info`` and builds the default atlas, without SymPy or matplotlib;
- a command that needs an extra says which, in one line;
- a Dask worker needs only ``quadgait[maps]``: with it, a sweep runs on a
  local cluster whose worker computes a body.

About two minutes on two cores: each environment installs its packages
and compiles the kernels (numba) once.
"""

from __future__ import annotations

import email.parser
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from packaging.requirements import Requirement

pytestmark = pytest.mark.wheel

ROOT = Path(__file__).resolve().parents[1]
#: What computing an atlas needs; everything else is in an extra.
CORE = {"numpy", "scipy", "numba", "tqdm"}
EXTRAS = {"derive", "figures", "maps", "course", "book", "test", "lab", "dev"}
#: What a core install, and a Dask worker's, must not have.
ABSENT = ("sympy", "matplotlib")
TIMEOUT = 900  # seconds, for one command (an install or a first compile)


def _run(cmd, cwd, env, timeout=TIMEOUT) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def _ok(run: subprocess.CompletedProcess, what: str) -> str:
    assert run.returncode == 0, (
        f"{what} failed (exit {run.returncode}):\n{run.stdout[-3000:]}\n--- stderr ---\n{run.stderr[-5000:]}"
    )
    return run.stdout


def _clean_env(cache: Path) -> dict:
    """The environment of a user's shell: nothing that points at the repository or at another environment."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "CONDA", "NUMBA_"))}
    env.update(QUADGAIT_CACHE=str(cache), PYTHONNOUSERSITE="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    return env


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built without network from the tracked files (the build tools are the repository's pins)."""
    tracked = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, text=True
    ).stdout.split("\0")
    src = tmp_path_factory.mktemp("source")
    for name in filter(None, tracked):
        if (ROOT / name).is_file():  # a file deleted in the work tree but not yet in the index is left out
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    dist = tmp_path_factory.mktemp("dist")
    cmd = [sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", dist, src]
    _ok(_run(cmd, src, {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}), "python -m build --wheel")
    (whl,) = dist.glob("quadgait-*.whl")
    return whl


class Env:
    """A fresh virtual environment in its own folder, with the wheel installed (plus ``extras``)."""

    def __init__(self, where: Path, wheel: Path, extras: str = ""):
        self.home = where
        self.env = _clean_env(where / "cache")
        venv = where / "venv"
        _ok(_run([sys.executable, "-m", "venv", venv], where, self.env), "python -m venv")
        self.python = venv / "bin" / "python"
        self.bin = venv / "bin"
        install = [self.python, "-m", "pip", "install", "-q", "-c", ROOT / "requirements.txt", f"{wheel}{extras}"]
        _ok(self.run(install), f"pip install {wheel.name}{extras}")
        _ok(self.run([self.python, "-m", "pip", "check"]), "pip check")

    def run(self, cmd, **kw) -> subprocess.CompletedProcess:
        return _run(cmd, self.home, self.env, **kw)

    def python_c(self, code: str) -> str:
        return _ok(self.run([self.python, "-c", code]), f"python -c {code!r}")

    def check_installed(self) -> None:
        """The quadgait imported is this environment's, and SymPy and matplotlib are not there."""
        code = (
            "import importlib.util, quadgait; print(quadgait.__file__); "
            f"print(*[m for m in {ABSENT!r} if importlib.util.find_spec(m)])"
        )
        where, present = self.python_c(code).splitlines()
        assert Path(where).is_relative_to(self.home / "venv"), f"imported {where}, not the installed package"
        assert not present, f"installed, but no part of this install needs it: {present}"


@pytest.fixture(scope="module")
def core(tmp_path_factory, wheel) -> Env:
    return Env(tmp_path_factory.mktemp("core"), wheel)


@pytest.fixture(scope="module")
def worker(tmp_path_factory, wheel) -> Env:
    return Env(tmp_path_factory.mktemp("worker"), wheel, "[maps]")


def test_the_wheel_holds_the_package_and_nothing_else(wheel):
    tracked = subprocess.run(
        ["git", "ls-files", "src/quadgait"], cwd=ROOT, capture_output=True, check=True, text=True
    ).stdout.split()
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        (meta,) = [n for n in names if n.endswith(".dist-info/METADATA")]
        metadata = email.parser.Parser().parsestr(zf.read(meta).decode())
    missing = {str(Path(t).relative_to("src")) for t in tracked} - names
    assert not missing, f"tracked files of the package that the wheel does not hold: {sorted(missing)}"
    stray = sorted(n for n in names if "__pycache__" in n or n.endswith((".pyc", ".nbi", ".nbc")))
    assert not stray, f"caches in the wheel: {stray}"
    outside = sorted(n for n in names if not n.startswith(("quadgait/", "quadgait-")))
    assert not outside, f"files outside the package: {outside}"
    requires = [Requirement(r) for r in metadata.get_all("Requires-Dist")]
    core = {r.name for r in requires if r.marker is None}
    assert core == CORE, f"core dependencies {sorted(core)}, expected {sorted(CORE)}"
    assert set(metadata.get_all("Provides-Extra")) == EXTRAS


def test_a_core_install_runs_info_and_builds_the_default_atlas(core):
    core.check_installed()
    out = _ok(core.run([core.python, "-m", "quadgait", "info"]), "python -m quadgait info")
    assert out.startswith("quadgait ") and "Z layout" in out
    # with its progress bars (tqdm), as the README shows it
    out = _ok(core.run([core.bin / "quadgait", "atlas", "--out", "atlas.npz"]), "quadgait atlas")
    assert "wrote atlas.npz" in out
    code = "import quadgait as qg; a = qg.load_atlas('atlas.npz'); assert set(a.families) == set(qg.ATLAS_FAMILIES)"
    core.python_c(code)
    out = _ok(core.run([core.python, "-m", "quadgait", "pronking", "--dx", "1"]), "python -m quadgait pronking")
    assert "max |R|" in out


@pytest.mark.parametrize(
    ("command", "extra"),
    [(["sweep", "--out", "map.zarr"], "maps"), (["grade", "submissions", "--out", "grades.csv"], "course")],
)
def test_a_command_that_needs_an_extra_says_which(core, command, extra):
    run = core.run([core.python, "-m", "quadgait", *command])
    assert run.returncode == 2, run.stderr
    (line,) = run.stderr.splitlines()  # one line, no traceback
    assert f"quadgait[{extra}]" in line and f".whl[{extra}]" in line, line


#: A sweep of one body on a local Dask cluster of one worker process; prints the worker's quadgait and imports.
SWEEP_ON_DASK = """
import sys
from distributed import Client, LocalCluster
from quadgait.cli import main

def imported():
    import quadgait

    return quadgait.__file__, [m for m in ("sympy", "matplotlib") if m in sys.modules]


if __name__ == "__main__":
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        args = ["sweep", "--lb", "0.5", "--kr", "1", "--max-speed", "5", "--out", "map.zarr", "--quiet"]
        code = main([*args, "--scheduler", cluster.scheduler_address])
        with Client(cluster) as client:
            (where,) = client.run(imported).values()
    print(where[0], *where[1])
    sys.exit(code)
"""


def test_a_dask_worker_needs_only_the_maps_extra(worker):
    worker.check_installed()
    (worker.home / "sweep.py").write_text(SWEEP_ON_DASK)
    out = _ok(worker.run([worker.python, "sweep.py"]), "a sweep on a local Dask cluster")
    assert "1 bodies: 1 done, 0 failed" in out
    where, *imported = out.splitlines()[-1].split()
    assert Path(where).is_relative_to(worker.home / "venv") and not imported, out
    worker.python_c("import quadgait as qg; assert (qg.open_map('map.zarr')['status'] == 1).all()")
