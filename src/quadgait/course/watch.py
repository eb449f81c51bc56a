"""Linux inotify, read from the grader's side: who opened the atlas cache, who wrote into the connection folder.

The events are the kernel's (the operating system's), not the sandbox's, so
nothing a submission does inside its sandbox hides them: a read of the
package's cache files by any means (``np.load``, ``open``, ``mmap``) is an
``IN_OPEN`` on the grader's copy of that folder.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import errno
import os
import select
import struct

IN_MODIFY, IN_ATTRIB, IN_OPEN = 0x002, 0x004, 0x020
IN_MOVED_FROM, IN_MOVED_TO, IN_CREATE, IN_DELETE = 0x040, 0x080, 0x100, 0x200
#: Any change to a folder's entries or their contents.
CHANGES = IN_MODIFY | IN_ATTRIB | IN_MOVED_FROM | IN_MOVED_TO | IN_CREATE | IN_DELETE
_IN_NONBLOCK, _IN_CLOEXEC = 0o4000, 0o2000000
_EVENT = struct.Struct("iIII")


def _libc():
    return ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)


def available() -> bool:
    """Whether this system has inotify (Linux)."""
    try:
        return hasattr(_libc(), "inotify_init1")
    except OSError:
        return False


class NoWatch:
    """What stands for a :class:`Watch` where there is no inotify: no events (the guide says what is then lost)."""

    def events(self, timeout: float = 0.0) -> list:
        return []

    def close(self) -> None:
        pass


def watch(path, mask: int):
    """A :class:`Watch` of ``path``, or a :class:`NoWatch` where the system has no inotify."""
    return Watch(path, mask) if available() else NoWatch()


class Watch:
    """The events ``mask`` on the folder ``path`` (not recursive), read with :meth:`events`."""

    def __init__(self, path, mask: int):
        libc = _libc()
        fd = libc.inotify_init1(_IN_NONBLOCK | _IN_CLOEXEC)
        if fd < 0:
            raise OSError(ctypes.get_errno(), "inotify_init1 failed")
        self.fd = fd
        if libc.inotify_add_watch(fd, os.fsencode(path), mask) < 0:
            err = ctypes.get_errno()
            os.close(fd)
            raise OSError(err, f"cannot watch {path}")

    def events(self, timeout: float = 0.0) -> list[tuple[int, str]]:
        """``(mask, file name)`` of every event since the last call (waiting up to ``timeout`` seconds for one)."""
        out = []
        if timeout > 0:
            select.select([self.fd], [], [], timeout)
        while True:
            try:
                data = os.read(self.fd, 65536)
            except BlockingIOError:
                return out
            except OSError as exc:
                if exc.errno == errno.EINTR:
                    continue
                raise
            i = 0
            while i + _EVENT.size <= len(data):
                _wd, mask, _cookie, length = _EVENT.unpack_from(data, i)
                name = data[i + _EVENT.size : i + _EVENT.size + length].rstrip(b"\0")
                out.append((mask, os.fsdecode(name)))
                i += _EVENT.size + length

    def close(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
