"""Files: atomic ``.npz`` writes, safe loads (no pickle), the cache folder and a lock between processes."""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path

import numpy as np


def cache_dir() -> Path:
    """``$QUADGAIT_CACHE`` if set, else ``~/.cache/quadgait``."""
    return Path(os.environ.get("QUADGAIT_CACHE") or Path.home() / ".cache" / "quadgait")


def atomic_write(path, write) -> Path:
    """Write a file with ``write(fh)`` (``fh`` open in binary mode): a temporary file in the same folder, then a rename.

    An interrupted or failed write leaves the previous file (or none), never a partial one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp{path.suffix}")
    try:
        with open(tmp, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def atomic_savez(path, data: dict) -> Path:
    """Write the arrays ``data`` to ``path`` (``.npz``) atomically (:func:`atomic_write`)."""
    return atomic_write(path, lambda fh: np.savez(fh, **data))


def load_npz(path, what: str = "file") -> dict:
    """All arrays of an ``.npz`` file, loaded without pickle; a ``ValueError`` names the file and the problem."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no {what} there")
    try:
        with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    except Exception as exc:  # zipfile.BadZipFile, EOFError, ValueError (pickled), OSError
        raise ValueError(f"{path}: not a readable {what} ({type(exc).__name__}: {exc})") from None


@contextlib.contextmanager
def exclusive(path):
    """Hold an exclusive lock on ``path`` (a lock file ``.<name>.lock`` next to it) between processes.

    Used around "load, else build and save" so that processes asking for the
    same cached file at once build it once; the others wait, then load it.
    """
    lock = Path(path).with_name(f".{Path(path).name}.lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
