"""Where a submission runs: a bubblewrap sandbox, or (``--no-sandbox``) a plain process.

A sandbox (:class:`Launcher` with ``isolated=True``) is a ``bwrap``
container with its own user, mount, PID, network, IPC and UTS namespaces,
no capabilities, no way to make further user namespaces, and a file system
that holds only

- the Python installation, the virtual environment and the package
  (read-only, at their own paths);
- ``/usr`` (read-only), a private ``/proc``, a minimal ``/dev``;
- a private ``/tmp`` and home folder (memory-backed, :data:`TMPFS_BYTES`
  each);
- under ``/run/qg``: the kernel's connection folder (the only folder shared
  with the grader that the sandbox may write), the warm caches and this
  submission's copy of the package's atlas cache (both read-only).

Nothing of the grader (the hidden tests, the reference values, the
autograder, other submissions, the gradebook, the repository's
``course/``) is in it. The kernel is PID 1 of its namespace, so when it
ends every process in the sandbox ends with it, and ``--die-with-parent``
ends it with the grader. No network: the kernel talks to the grader over
Unix sockets in the connection folder.

:func:`unavailable` says why there is no sandbox here (not Linux, no
``bwrap``, no unprivileged user namespaces), or ``None``.

:func:`warm_caches` fills, once per version of the package, the caches a
sandbox starts from: numba's compiled kernels, the default atlas and
matplotlib's font list, computed by a sandboxed run of :mod:`.warmup`.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .. import _version
from . import seccomp

#: Size of each memory-backed folder of a sandbox (its /tmp and its home).
TMPFS_BYTES = 512 << 20
#: Where the sandbox's shared folders are.
RUN = "/run/qg"
HOME = "/home/student"
#: The program that warms the caches, as arguments of the environment's Python (:mod:`.warmup`).
WARM_UP = ["-m", "quadgait.course.warmup"]


def unavailable() -> str | None:
    """Why grading cannot be sandboxed here, in one line; ``None`` when it can."""
    if platform.system() != "Linux":
        return f"sandboxing needs Linux (this is {platform.system()})"
    if not seccomp.supported():
        return f"no process filter for {platform.machine()} (x86-64 and AArch64 have one)"
    if shutil.which("bwrap") is None:
        return "bubblewrap is not installed (Debian and Ubuntu: apt install bubblewrap)"
    return _probe()


@functools.cache
def _probe() -> str | None:
    cmd = ["bwrap", "--unshare-all", "--unshare-user", "--die-with-parent", "--ro-bind", "/", "/", "true"]
    try:
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bubblewrap does not start ({exc})"
    if run.returncode != 0:
        why = (run.stderr.strip().splitlines() or ["no message"])[-1]
        return f"bubblewrap cannot make a sandbox here ({why}; unprivileged user namespaces may be off)"
    return None


def package_dir() -> Path:
    return Path(__file__).resolve().parents[1]


def read_only_roots() -> list[Path]:
    """The folders a kernel needs, read-only: the Python installation, the environment, the package."""
    wanted = [Path(sys.base_prefix), Path(sys.prefix), Path(sys.executable).resolve().parent, package_dir()]
    roots: list[Path] = []
    for path in sorted({p.resolve() for p in wanted}, key=lambda p: len(p.parts)):
        if not any(path.is_relative_to(r) for r in roots):  # an editable install adds the package's own folder
            roots.append(path)  # (and nothing else of its repository)
    return roots


@dataclass
class Paths:
    """A kernel's folders on the grader's side."""

    ipc: Path  # the connection folder (shared, writable)
    warm: Path  # warm caches (read-only)
    atlas: Path  # this submission's copy of the atlas cache (read-only)
    home: Path  # the home folder (only without a sandbox; a sandbox has its own)


@dataclass
class Launcher:
    """How a kernel (or the warm-up) is started: in a sandbox, or (``isolated=False``) as a plain process."""

    isolated: bool = True

    def environment(self, paths: Paths, record_fd: int) -> dict:
        inside = RUN if self.isolated else None
        home = HOME if self.isolated else str(paths.home)
        tmp = "/tmp" if self.isolated else str(paths.home / "tmp")
        env = {
            "HOME": home,
            "USER": "student",
            "LOGNAME": "student",
            "TMPDIR": tmp,
            "PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin",
            "LANG": "C.UTF-8",
            "PYTHONDONTWRITEBYTECODE": "1",
            "PYTHONNOUSERSITE": "1",
            "MPLBACKEND": "Agg",
            "MPLCONFIGDIR": f"{home}/.config/matplotlib",
            "IPYTHONDIR": f"{home}/.ipython",
            "JUPYTER_PLATFORM_DIRS": "1",
            "NUMBA_CACHE_DIR": f"{tmp}/.numba",
            "OPENBLAS_NUM_THREADS": "1",
            "OMP_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1",
            "NUMBA_NUM_THREADS": "1",
            "QUADGAIT_CACHE": f"{inside}/atlas" if inside else str(paths.atlas),
            "QUADGAIT_WARM": f"{inside}/warm" if inside else str(paths.warm),
            "QUADGAIT_MONITOR_FD": str(record_fd),
        }
        here = str(package_dir().parent)
        if here in os.environ.get("PYTHONPATH", "").split(os.pathsep):  # the grader's package came from PYTHONPATH
            env["PYTHONPATH"] = here  # (a checkout's src): the kernel imports that one too, not an installed one
        return env

    def connection_dir(self, paths: Paths) -> str:
        """The connection folder as the kernel sees it."""
        return f"{RUN}/ipc" if self.isolated else str(paths.ipc)

    def command(self, paths: Paths, env: dict, program: list, info_fd: int | None = None) -> list:
        """The command line that runs ``program`` (an argument list for the environment's Python)."""
        python = [sys.executable, *program]
        if not self.isolated:
            return python
        args = ["bwrap", "--unshare-all", "--unshare-user", "--disable-userns", "--die-with-parent"]
        args += ["--new-session", "--cap-drop", "ALL", "--unshare-pid", "--as-pid-1", "--hostname", "sandbox"]
        if info_fd is not None:
            args += ["--info-fd", str(info_fd)]
        args += ["--ro-bind", "/usr", "/usr"]
        for name in ("bin", "lib", "lib64", "sbin"):
            target = Path("/" + name)
            if target.is_symlink():
                args += ["--symlink", os.readlink(target), str(target)]
            elif target.is_dir():
                args += ["--ro-bind", str(target), str(target)]
        # the private folders first: a read-only folder inside one of them (a clone in /tmp) is mounted over it
        args += ["--proc", "/proc", "--dev", "/dev"]
        args += ["--size", str(TMPFS_BYTES), "--tmpfs", "/tmp", "--size", str(TMPFS_BYTES), "--tmpfs", HOME]
        for root in read_only_roots():
            args += ["--ro-bind", str(root), str(root)]
        args += ["--bind", str(paths.ipc), f"{RUN}/ipc"]
        for name in ("numba", "matplotlib"):  # not warm/atlas: the sandbox reads its atlases from its own, watched copy
            args += ["--ro-bind", str(paths.warm / name), f"{RUN}/warm/{name}"]
        args += ["--ro-bind", str(paths.atlas), f"{RUN}/atlas", "--chdir", HOME, "--clearenv"]
        for key, value in env.items():
            args += ["--setenv", key, value]
        return args + ["--", *python]


def _warm_stamp(bodies: list) -> str:
    """What the warm caches depend on: this Python, numba, the kernels' sources, the atlas's code, the bodies."""
    import numba  # start-up: only grading warms caches

    from .._kernel_cache import kernel_hash  # start-up: as above
    from ..atlas.core import build_id  # start-up: as above

    h = hashlib.sha256()
    h.update(f"{sys.version}|{numba.__version__}|{_version.__version__}|{platform.machine()}".encode())
    h.update(f"{kernel_hash()}|{build_id()}|{json.dumps(bodies, sort_keys=True)}|{WARM_UP}".encode())
    h.update((Path(__file__).parent / "warmup.py").read_bytes())
    return h.hexdigest()


def grading_dir() -> Path:
    from .._files import cache_dir  # start-up: as above

    return cache_dir() / "grading"


def warm_caches(launcher: Launcher, folder: Path | None = None, log=None, bodies=()) -> Path:
    """The folder of warm caches (``numba/``, ``atlas/``, ``matplotlib/``), filled first if it is not current.

    ``bodies`` (dicts of ``Params`` fields) are bodies whose atlas the cache
    must hold besides the default one.

    The warm-up runs in a sandbox like the ones it is for (or as a plain
    process without one), so that numba's cache is keyed on the paths the
    kernels will see. A few seconds when current; about a minute the first
    time on a machine.
    """
    from .._files import atomic_write, exclusive  # start-up: as above

    folder = Path(folder) if folder is not None else grading_dir() / "warm"
    bodies = sorted((dict(b) for b in bodies), key=lambda b: json.dumps(b, sort_keys=True))
    stamp = _warm_stamp(bodies)
    with exclusive(folder / "stamp"):
        try:
            if (folder / "stamp").read_text() == stamp:
                return folder
        except OSError:
            pass
        for name in ("numba", "atlas", "matplotlib"):
            (folder / name).mkdir(parents=True, exist_ok=True)
        if log:
            log("warming the sandbox's caches (numba's kernels, the default atlas): about a minute, once")
        _run_warm_up(launcher, folder, bodies)
        atomic_write(folder / "stamp", lambda fh: fh.write(stamp.encode()))
    return folder


def _run_warm_up(launcher: Launcher, folder: Path, bodies: list) -> None:
    with tempfile.TemporaryDirectory(prefix="quadgait-warm-") as tmp:
        tmp = Path(tmp)
        (tmp / "ipc").mkdir()
        (tmp / "home" / "tmp").mkdir(parents=True)
        paths = Paths(ipc=tmp / "ipc", warm=folder, atlas=folder / "atlas", home=tmp / "home")
        env = launcher.environment(paths, record_fd=-1)
        inside = f"{RUN}/warm" if launcher.isolated else str(folder)
        env |= {
            "NUMBA_CACHE_DIR": f"{inside}/numba",
            "MPLCONFIGDIR": f"{inside}/matplotlib",
            "QUADGAIT_CACHE": f"{RUN}/atlas" if launcher.isolated else str(folder / "atlas"),
            "QUADGAIT_WARM_BODIES": json.dumps(bodies),
        }
        cmd = launcher.command(paths, env, list(WARM_UP))
        if launcher.isolated:  # the warm folder, writable for once (it is read-only to kernels)
            cmd[cmd.index(str(paths.warm / "numba")) - 1] = "--bind"
            cmd[cmd.index(str(paths.warm / "matplotlib")) - 1] = "--bind"
            cmd[cmd.index(str(paths.atlas)) - 1] = "--bind"
        env_ = None if launcher.isolated else env
        run = subprocess.run(cmd, env=env_, capture_output=True, text=True, timeout=1800, cwd=str(paths.home))
        if run.returncode != 0:
            last = (run.stderr.strip().splitlines() or ["no message"])[-1]
            raise RuntimeError(f"the sandbox's warm-up failed: {last[:300]}")


def new_paths(root: Path, warm: Path, tag: str) -> Paths:
    """Folders for one kernel under ``root``: its connection folder, its copy of the atlas cache."""
    base = Path(tempfile.mkdtemp(prefix=f"{tag}-", dir=root))
    for sub in ("ipc", "atlas", "home/tmp"):
        (base / sub).mkdir(parents=True)
    for f in (warm / "atlas").glob("*.npz"):  # a copy per submission: the grader watches who opens it
        shutil.copy2(f, base / "atlas" / f.name)
    os.chmod(base / "ipc", 0o700)
    return Paths(ipc=base / "ipc", warm=warm, atlas=base / "atlas", home=base / "home")


def describe(launcher: Launcher) -> str:
    return json.dumps({"isolated": launcher.isolated, "roots": [str(r) for r in read_only_roots()]})
