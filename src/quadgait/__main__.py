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
        from .cli import flush_streams, main, silence, write_failed  # imported once Ctrl-C is deferred: start-up too

        _interrupt.check()
    except KeyboardInterrupt:
        return _interrupt.report()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's --help, --version (0) or a usage error (2), already printed
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    except BrokenPipeError:  # the reader of the help went away (`--help | head`): quietly, as other tools do
        silence(sys.stdout)
        code = 141
    except OSError as exc:  # argparse could not write its help, version or usage message
        code = write_failed("", exc)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # what is left is shutting down, which a Ctrl-C must not break
    code = flush_streams(code)
    if code == 0 and _interrupt.pending():  # it came after the command's last step: still an interrupted command
        return _interrupt.report()
    return code


if __name__ == "__main__":
    raise SystemExit(run())
