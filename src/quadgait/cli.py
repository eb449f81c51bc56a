"""Command line: ``python -m quadgait ...`` (or the ``quadgait`` script).

Commands
--------
``info``
    Version, parameters and the layout of ``Z``.
``pronking --dx DX [--out FILE.npy]``
    Find a pronking gait at apex speed ``DX`` from hopping in place; print
    its unknowns and residual, optionally save ``Z`` (atomically).
``residual FILE.npy``
    Residual of a saved ``Z`` (a ``.npy`` file holding 22 numbers).
``atlas --out atlas.npz [--max-speed 10] [--jobs N] [--time-limit SECONDS] [--quiet]``
    Build the atlas of all gait families from hopping in place, print its
    summary and junction table, and write it atomically (an interrupted run
    leaves no file behind).
``sweep --lb 0.35:0.65:31 --kr 0.5:2:31 [--J 2 | --J START:STOP:N] --out map.zarr [--jobs N | --scheduler ADDRESS]``
    A body map: the atlas of every body of the grid, summarized, written to
    a Zarr store body by body (:func:`quadgait.maps.morphology.body_map`).
    ``START:STOP:N`` is ``N`` evenly spaced values including both ends; a
    single number is a one-value axis. Running it again resumes: finished
    bodies are skipped. ``--scheduler`` runs the bodies on a Dask cluster.
    Needs the extra ``quadgait[maps]``.
``grade SUBMISSIONS_DIR --out grades.csv [--autograder DIR] [--timeout S] [--jobs N] [--no-sandbox] [--quiet]``
    Grade every notebook of a folder against the course's autograder (built
    by ``make course``), each in a sandbox of its own, each cell with
    ``--timeout`` seconds: a gradebook with one row per notebook, and a
    feedback file per notebook (:mod:`quadgait.course`). Needs the extra
    ``quadgait[course]``. The teacher's options
    (:mod:`quadgait.course.gradebook`): ``--only STUDENT`` and
    ``--assignment NAME`` (each may be given again) regrade just those
    notebooks into the existing gradebook; ``--deadline 2027-01-15T23:59``
    (ISO 8601, local time) and ``--collected collected.csv`` mark late
    notebooks; ``--manual manual.csv`` merges hand-graded points;
    ``--roster roster.csv --format canvas|gradescope [--export FILE]``
    writes the gradebook that Canvas or Gradescope imports (default
    ``<out>-<format>.csv``); ``--packet DIR`` writes the TA's packet
    (:mod:`quadgait.course.packet`).
"""

from __future__ import annotations

import argparse
import errno
import importlib.util
import os
import socket
import sys
import threading
import time
import warnings
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np

from ._checks import MAX_JOBS
from ._files import atomic_write, check_writable
from ._interrupt import deferred, pending, report
from ._version import __version__
from .atlas.builder import build_atlas
from .atlas.curves import CURVE_KINDS, bifurcation_curves, save_curves
from .atlas.storage import cached_atlas, save_atlas
from .course import teacher
from .course.gradebook import DEFAULT_AUTOGRADER, FORMATS, TIMEOUT, export, grade
from .course.packet import packet
from .gaits.families import SPEED_BOUND
from .gaits.seeds import find_pronking
from .maps.morphology import body_map
from .maps.store import MAX_BODIES, axis_length
from .model.layout import Z_NAMES, check_z
from .model.params import BODY_PARAMETERS, RANGES, Params
from .stride.orbit import residual


def _finite_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not np.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def _positive_float(text: str) -> float:
    v = _finite_float(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def _jobs(text: str) -> int:
    v = _positive_int(text)
    if v > MAX_JOBS:
        raise argparse.ArgumentTypeError(f"expected a positive integer at most {MAX_JOBS}, got {text!r}")
    return v


def _axis(name: str):
    """An argparse type for one grid axis: the text, checked (its values are made by the sweep, once the size of
    the whole grid is known to be allowed)."""

    def parse(text: str) -> str:
        try:
            axis_length(name, text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc).split(": ", 1)[1]) from None
        return text

    return parse


#: What a command needs beyond the core dependencies: ``command -> (extra, modules)``.
_EXTRAS = {
    "sweep": ("maps", ("xarray", "zarr")),
    "scheduler": ("maps", ("dask", "distributed")),
    "grade": ("course", ("zmq", "jupyter_client", "ipykernel", "IPython", "matplotlib")),
}


def _needs(what: str) -> None:
    """``ValueError`` (one line) if a module that ``what`` needs is not installed, naming the extra that has it."""
    extra, modules = _EXTRAS[what]
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        raise ValueError(
            f"this needs quadgait[{extra}], which is not installed (no {', '.join(missing)}): "
            f"pip install 'quadgait-{__version__}-py3-none-any.whl[{extra}]' with quadgait's wheel, "
            f"or pip install '.[{extra}]' in its checkout"
        )


def _load_z(path: str) -> np.ndarray:
    p = Path(path)
    if p.suffix != ".npy":
        raise ValueError(f"{path}: expected a .npy file holding Z (22 numbers)")
    if p.is_dir():
        raise ValueError(f"{path}: is a folder, not a .npy file")
    try:
        arr = np.load(p, allow_pickle=False)
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except (ValueError, OSError, EOFError) as exc:
        raise ValueError(f"{path}: not a readable .npy array ({type(exc).__name__}: {exc})") from None
    return check_z(arr)


def _save_z(path: str, z: np.ndarray) -> None:
    p = Path(path)
    if p.suffix != ".npy":
        raise ValueError(f"--out {path}: the file name must end in .npy")
    atomic_write(p, lambda fh: np.save(fh, z, allow_pickle=False))


def _print_z(z: np.ndarray) -> None:
    for name, v in zip(Z_NAMES, z, strict=True):
        print(f"  {name:>6} = {v: .12f}")


class _Parser(argparse.ArgumentParser):
    """argparse's parser, except that a failed write of its help, version or usage message raises ``OSError``
    (argparse ignores it, so ``--help > /dev/full`` would end with exit code 0 and nothing written)."""

    def _print_message(self, message, file=None):
        if message:
            file = file or sys.stderr
            file.write(message)
            file.flush()


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser (the book's CLI reference is generated from it)."""
    parser = _Parser(prog="quadgait", description=__doc__.split("\n")[0])
    parser.add_argument("--version", action="version", version=f"quadgait {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")
    sub.add_parser("info", help="version, parameters and the layout of Z", description="Version, parameters and Z.")
    p_pronk = sub.add_parser(
        "pronking", help="find a pronking gait at a given apex speed", description="Find a pronking gait."
    )
    p_pronk.add_argument("--dx", type=_finite_float, default=1.0, help="apex forward speed (default 1)")
    p_pronk.add_argument("--out", help="save Z to this .npy file (written atomically)")
    p_res = sub.add_parser("residual", help="residual of a saved Z", description="Residual of a saved Z.")
    p_res.add_argument("file", help=".npy file holding Z (22 numbers)")
    p_atlas = sub.add_parser(
        "atlas",
        help="build the atlas of all gait families",
        description="Build the atlas of all gait families, print its summary and write it atomically.",
    )
    p_atlas.add_argument("--out", required=True, help="output file (.npz)")
    p_atlas.add_argument(
        "--max-speed", type=_positive_float, default=SPEED_BOUND, help=f"largest apex speed (default {SPEED_BOUND:g})"
    )
    p_atlas.add_argument(
        "--jobs", type=_jobs, default=1, help=f"parallel processes, 1 to {MAX_JOBS} (default 1)", metavar="N"
    )
    p_atlas.add_argument(
        "--time-limit",
        type=_positive_float,
        default=None,
        metavar="SECONDS",
        help="stop with an error if the build takes longer (default: no limit)",
    )
    p_atlas.add_argument("--quiet", action="store_true", help="no progress bars")
    for name, meaning in (
        ("lb", "COM position: the hip is lb*L behind the COM"),
        ("kr", "hind/front leg stiffness ratio"),
        ("J", "torso pitch inertia"),
    ):
        default, (lo, hi) = getattr(Params(), name), RANGES[name]
        p_atlas.add_argument(
            f"--{name}", type=_finite_float, default=default, help=f"{meaning}, {lo:g} to {hi:g} (default {default:g})"
        )
    for add in (_add_sweep, _add_curves, _add_grade):  # the subcommands with parsers of their own
        add(sub)
    return parser


def _add_sweep(sub) -> None:
    p_sweep = sub.add_parser(
        "sweep",
        help="a body map: the atlases of a grid of bodies, to a Zarr store",
        description="The atlas of every body of a grid over lb, kr and J, summarized and written body by body "
        "to a Zarr store; running it again resumes where it stopped.",
    )
    for name, meaning in (
        ("lb", "COM position, 0 < lb < 1"),
        ("kr", "hind/front leg stiffness ratio, > 0"),
        ("J", "torso pitch inertia, > 0"),
    ):
        default = getattr(Params(), name)
        p_sweep.add_argument(
            f"--{name}",
            type=_axis(name),
            default=_axis(name)(f"{default:g}"),
            metavar="V|START:STOP:N",
            help=f"{meaning}: one value or N evenly spaced values from START to STOP (default {default:g})",
        )
    p_sweep.add_argument("--out", required=True, help="the map's Zarr store (a folder, name ending in .zarr)")
    p_sweep.add_argument(
        "--max-speed", type=_positive_float, default=SPEED_BOUND, help=f"largest apex speed (default {SPEED_BOUND:g})"
    )
    where = p_sweep.add_mutually_exclusive_group()
    where.add_argument(
        "--jobs", type=_jobs, default=1, help=f"local processes, 1 to {MAX_JOBS} (default 1)", metavar="N"
    )
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask scheduler (tcp://host:8786)")
    p_sweep.add_argument(
        "--max-bodies",
        type=_positive_int,
        default=MAX_BODIES,
        metavar="N",
        help=f"the most bodies the grid may have (default {MAX_BODIES}); a larger grid is refused at once",
    )
    p_sweep.add_argument("--quiet", action="store_true", help="no progress bar")


def _range(text: str) -> tuple:
    """``START:STOP`` as two finite numbers with START < STOP."""
    parts = text.split(":")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected START:STOP, got {text!r}")
    lo, hi = (_finite_float(t) for t in parts)
    if not lo < hi:
        raise argparse.ArgumentTypeError(f"expected START < STOP, got {text!r} (an empty or reversed range)")
    return lo, hi


def _add_curves(sub) -> None:
    p = sub.add_parser(
        "curves",
        help="the default atlas's special points followed in a body parameter, to an .npz file",
        description="Follow the folds, period doublings, branch points and tori of the default atlas's gait "
        "families in one body parameter (quadgait.bifurcation_curves) and write the curves atomically to an .npz "
        "file (quadgait.load_curves reads it).",
    )
    p.add_argument("--parameter", required=True, choices=list(BODY_PARAMETERS), help="the body parameter")
    p.add_argument(
        "--range", required=True, type=_range, metavar="START:STOP", help="the parameter's range (with its default)"
    )
    p.add_argument("--out", required=True, help="output file (.npz)")
    p.add_argument("--balanced", action="store_true", help="with --parameter lb: kr = (1 - lb)/lb along the curve")
    p.add_argument(
        "--kinds",
        default=",".join(CURVE_KINDS),
        metavar="K,K",
        help=f"which special points, comma-separated (default {','.join(CURVE_KINDS)})",
    )
    p.add_argument(
        "--jobs", type=_jobs, default=1, help=f"parallel processes, 1 to {MAX_JOBS} (default 1)", metavar="N"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _add_grade(sub) -> None:
    p_grade = sub.add_parser(
        "grade",
        help="grade a folder of assignment notebooks",
        description="Grade every .ipynb of a folder with the course's autograder; write a gradebook and feedback. "
        "Each notebook runs in a sandbox of its own (bubblewrap, Linux).",
    )
    p_grade.add_argument(
        "submissions", metavar="SUBMISSIONS_DIR", help="folder of notebooks, one per student and assignment"
    )
    p_grade.add_argument("--out", required=True, help="the gradebook to write (.csv)")
    p_grade.add_argument(
        "--autograder", default=str(DEFAULT_AUTOGRADER), help=f"the autograder folder (default {DEFAULT_AUTOGRADER})"
    )
    p_grade.add_argument(
        "--feedback", help="folder for the feedback files (default: a folder 'feedback' beside the gradebook)"
    )
    p_grade.add_argument(
        "--timeout", type=_positive_float, default=TIMEOUT, help=f"seconds per cell (default {TIMEOUT:g})"
    )
    p_grade.add_argument("--jobs", type=_jobs, default=2, help="notebooks graded at once (default 2)", metavar="N")
    p_grade.add_argument(
        "--no-sandbox",
        action="store_true",
        help="run the notebooks without a sandbox where there is none (the teacher's guide says what that risks)",
    )
    p_grade.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_teacher(p_grade)


def _deadline(text: str) -> str:
    try:
        teacher.deadline(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an ISO 8601 time such as 2027-01-15T23:59: {text!r}") from None
    return text


def _add_teacher(p_grade) -> None:
    """The teacher's options of ``grade``: regrading, the deadline, hand-graded points, the export."""
    add = p_grade.add_argument
    add("--only", action="append", metavar="STUDENT", help="regrade this student's notebooks into the gradebook")
    add("--assignment", action="append", metavar="NAME", help="regrade this assignment's notebooks into the gradebook")
    add("--deadline", type=_deadline, help="mark notebooks collected after it late (ISO 8601, local time)")
    add("--collected", metavar="CSV", help="collected.csv (file, time): when each notebook was collected")
    add("--manual", metavar="CSV", help="manual.csv (student, assignment, question, points, comment): points by hand")
    add("--roster", metavar="CSV", help="roster.csv (student, name, email, lms_id), for --format")
    add("--format", choices=FORMATS, help="also write the gradebook this learning system imports")
    add("--export", metavar="FILE", help="where --format writes (default: <out>-<format>.csv)")
    add("--packet", metavar="DIR", help="also write the TA's packet there (a page and a manual.csv per assignment)")


def _export_path(args) -> Path | None:
    """Where the export goes (checked, with the roster, before anything is graded); ``None`` without one."""
    if (args.format is None) != (args.roster is None) or (args.export and not args.format):
        raise ValueError("--roster and --format go together (and --export needs them): the roster's ids key the export")
    if args.format is None:
        return None
    out = Path(args.export) if args.export else Path(args.out).with_name(f"{Path(args.out).stem}-{args.format}.csv")
    if out.resolve() == Path(args.out).resolve():
        raise ValueError(f"--export {out}: that is the gradebook itself")
    check_writable(out, make_folders=False)
    return out


def _grade(args) -> None:
    check_writable(args.out, make_folders=False)  # before any notebook is run
    export_to = _export_path(args)
    roster = teacher.read_roster(args.roster) if export_to is not None else None
    if args.packet:
        check_writable(Path(args.packet) / "x.html")
    _needs("grade")
    rows = grade(
        args.submissions,
        args.out,
        autograder=args.autograder,
        timeout=args.timeout,
        jobs=args.jobs,
        feedback=args.feedback,
        progress=not args.quiet,
        no_sandbox=args.no_sandbox,
        only=args.only,
        assignment=args.assignment,
        deadline=args.deadline,
        collected=args.collected,
        manual=args.manual,
    )
    done = sum(1 for r in rows if r["status"].startswith("graded"))
    print(f"graded {done} of {len(rows)} notebooks; wrote {args.out}")
    if export_to is not None:
        text = export(args.out, roster, args.format, warn=lambda line: say(f"quadgait grade: warning: {line}"))
        atomic_write(export_to, lambda fh: fh.write(text.encode("utf-8")))
        print(f"wrote {export_to} for {args.format}")
    if args.packet:
        kw = {"autograder": args.autograder, "only": args.only, "assignment": args.assignment}
        kw["executed"] = Path(args.out).parent / "executed"  # the notebooks as this grading ran them
        files = packet(args.submissions, args.packet, **kw, warn=lambda line: say(f"quadgait grade: warning: {line}"))
        names = ", ".join(f.name for f in files) or "nothing new to grade by hand"
        print(f"wrote the TA's packet in {args.packet}: {names}")


def _info(args) -> None:
    print(f"quadgait {__version__}")
    print(f"default parameters: {Params()}")
    print("Z layout: " + ", ".join(f"{i}:{n}" for i, n in enumerate(Z_NAMES)))


def _pronking(args) -> None:
    if args.out:
        if Path(args.out).suffix != ".npy":
            raise ValueError(f"--out {args.out}: the file name must end in .npy")
        check_writable(args.out, make_folders=False)  # before the work, not after it
    z = find_pronking(args.dx)
    print(f"pronking at dx = {args.dx:g}: max |R| = {np.abs(residual(z)).max():.2e}")
    _print_z(z)
    if args.out:
        _save_z(args.out, z)
        print(f"saved to {args.out}")


def _atlas(args) -> None:
    if Path(args.out).suffix != ".npz":
        raise ValueError(f"--out {args.out}: the file name must end in .npz")
    check_writable(args.out, make_folders=False)  # before the build, not after it
    body = Params(lb=args.lb, kr=args.kr, J=args.J)  # a ValueError names a bad value and its range
    atlas = build_atlas(
        body, max_speed=args.max_speed, jobs=args.jobs, progress=not args.quiet, time_limit=args.time_limit
    )
    save_atlas(atlas, args.out)
    print(atlas.summary())
    ms = 1e3 * atlas.seconds / atlas.n_points()
    print(f"\nbuilt in {atlas.seconds:.2f} s ({ms:.1f} ms per point); wrote {args.out}")


def _curves(args) -> None:
    if Path(args.out).suffix != ".npz":
        raise ValueError(f"--out {args.out}: the file name must end in .npz")
    check_writable(args.out, make_folders=False)  # before the work, not after it
    kinds = tuple(k.strip() for k in args.kinds.split(","))
    bad = [k for k in kinds if k not in CURVE_KINDS]
    if bad:
        raise ValueError(f"--kinds: unknown kind {bad[0]!r}; allowed: {', '.join(CURVE_KINDS)}")
    lo, hi = args.range
    v0 = getattr(Params(), args.parameter)
    if not lo <= v0 <= hi:
        raise ValueError(
            f"--range {lo:g}:{hi:g} must contain the default {args.parameter} = {v0:g} (curves start there)"
        )
    if args.balanced and args.parameter != "lb":
        raise ValueError(f"--balanced follows lb along the balanced line; got --parameter {args.parameter}")
    t0 = time.perf_counter()
    atlas = cached_atlas(Params(), progress=not args.quiet, admissibility=False)
    curves = bifurcation_curves(
        atlas, args.parameter, lo, hi, kinds, balanced=args.balanced, jobs=args.jobs, progress=not args.quiet
    )
    save_curves(curves, args.out)
    for c in curves:
        print(f"  {c.label}: {len(c.value)} points, {args.parameter} in [{c.reached[0]:.4g}, {c.reached[1]:.4g}]")
    print(
        f"{len(curves)} curves, {len(curves.skipped)} not followed; {time.perf_counter() - t0:.0f} s; wrote {args.out}"
    )


def _warning_line(command: str):
    """A ``warnings.showwarning`` writing ``quadgait COMMAND: warning: MESSAGE`` on one line of standard error."""

    def show(message, category, filename, lineno, file=None, line=None):
        say(f"quadgait {command}: warning: {' '.join(str(message).split())}")

    return show


def _sweep(args) -> None:
    out = Path(args.out)
    if out.suffix != ".zarr":
        raise ValueError(f"--out {args.out}: the store's name must end in .zarr")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {args.out}: is a file, not a Zarr store")
    check_writable(out, make_folders=False, store=True)
    if args.scheduler is not None and not args.scheduler.strip():
        raise ValueError("--scheduler: the address is empty; give the scheduler's, e.g. tcp://host:8786")
    _needs("sweep")
    t0 = time.perf_counter()
    grid = {"lb": args.lb, "kr": args.kr, "J": args.J, "max_speed": args.max_speed, "max_bodies": args.max_bodies}
    with warnings.catch_warnings():  # a warning (damaged bodies computed again) is one line, as errors are
        warnings.showwarning = _warning_line("sweep")
        if args.scheduler is not None:
            _needs("scheduler")
            client = connect_scheduler(args.scheduler, SCHEDULER_CONNECT, SCHEDULER_HANDSHAKE)  # the limits in force
            with client:
                ds = body_map(**grid, executor=client.get_executor(), store=out, progress=not args.quiet)
        else:
            ds = body_map(**grid, store=out, jobs=args.jobs, progress=not args.quiet)
    status = ds["status"].values
    print(
        f"{status.size} bodies: {(status == 1).sum()} done, {(status == 2).sum()} failed; "
        f"{time.perf_counter() - t0:.0f} s; wrote {out}"
    )
    for lab in ds["family"].values:
        print(f"  {lab}: on {int(ds['exists'].sel(family=lab).sum())} bodies")


#: Seconds a scheduler has to accept a connection, and then to identify itself as a Dask scheduler.
SCHEDULER_CONNECT, SCHEDULER_HANDSHAKE = 5.0, 8.0


def connect_scheduler(address: str, connect: float = SCHEDULER_CONNECT, handshake: float = SCHEDULER_HANDSHAKE):
    """A ``distributed.Client`` of the scheduler at ``address``, within bounded time, or ``ValueError`` (one line).

    First a plain TCP connection (``connect`` seconds: a host that does not answer, or a port where nothing
    listens, is reported at once), then the Dask handshake (``handshake`` seconds: something that accepts the
    connection but does not speak Dask is reported when they are up, not waited for).
    """
    from distributed import Client  # start-up: only --scheduler needs dask

    url = urlsplit(address if "://" in address else f"tcp://{address}")
    if url.scheme not in ("tcp", "tls") or not url.hostname or url.port is None:
        raise ValueError(f"--scheduler {address}: expected tcp://HOST:PORT (or tls://HOST:PORT)")
    try:
        socket.create_connection((url.hostname, url.port), timeout=connect).close()
    except OSError as exc:
        raise ValueError(
            f"--scheduler {address}: cannot connect within {connect:g} s ({exc.strerror or exc})"
        ) from None
    got = {}

    def attempt():
        try:
            got["client"] = Client(address, timeout=handshake, set_as_default=False)
        except BaseException as exc:  # reported by the caller
            got["error"] = exc

    thread = threading.Thread(target=attempt, daemon=True)  # a daemon: a scheduler that never answers is left
    thread.start()
    thread.join(handshake + 1.0)
    if "client" in got:
        return got["client"]
    why = f"({got['error']})" if "error" in got else f"(no answer within {handshake:g} s)"
    raise ValueError(f"--scheduler {address}: it accepts connections but is not a Dask scheduler {why}")


def _residual(args) -> None:
    r = residual(_load_z(args.file))
    print(f"max |R| = {np.abs(r).max():.3e}")
    for i, v in enumerate(r):
        print(f"  R[{i:2d}] = {v: .3e}")


_COMMANDS = {
    "info": _info,
    "pronking": _pronking,
    "atlas": _atlas,
    "residual": _residual,
    "sweep": _sweep,
    "curves": _curves,
    "grade": _grade,
}


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit code.

    Errors are one line on standard error (exit code 2); a write that fails
    (a full disk, standard output on a full device) is one line too, with
    :data:`EXIT_WRITE`. Ctrl-C is taken at
    the next safe moment (``quadgait._interrupt``) and ends the command
    with one line and exit code 130; files are written atomically, so no
    partial file is left.
    """
    args = build_parser().parse_args(argv)
    try:
        with deferred():
            _COMMANDS[args.command](args)
    except KeyboardInterrupt:
        return report(args.command)
    except BrokenPipeError:  # the reader of our output went away (`... | head`): stop quietly, as other tools do
        silence(sys.stdout)  # what is still to be printed goes nowhere: its reader has gone
        return 141
    except (ValueError, RuntimeError) as exc:  # RuntimeError includes ContinuationError
        if pending():  # a worker pool broken by the same Ctrl-C
            return report(args.command)
        say(f"quadgait {args.command}: error: {exc}")
        return 2
    except OSError as exc:  # a write that failed (a full disk, a device error, standard output itself), or other
        return write_failed(args.command, exc) if exc.errno in WRITE_ERRNOS else os_failed(args.command, exc)
    return 0


#: Exit code of a command whose output could not be written (to a file, standard output or standard error):
#: ``EX_IOERR`` of ``sysexits.h``.
EXIT_WRITE = 74


def say(line: str) -> bool:
    """Write ``line`` to standard error; ``False`` if that failed (standard error is then silenced)."""
    try:
        print(line, file=sys.stderr, flush=True)
        return True
    except OSError:
        silence(sys.stderr)
        return False


#: The errors of a write that could not be done (a full disk or quota, a device error, a file too large, a
#: read-only file system): what :func:`write_failed` reports as such.
WRITE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.EFBIG, errno.EROFS})


def os_failed(command: str, exc: OSError) -> int:
    """One line for an ``OSError`` that is not a failed write (a refused connection, a missing file): the error
    itself, with the file it names; exit code 1."""
    where = f" ({exc.filename})" if exc.filename else ""
    say(f"quadgait {command}: error: {exc.strerror or exc}{where}")
    return 1


def write_failed(command: str, exc: OSError) -> int:
    """One line saying what could not be written (standard output unless ``exc`` names a file); :data:`EXIT_WRITE`."""
    where = f"'{exc.filename}'" if exc.filename else "standard output"
    if not exc.filename:
        silence(sys.stdout)  # what is left in its buffer cannot be written either
    say(f"quadgait{' ' + command if command else ''}: error: could not write to {where}: {exc.strerror or exc}")
    return EXIT_WRITE


def flush_streams(code: int) -> int:
    """Write what standard output and standard error still hold; a write that fails ends with one line and
    :data:`EXIT_WRITE`, a reader that went away (`... | head`) quietly; never a traceback at exit."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        silence(sys.stdout)
    except OSError as exc:
        code = write_failed("", exc)
    try:
        sys.stderr.flush()
    except OSError:
        silence(sys.stderr)
        code = code or EXIT_WRITE
    return code


def silence(stream) -> None:
    """Send what is still to be written to ``stream`` nowhere (its reader has gone, or its device is full)."""
    try:
        fd = stream.fileno()
    except (OSError, ValueError):  # not a real file (a test's capture): nothing to redirect
        return
    os.dup2(os.open(os.devnull, os.O_WRONLY), fd)


if __name__ == "__main__":
    raise SystemExit(main())
