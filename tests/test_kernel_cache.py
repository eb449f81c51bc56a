"""numba's cache of the kernels is cleared when a module compiled into them changes (quadgait._kernel_cache)."""

import os

import pytest

from quadgait import _kernel_cache as kc


def _package(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    (pkg / "kernels.py").write_text("from numba import njit\nfrom .helpers import f\nfrom . import consts\n")
    (pkg / "helpers.py").write_text("def f(x):\n    return x\n")
    (pkg / "consts.py").write_text("A = 1\n")
    (pkg / "plots.py").write_text("import matplotlib\n")
    return pkg


def _cached(pkg, name):
    for suffix in (".py311.nbi", ".py311.1.nbc"):
        (pkg / "__pycache__" / f"kernels.{name}-3{suffix}").write_bytes(b"compiled")


def _left(pkg):
    return sorted(p.name for p in (pkg / "__pycache__").iterdir() if p.suffix in (".nbi", ".nbc"))


def test_the_kernel_sources_are_the_kernel_modules_and_what_they_import(tmp_path):
    pkg = _package(tmp_path)
    assert [p.name for p in kc.kernel_sources(pkg)] == ["consts.py", "helpers.py", "kernels.py"]
    assert {p.name for p in kc.kernel_sources()} >= {"stride.py", "_steps.py", "dynamics.py", "_generated.py"}


def test_a_change_in_an_imported_module_clears_the_cache_and_nothing_else_does(tmp_path):
    pkg = _package(tmp_path)
    _cached(pkg, "a")
    assert kc.check(pkg)  # no stamp yet: the cache's sources are unknown
    assert _left(pkg) == []
    _cached(pkg, "b")
    assert not kc.check(pkg) and len(_left(pkg)) == 2  # same sources: kept
    (pkg / "plots.py").write_text("import matplotlib.pyplot\n")
    assert not kc.check(pkg) and len(_left(pkg)) == 2  # a module no kernel uses
    (pkg / "helpers.py").write_text("def f(x):\n    return 2 * x\n")
    assert kc.check(pkg) and _left(pkg) == []  # a function compiled into a kernel changed
    _cached(pkg, "c")
    (pkg / "consts.py").write_text("A = 2\n")
    assert kc.check(pkg) and _left(pkg) == []  # a constant compiled into a kernel changed


def test_a_read_only_cache_folder_is_left_alone(tmp_path):
    pkg = _package(tmp_path)
    _cached(pkg, "a")
    (pkg / "__pycache__").chmod(0o500)
    try:
        if os.access(pkg / "__pycache__", os.W_OK):
            pytest.skip("root may write into any folder")
        assert not kc.check(pkg) and len(_left(pkg)) == 2
    finally:
        (pkg / "__pycache__").chmod(0o700)
