"""``python -m quadgait`` (and the ``quadgait`` script): the command line, with Ctrl-C deferred from the start.

The package's modules take a second to import (numba's kernels); a Ctrl-C
then is taken like any other (``quadgait._interrupt``): one line, exit
code 130.
"""

import signal
import sys

from . import _interrupt


def run(argv=None) -> int:
    """Defer Ctrl-C, import the command line, run it; returns the exit code."""
    _interrupt.install()
    try:
        from .cli import main, silence_stdout  # imported here, once Ctrl-C is deferred: start-up is covered too

        _interrupt.check()
    except KeyboardInterrupt:
        return _interrupt.report()
    code = main(argv)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # what is left is shutting down, which a Ctrl-C must not break
    try:
        sys.stdout.flush()
    except BrokenPipeError:  # the reader went away (`... | head`): no traceback at exit
        silence_stdout()
    if code == 0 and _interrupt.pending():  # it came after the command's last step: still an interrupted command
        return _interrupt.report()
    return code


if __name__ == "__main__":
    raise SystemExit(run())
