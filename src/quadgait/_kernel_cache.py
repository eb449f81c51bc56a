"""The package's compiled kernels, cached by numba, stale when any module compiled into them changes.

numba caches a compiled function next to its source (or in a user cache
folder where that cannot be written) and finds the cache stale by that one
file's contents. A kernel compiles the functions it calls, and the module
constants it reads, into itself (``stride._stride`` holds a copy of
``dynamics.rhs`` and of the DOP853 tableau), so by numba's rule alone it
would keep its old machine code after a change to ``dynamics.py`` only.

:func:`kernel` is ``numba.njit`` with the package's options and a cache
whose stamp is that file's plus :func:`kernel_hash`, the hash of every
module that defines kernels and every package module they import. numba
compares the stamp when it loads a cache, so its own check finds the
kernels stale after a change to any module compiled into them, and
compiles them again. Nothing is hashed, written or deleted when
``quadgait`` is imported: the hash is taken when the first kernel module
is imported, and numba writes its cache when it compiles.
"""

from __future__ import annotations

import functools
import hashlib
import re
from pathlib import Path

import numba
from numba import njit

#: The package folder.
PACKAGE = Path(__file__).parent
_IMPORT = re.compile(rb"^from (\.+)([\w.]*) import (\([^)]*\)|[\w, ]+)", re.MULTILINE)
_DEFINES = re.compile(rb"^from \.+_kernel_cache import|\bnjit\b", re.MULTILINE)


def _modules(package: Path) -> dict:
    """``dotted name -> (path, source)`` of every module of ``package`` and its subpackages (``""`` is its top)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package).with_suffix("").parts
        if "__pycache__" in parts:
            continue
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = (path, path.read_bytes())
    return out


def _imported(name: str, is_package: bool, level: bytes, module: bytes, names: bytes) -> list:
    """The module a relative import in module ``name`` names, then the names it imports as modules of it."""
    base = name.split(".") if is_package else name.split(".")[:-1]
    base = base[: len(base) - (len(level) - 1)] if len(level) > 1 else base
    target = ".".join([*filter(None, base), *filter(None, module.decode().split("."))])
    # "from .x import y" names module x (and x.y if x is a package); "from . import a, b" names modules a and b
    imported = [n.split()[0] for n in names.decode().strip("()").split(",") if n.strip()]  # "a as b" imports a
    subs = [f"{target}.{n}".lstrip(".") for n in imported]
    return [target, *subs]


def kernel_sources(package: Path = PACKAGE) -> list:
    """The modules of ``package`` that define kernels (:func:`kernel`, ``njit``) and the package modules they import."""
    # this module makes the kernels but is not compiled into them
    modules = {k: v for k, v in _modules(package).items() if k != Path(__file__).stem}
    todo = [name for name, (_, text) in modules.items() if _DEFINES.search(text)]
    seen = set()
    while todo:
        name = todo.pop()
        if name in seen or name not in modules:
            continue
        seen.add(name)
        path, text = modules[name]
        for level, mod, names in _IMPORT.findall(text):
            target, *subs = _imported(name, path.name == "__init__.py", level, mod, names)
            found = [t for t in subs if t in modules]
            # a package is compiled in only if a name is taken from it, not just its modules
            todo.extend(found if len(found) == len(subs) else [target, *found])
    return sorted(modules[name][0] for name in seen)


def kernel_hash(package: Path = PACKAGE) -> str:
    """SHA-256 of :func:`kernel_sources` (their paths in the package and their contents)."""
    h = hashlib.sha256()
    for path in kernel_sources(package):
        h.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def _stamp() -> str:
    return kernel_hash()


def kernel(func=None, *, contract: bool = True):
    """``numba.njit`` with a cache, NumPy's error model and (``contract``) fused multiply-adds, stamped as above.

    Use as ``@kernel``, ``@kernel(contract=False)`` or ``kernel(f)``.
    """
    options = {"cache": True, "error_model": "numpy", **({"fastmath": {"contract"}} if contract else {})}

    def make(f):
        dispatcher = njit(**options)(f)
        index = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
        if not hasattr(index, "_source_stamp"):  # numba's cache is private API: refuse rather than go stale
            raise RuntimeError(f"numba {numba.__version__} keeps its cache otherwise: update quadgait._kernel_cache")
        index._source_stamp = (index._source_stamp, _stamp())
        return dispatcher

    return make if func is None else make(func)
