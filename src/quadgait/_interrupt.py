"""Ctrl-C that waits for a safe moment: a flag set by the signal, raised as ``KeyboardInterrupt`` from Python code.

Python's default SIGINT handler raises ``KeyboardInterrupt`` at whatever
bytecode runs next. Inside a compiled kernel that is the moment numba's
dispatcher returns its result, which then fails with ``SystemError: ...
returned a result with an exception set``; during the first kernel call of a
process it is somewhere inside numba's compiler or cache loader, and
unwinding from there can crash the process (a segmentation fault). Under
:func:`deferred` the signal only sets a flag; :func:`check`, called by the
stride functions between kernel calls (thousands of times a second), raises
``KeyboardInterrupt`` there, where unwinding is safe. The command line runs
every command under :func:`deferred`; worker processes ignore SIGINT
(:func:`ignore_in_worker`) and leave the decision to their parent.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

_pending = False


def _flag(signum, frame):
    global _pending
    _pending = True


def check() -> None:
    """Raise ``KeyboardInterrupt`` if Ctrl-C came while :func:`deferred` was active (and forget it)."""
    global _pending
    if _pending:
        _pending = False
        raise KeyboardInterrupt


def pending() -> bool:
    """Whether a Ctrl-C has come and not been raised yet."""
    return _pending


def install():
    """Defer Ctrl-C from now on (main thread only): it sets the flag. Returns the handler it replaced (or ``None``)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGINT, _flag)


@contextlib.contextmanager
def deferred():
    """Within this block (main thread only), Ctrl-C sets a flag that :func:`check` raises at a safe moment.

    A Ctrl-C that came before the block (while deferred already) is kept; one
    after the last :func:`check` inside it is raised as the block ends.
    """
    old = install()
    try:
        yield
        check()
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)


#: What an interrupted command says it left, where that is not "no partial file" (the sweep keeps what finished).
LEFT = {"sweep": "the finished bodies are kept in the store: run the same command again to resume"}


def report(command: str = "") -> int:
    """Say on standard error that ``command`` was interrupted; returns the exit code for it, 130."""
    left = LEFT.get(command, "no partial file was left")
    print(f"quadgait{' ' + command if command else ''}: interrupted; {left}", file=sys.stderr)
    return 130


def ignore_in_worker() -> None:
    """Initializer of worker processes: SIGINT is their parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


__all__ = ["LEFT", "check", "deferred", "ignore_in_worker", "install", "pending", "report"]
