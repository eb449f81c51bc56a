"""Files: atomic ``.npz`` writes, safe loads (no pickle), the cache folder and a lock between processes."""

from __future__ import annotations

import contextlib
import fcntl
import logging
import os
import tempfile
from pathlib import Path

import numpy as np

_log = logging.getLogger("quadgait")


def cache_dir() -> Path:
    """``$QUADGAIT_CACHE`` if set, else ``~/.cache/quadgait``."""
    return Path(os.environ.get("QUADGAIT_CACHE") or Path.home() / ".cache" / "quadgait")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The process's file-creation mask, read once (reading it means setting it, which is not thread-safe).
_UMASK = _umask()


def check_writable(path, make_folders: bool = True, store: bool = False) -> Path:
    """``path`` as a ``Path`` if it can be written; else ``ValueError`` naming what is wrong (before any work starts).

    Refused: a folder (unless ``store``: a store that is a folder, such as a Zarr map, may exist and is
    resumed), an existing read-only file (it is not replaced), a path under a file, a folder that cannot be
    written to, and (with ``make_folders=False``, for a command's ``--out``: a mistyped folder is refused, not
    made) a folder that does not exist. The folder is tried by making (and removing) a temporary file in it, so
    a read-only mount or a folder of ``/proc`` is refused as well, also for root.
    """
    path = Path(path)
    if path.is_dir() and not store:
        raise ValueError(f"{path}: is a folder, not a file")
    # a file without write permission is kept, even for a user (root) whom the system would let replace it
    if path.exists() and not path.is_dir() and (not path.stat().st_mode & 0o222 or not os.access(path, os.W_OK)):
        raise ValueError(f"{path}: the file is read-only; it is not replaced")
    folder = path.parent
    if not make_folders and not folder.exists():
        raise ValueError(f"{path}: the folder {folder} does not exist (make it first; it is not made for you)")
    while not folder.exists():  # the first folder that exists must be writable (the others are made)
        folder = folder.parent
    if not folder.is_dir():
        raise ValueError(f"{path}: {folder} is a file, not a folder")
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise ValueError(f"{path}: the folder {folder} cannot be written to ({exc.strerror or exc})") from None
    return path


def atomic_write(path, write) -> Path:
    """Write a file with ``write(fh)`` (``fh`` open in binary mode): a temporary file in the same folder, then a rename.

    The temporary file is unique (several threads or processes may write the
    same path at once; each reader sees one complete file), flushed to disk
    before the rename. An interrupted or failed write leaves the previous
    file (or none), never a partial one. A path that cannot be written is a
    ``ValueError`` (:func:`check_writable`).
    """
    path = check_writable(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise ValueError(f"{path}: cannot write there ({exc.strerror or exc})") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes the file private; give it the usual permissions
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def atomic_savez(path, data: dict) -> Path:
    """Write the arrays ``data`` to ``path`` (``.npz``) atomically (:func:`atomic_write`)."""
    return atomic_write(path, lambda fh: np.savez(fh, **data))


def load_npz(path, what: str = "file") -> dict:
    """All arrays of an ``.npz`` file, loaded without pickle; a ``ValueError`` names the file and the problem."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no {what} there" + (" (a folder is)" if path.is_dir() else ""))
    try:
        with open(path, "rb") as fh:
            if fh.read(4) != b"PK\x03\x04":  # np.load would take anything else for pickled data
                raise ValueError(f"{path}: not a readable {what} (not an .npz file: no zip archive)")
            fh.seek(0)
            with np.load(fh, allow_pickle=False) as f:
                return {k: f[k] for k in f.files}
    except ValueError as exc:
        if str(exc).startswith(str(path)):
            raise
        raise ValueError(f"{path}: not a readable {what} ({exc})") from None
    except Exception as exc:  # zipfile.BadZipFile, EOFError, OSError, ...
        raise ValueError(f"{path}: not a readable {what} ({type(exc).__name__}: {exc})") from None


@contextlib.contextmanager
def exclusive(path):
    """Hold an exclusive lock on ``path`` (a lock file ``.<name>.lock`` next to it) between processes.

    Used around "load, else build and save" so that processes asking for the
    same cached file at once build it once; the others wait, then load it.
    """
    lock = Path(path).with_name(f".{Path(path).name}.lock")
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        fh = open(lock, "a")  # noqa: SIM115 - closed below
    except OSError:  # a folder that cannot be written to: no lock (and the save will say why it failed)
        yield
        return
    with fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def cached(path, load, build, save, what: str, rebuild: bool = False):
    """``load(path)`` if that works, else ``build()``, saved with ``save(path, value)``: the one cache rule.

    Under :func:`exclusive`, so processes asking at once build once. A file
    that does not load (``ValueError``: stale, corrupt, the wrong kind) is
    rebuilt, and a value that cannot be saved is returned anyway; either is
    said in one line on the logger ``quadgait``.
    """
    path = Path(path)
    with exclusive(path):
        if not rebuild and path.exists():
            try:
                return load(path)
            except ValueError as exc:
                _log.warning("quadgait: rebuilding the cached %s: %s", what, exc)
        value = build()
        try:
            save(path, value)
        except (ValueError, OSError) as exc:  # the value is good; only the cache could not keep it
            _log.warning("quadgait: the %s was built but not cached: %s", what, exc)
    return value
