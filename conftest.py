"""Every test run uses its own empty atlas cache, never ``~/.cache/quadgait``.

``QUADGAIT_CACHE`` is set when pytest starts, before any test or notebook
kernel runs, so the kernels that nbmake starts inherit it: the unit tests
build the default atlas once and the chapters load it from there. Set
``QUADGAIT_TEST_CACHE`` to a folder to keep that cache between runs (faster
reruns while developing); otherwise a temporary folder is used and removed.
"""

import os
import shutil
import tempfile

_made = []


def pytest_configure(config):
    keep = os.environ.get("QUADGAIT_TEST_CACHE")
    if keep:
        os.makedirs(keep, exist_ok=True)
        os.environ["QUADGAIT_CACHE"] = keep
    elif not hasattr(config, "workerinput"):  # the controller makes the folder; xdist workers inherit it
        folder = tempfile.mkdtemp(prefix="quadgait-test-cache-")
        _made.append(folder)
        os.environ["QUADGAIT_CACHE"] = folder


def pytest_unconfigure(config):
    for folder in _made:
        shutil.rmtree(folder, ignore_errors=True)
