"""Keep numba's on-disk cache of the package's kernels in step with their sources.

numba caches a compiled function next to its source file and checks only
that file's time stamp. A kernel compiles the functions it calls, and the
module constants it reads, into itself (``stride._stride`` holds a copy of
``dynamics.rhs`` and of the DOP853 tableau), so it keeps its old machine
code when only one of those other modules changes: after a ``git pull``
that touches ``dynamics.py`` alone, the strides would still use the old
dynamics. :func:`check`, run when the package is imported, hashes the
modules that define kernels and every package module they import, and
when the hash differs from the one stored with the cache it removes the
cache files first, so that every kernel is compiled again.

An installed package is rewritten whole on an upgrade, which numba notices
by itself; where the cache folder cannot be written, :func:`check` does
nothing.
"""

from __future__ import annotations

import hashlib
import os
import re
import uuid
from pathlib import Path

#: The package folder.
PACKAGE = Path(__file__).parent
#: The file in ``__pycache__`` with the hash of the sources the cached kernels were compiled from.
STAMP = "quadgait-kernels.sha256"
_IMPORT = re.compile(rb"^from \.(\w*) import ([\w, ()]+)", re.MULTILINE)


def kernel_sources(package: Path = PACKAGE) -> list:
    """The modules of ``package`` that define kernels (they mention ``njit``) and the package modules they import."""
    modules = {p.stem: p.read_bytes() for p in package.glob("*.py")}
    todo = [name for name, text in modules.items() if b"njit" in text]
    seen = set()
    while todo:
        name = todo.pop()
        if name in seen or name not in modules:
            continue
        seen.add(name)
        for mod, names in _IMPORT.findall(modules[name]):
            # "from .x import y" names module x; "from . import a, b" names modules a and b
            targets = [mod.decode()] if mod else re.findall(r"\w+", names.decode())
            todo.extend(t for t in targets if t in modules)
    return sorted(package / f"{name}.py" for name in seen)


def kernel_hash(package: Path = PACKAGE) -> str:
    """SHA-256 of :func:`kernel_sources` (their names and contents)."""
    h = hashlib.sha256()
    for path in kernel_sources(package):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def check(package: Path = PACKAGE) -> bool:
    """Remove ``package``'s numba cache files if they were compiled from other sources; whether any were removed."""
    cache = package / "__pycache__"
    stamp = cache / STAMP
    want = kernel_hash(package)
    try:
        if stamp.read_text() == want:
            return False
    except OSError:  # no stamp yet, or not readable
        pass
    removed = False
    try:
        cache.mkdir(exist_ok=True)
        for f in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
            f.unlink(missing_ok=True)
            removed = True
        tmp = cache / f".{STAMP}.{uuid.uuid4().hex[:8]}"
        tmp.write_text(want)
        os.replace(tmp, stamp)  # atomic: a process importing at the same time reads the old or the new hash
    except OSError:  # a read-only installation: numba keeps its own cache elsewhere
        return False
    return removed
