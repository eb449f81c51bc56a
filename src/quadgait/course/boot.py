"""The first program in a grading sandbox: lay out the warm caches, then run the Jupyter kernel in-process.

``python -m quadgait.course.boot CONNECTION_FILE`` copies the warm numba
cache and matplotlib's font list from the read-only folder
``$QUADGAIT_WARM`` into the sandbox's own writable folders
(``$NUMBA_CACHE_DIR``, ``$MPLCONFIGDIR``: numba uses a cache only where it
could also write one), then starts an IPython kernel on the connection
file. Nothing of the student's runs before the grader's first cell, which
arms the kernel (:func:`quadgait.course.monitor.arm`).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path


def lay_out_caches() -> None:
    warm = os.environ.get("QUADGAIT_WARM")
    if not warm:
        return
    for name, env in (("numba", "NUMBA_CACHE_DIR"), ("matplotlib", "MPLCONFIGDIR")):
        src, dst = Path(warm) / name, os.environ.get(env)
        if dst and src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        raise SystemExit("usage: python -m quadgait.course.boot CONNECTION_FILE")
    lay_out_caches()
    from ipykernel.kernelapp import IPKernelApp  # start-up: after the caches are in place

    app = IPKernelApp.instance()
    app.initialize(["-f", argv[0], "--HistoryManager.enabled=False", "--IPKernelApp.quiet=True"])
    app.start()


if __name__ == "__main__":
    main()
