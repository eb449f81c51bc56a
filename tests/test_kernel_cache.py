"""numba's cache of the kernels goes stale when a module compiled into them changes (quadgait._kernel_cache)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from quadgait import _kernel_cache as kc
from quadgait.stride import orbit as stride

SRC = Path(kc.__file__).parents[1]


def _package(tmp_path, kernel_line="from ._kernel_cache import kernel"):
    """A package ``pkg`` with the kernel decorator, a kernel module, what it imports and a module it does not."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    shutil.copy(kc.__file__, pkg / "_kernel_cache.py")
    (pkg / "kernels.py").write_text(
        f"{kernel_line}\nfrom .helpers import f\nfrom . import consts\n\n\n"
        "@kernel\ndef g(x):\n    return f(x) + consts.A\n"
    )
    (pkg / "helpers.py").write_text("from numba import njit\n\n\n@njit\ndef f(x):\n    return x\n")
    (pkg / "consts.py").write_text("A = 1.0\n")
    (pkg / "plots.py").write_text("import matplotlib\n")
    return pkg


def _run(pkg) -> str:
    """``g(1.0)`` in a fresh process, and whether numba compiled it there or loaded it from its cache."""
    code = "from pkg.kernels import g; print(g(1.0), 'compiled' if g.stats.cache_misses else 'cached')"
    env = {**os.environ, "PYTHONPATH": str(pkg.parent), "PYTHONDONTWRITEBYTECODE": "1"}
    env.pop("NUMBA_CACHE_DIR", None)
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout


def test_the_kernel_sources_are_the_kernel_modules_and_what_they_import(tmp_path):
    pkg = _package(tmp_path)
    assert [p.name for p in kc.kernel_sources(pkg)] == ["consts.py", "helpers.py", "kernels.py"]
    assert {p.name for p in kc.kernel_sources()} >= {"orbit.py", "_steps.py", "dynamics.py", "_generated.py"}
    assert "_kernel_cache.py" not in {p.name for p in kc.kernel_sources()}


def test_the_hash_moves_with_a_module_compiled_in_and_with_nothing_else(tmp_path):
    pkg = _package(tmp_path)
    before = kc.kernel_hash(pkg)
    (pkg / "plots.py").write_text("import matplotlib.pyplot\n")
    assert kc.kernel_hash(pkg) == before  # a module no kernel uses
    (pkg / "consts.py").write_text("A = 2.0\n")
    assert kc.kernel_hash(pkg) != before


def test_the_package_s_kernels_carry_the_hash_in_numba_s_stamp():
    stamp = stride._stride._cache._cache_file._source_stamp
    assert isinstance(stamp, tuple) and stamp[1] == kc.kernel_hash()


def test_a_change_in_a_module_compiled_into_a_kernel_compiles_it_again(tmp_path):
    """By numba's rule alone the second and third runs would print the old value, loaded from the cache."""
    pkg = _package(tmp_path)
    assert _run(pkg).split() == ["2.0", "compiled"]
    assert _run(pkg).split() == ["2.0", "cached"]
    (pkg / "helpers.py").write_text("from numba import njit\n\n\n@njit\ndef f(x):\n    return 2 * x\n")
    assert _run(pkg).split() == ["3.0", "compiled"]  # a function compiled into the kernel changed
    (pkg / "consts.py").write_text("A = 2.0\n")
    assert _run(pkg).split() == ["4.0", "compiled"]  # a constant compiled into the kernel changed
    (pkg / "plots.py").write_text("import matplotlib.pyplot\n")
    assert _run(pkg).split() == ["4.0", "cached"]  # a module no kernel uses: the cache holds


def test_importing_the_package_writes_nothing(tmp_path):
    """``import quadgait`` (a copy of it, which the other test processes do not touch) leaves its folder as it was."""
    shutil.copytree(SRC / "quadgait", tmp_path / "quadgait", ignore=shutil.ignore_patterns("__pycache__"))

    def tree():
        return {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*")}

    before = tree()
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "PYTHONDONTWRITEBYTECODE": "1"}
    code = f"import quadgait; assert quadgait.__file__.startswith({str(tmp_path)!r}); quadgait.__version__"
    subprocess.run([sys.executable, "-c", code], env=env, check=True)
    assert tree() == before
