"""The package tried as an adversarial user would: concurrent writes, bad paths, bad values, interrupts.

Each test here reproduces a way the package once failed (a corrupt file, a
hang, a crash, a wrong answer under another name, an unclear error) and
checks what it does now.
"""

import os
import threading
import zipfile
from pathlib import Path

import numpy as np
import pytest

import quadgait as qg
from helpers import rewrite_npz
from quadgait._files import atomic_savez, check_writable, load_npz

# ----------------------------------------------------------------- files


def test_threads_saving_one_path_leave_only_complete_files(tmp_path):
    """Four threads write two different arrays to one path while a reader reads it: every read is complete."""
    path = tmp_path / "shared.npz"
    a, b = np.arange(200_000.0), -np.arange(200_000.0)
    atomic_savez(path, {"x": a})
    errors, seen = [], set()
    stop = threading.Event()

    def writer(data):
        try:
            for _ in range(15):
                atomic_savez(path, {"x": data})
        except Exception as exc:  # noqa: BLE001 - any failure of a save is what this test looks for
            errors.append(exc)

    def reader():
        while not stop.is_set():
            try:
                x = load_npz(path)["x"]
            except ValueError as exc:
                errors.append(exc)
                return
            if np.array_equal(x, a):
                seen.add("a")
            elif np.array_equal(x, b):
                seen.add("b")
            else:
                errors.append(AssertionError("a mixture of two saves"))

    threads = [threading.Thread(target=writer, args=(d,)) for d in (a, b, a, b)]
    r = threading.Thread(target=reader)
    r.start()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    stop.set()
    r.join()
    assert not errors, errors[:3]
    assert seen and zipfile.is_zipfile(path)
    assert not [p for p in tmp_path.iterdir() if p.name != "shared.npz"], "temporary files left behind"
    assert (path.stat().st_mode & 0o777) == 0o666 & ~_umask()  # the usual permissions, not mkstemp's private ones


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_read_only_files_are_not_replaced(tmp_path):
    target = tmp_path / "ro.npz"
    atomic_savez(target, {"x": np.zeros(1)})
    target.chmod(0o444)
    with pytest.raises(ValueError, match="read-only; it is not replaced"):
        atomic_savez(target, {"x": np.ones(1)})
    np.testing.assert_array_equal(load_npz(target)["x"], np.zeros(1))


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any folder")
def test_read_only_folders_are_refused(tmp_path):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o555)
    with pytest.raises(ValueError, match="cannot be written to"):
        check_writable(folder / "a.npz")


def test_bad_output_paths_are_refused_before_any_work(tmp_path):
    (tmp_path / "plainfile").write_text("x")
    (tmp_path / "afolder.npz").mkdir()
    with pytest.raises(ValueError, match="is a folder"):
        check_writable(tmp_path / "afolder.npz")
    with pytest.raises(ValueError, match="is a file, not a folder"):
        check_writable(tmp_path / "plainfile" / "under.npz")
    assert check_writable(tmp_path / "new" / "deeper" / "x.npz").name == "x.npz"  # folders are made


def test_random_bytes_are_not_called_pickled_data(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(os.urandom(4096))
    with pytest.raises(ValueError, match="not an .npz file"):
        load_npz(junk, "atlas file")
    with pytest.raises(ValueError, match="a folder is"):
        load_npz(tmp_path, "atlas file")
    assert qg  # the package imports (the fixtures below use it)


# ----------------------------------------------------------------- strides that are not strides


def _z(**entries):
    z = qg.hopping_in_place(1.2).copy()
    for k, v in entries.items():
        z[qg.Z_NAMES.index(k)] = v
    return z


@pytest.mark.parametrize(
    "z, match",
    [
        (_z(y=0.0), "apex height"),
        (_z(y=-0.3), "apex height"),
        (_z(T=1e20), "integration steps"),
        (_z(T=1e5), "integration steps"),
        (_z(dx=1e5), "integration steps"),
        (_z(dx=1e8), "beyond 1e"),
        (_z(dphi=1e25), "beyond 1e"),
        (_z(td_LH=1e300), "within 10000 periods"),
        (_z().astype(complex) + 1e-3j, "complex"),
    ],
    ids=["y=0", "y<0", "T=1e20", "T=1e5", "dx=1e5", "dx=1e8", "dphi=1e25", "event=1e300", "complex"],
)
def test_strides_out_of_range_are_refused_at_once(z, match):
    for f in (qg.residual, qg.jacobian, qg.simulate, qg.floquet):
        with pytest.raises(ValueError, match=match):
            f(z)


def test_the_step_bound_is_far_above_every_gait(atlas):
    from quadgait.stride.orbit import MAX_STEPS, step_bound

    worst = max(step_bound(z, atlas.params) for pts in atlas.families.values() for z in pts)
    assert worst < MAX_STEPS / 50  # a few hundred steps at most; the cap only stops what is not a gait


def test_simulate_bounds_its_samples():
    with pytest.raises(ValueError, match="at most 1000000"):
        qg.simulate(qg.hopping_in_place(), samples=10**7)


# ----------------------------------------------------------------- a function that promises a family


def test_find_pronking_returns_pronking_or_raises():
    bound = qg.cached_atlas().point("BG", dx=6.0)  # a corrector started on a bound stays there
    with pytest.raises(qg.ContinuationError, match="reached a BG gait at dx = 6.1, not pronking"):
        qg.find_pronking(6.1, z0=bound)
    with pytest.raises(qg.ContinuationError, match="failed on the way to dx = 100"):
        qg.find_pronking(100.0)
    for steps in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="steps must be a positive integer"):
            qg.find_pronking(1.0, steps=steps)
    for dx in (np.nan, np.inf, "fast", None):
        with pytest.raises(ValueError, match="dx must be a finite number"):
            qg.find_pronking(dx)
    assert qg.classify(qg.find_pronking(1.0, steps=1)) == "PF"


# ----------------------------------------------------------------- bounded work, named arguments


def test_replay_refuses_what_would_loop_or_run_away():
    z = qg.hopping_in_place()
    for bad in (np.nan, np.inf, 0.0, -1.0):
        with pytest.raises(ValueError, match="t_max_factor must be a positive number"):
            qg.replay(z, t_max_factor=bad)
    with pytest.raises(ValueError, match="t_end must be a positive number"):
        qg.replay(z, t_end=np.nan)
    with pytest.raises(ValueError, match="strides must be at most 1000"):
        qg.replay(z, strides=10**6)


def test_jobs_are_capped():
    for bad in (0, 33, 10**21, 2.0, True):
        with pytest.raises(ValueError, match="jobs must be"):
            qg.build_atlas(jobs=bad)
        with pytest.raises(ValueError, match="jobs must be"):
            qg.morphology.morphology_sweep([], jobs=bad)


@pytest.mark.parametrize(
    "kw, match",
    [({"k": 10**400}, "Params.k must be finite"), ({"J": -(10**400)}, "Params.J must be finite")],
)
def test_params_too_large_for_a_float(kw, match):
    with pytest.raises(ValueError, match=match):
        qg.Params(**kw)


def test_energy_flags_and_states():
    s = np.zeros(14)
    s[1] = 1.2
    for flags in ([2, 0, 0, 0], [-1, 0, 0, 0], [0.5, 0, 0, 0]):
        with pytest.raises(ValueError, match="contacts must be flags"):
            qg.energy(s, contacts=flags)
    s[3] = np.nan
    with pytest.raises(ValueError, match="state must be finite"):
        qg.energy(s)


def test_a_vector_that_is_not_a_gait_is_not_labelled_or_linearised():
    z = qg.hopping_in_place().copy()
    z[[15, 19]] += 0.1  # a bounding footfall pattern, but not a gait
    z[4] = 0.2
    with pytest.raises(ValueError, match="not a gait: max.R. = "):
        qg.classify(z)
    assert qg.classify(z, check=False) == "BG"
    with pytest.raises(ValueError, match="not a gait"):
        qg.floquet(z)
    y0 = qg.hopping_in_place().copy()
    y0[1] = 0.0
    with pytest.raises(ValueError, match="apex height"):
        qg.floquet(y0)


# ----------------------------------------------------------------- what the atlas stores, what its files hold


def test_the_atlas_stores_only_located_stability_changes(atlas, tmp_path):
    for c in atlas.stability:
        assert c.located and not c.reason
        assert np.abs(qg.residual(c.z)).max() <= 1e-9, (c.label, c.dx)
        assert abs(abs(c.mu) - 1) <= 1e-4, (c.label, c.dx, abs(c.mu))
    # two crossings cannot be located: at a fold of a half-bound, where two real multipliers meet near +1
    kept_apart = {(c.label, c.kind): c for c in atlas.unlocated}
    assert set(kept_apart) == {("FE", "+1"), ("HE", "+1")}
    assert all("two multipliers meet" in c.reason for c in atlas.unlocated)
    for c in atlas.unlocated:
        br = next(b for b in atlas.branches if c.label in b.labels)
        special = [s.z[0] for s in br.special_points if s.kind in ("fold", "bp")]
        assert min(abs(np.array(special) - c.dx)) < 2e-3, (c.label, c.dx, special)
    back = qg.load_atlas(qg.save_atlas(atlas, tmp_path / "a.npz"))
    same = [(c.label, c.kind, c.reason) for c in atlas.unlocated]
    assert [(c.label, c.kind, c.reason) for c in back.unlocated] == same
    assert len(back.stability) == len(atlas.stability) and all(c.located for c in back.stability)


def _not_a_gait(d):
    d["BG"] = d["BG"].copy()
    d["BG"][0, 1] += 1e-3


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda d: d.__setitem__("params", np.array(["10"] * 7)), "params must hold"),
        (lambda d: d.__setitem__("hopping", np.array([["x"] * 22])), "hopping must be"),
        (lambda d: d.__setitem__("segments_BG", np.array([["0", "3"]])), "segments_BG must be"),
        (lambda d: d.__setitem__("segments_BG", d["segments_BG"][:, ::-1]), "segments_BG must be"),
        (lambda d: d.__setitem__("junction_labels", np.full_like(d["junction_labels"], "XX")), "unknown family"),
        (
            lambda d: d.__setitem__("junction_kinds", np.full_like(d["junction_kinds"], "jump")),
            "unknown junction kinds",
        ),
        (_not_a_gait, "BG.0. is not a gait of this body"),
    ],
    ids=["string params", "string hopping", "string segments", "reversed segments", "labels", "kinds", "not a gait"],
)
def test_bad_atlas_files_are_value_errors_and_the_cache_recovers(atlas, tmp_path, change, match, caplog, monkeypatch):
    from quadgait.atlas.storage import cached_atlas, load_atlas, save_atlas

    good = save_atlas(atlas, tmp_path / "good.npz")
    bad = tmp_path / "bad.npz"
    rewrite_npz(good, bad, change)
    with pytest.raises(ValueError, match=match):
        load_atlas(bad)
    built = []
    monkeypatch.setattr("quadgait.atlas.storage.build_atlas", lambda p, **kw: built.append(p) or atlas)
    with caplog.at_level("WARNING", logger="quadgait"):
        again = cached_atlas(path=bad)  # rebuilt, said in one line, and saved over the bad file
    assert built == [qg.Params()]
    assert again.n_points() == atlas.n_points() and "rebuilding the cached atlas" in caplog.text
    assert load_atlas(bad).n_points() == atlas.n_points()


def test_a_folder_at_the_cache_path_does_not_break_the_cache(atlas, tmp_path, caplog, monkeypatch):
    from quadgait.atlas.storage import cached_atlas

    folder = tmp_path / "atlas.npz"
    folder.mkdir()
    monkeypatch.setattr("quadgait.atlas.storage.build_atlas", lambda p, progress=False, reference=None, **kw: atlas)
    with caplog.at_level("WARNING", logger="quadgait"):
        got = cached_atlas(path=folder)
    assert got is atlas and "not cached" in caplog.text and folder.is_dir()


# ----------------------------------------------------------------- Ctrl-C in a real process


def _interrupt_cli(tmp_path, argv, delay, numba_cache=None):
    import signal
    import subprocess
    import sys
    import time

    env = dict(os.environ, QUADGAIT_CACHE=str(tmp_path / "cache"))
    if numba_cache is not None:
        env["NUMBA_CACHE_DIR"] = str(numba_cache)  # an empty numba cache: the first kernel call compiles
    p = subprocess.Popen(
        [sys.executable, "-m", "quadgait", *argv], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    if delay == "worker":  # as soon as the command has started a worker process (Linux: its children list)
        children = Path(f"/proc/{p.pid}/task/{p.pid}/children")
        t0 = time.monotonic()
        while p.poll() is None and time.monotonic() - t0 < 60 and not children.read_text().strip():
            time.sleep(0.02)
        time.sleep(0.1)
    else:
        time.sleep(delay)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    return p.returncode, err


@pytest.mark.parametrize(
    "argv, delay",
    [
        (["atlas", "--quiet"], 0.3),  # during the imports
        (["atlas", "--quiet"], 1.3),  # inside the build
        (["atlas", "--quiet", "--jobs", "2"], "worker"),  # with worker processes
        (["pronking", "--dx", "3"], 0.5),
    ],
    ids=["atlas-imports", "atlas-build", "atlas-workers", "pronking"],
)
def test_ctrl_c_ends_every_command_cleanly(tmp_path, argv, delay):
    out = tmp_path / ("z.npy" if argv[0] == "pronking" else "a.npz")
    code, err = _interrupt_cli(tmp_path, [*argv, "--out", str(out)], delay)
    if code == 0:  # the command finished before the signal: nothing to test at this moment
        pytest.skip(f"{argv[0]} finished within {delay} s")
    assert code == 130, err
    assert err.strip().splitlines()[-1].endswith("interrupted; no partial file was left"), err
    assert "Traceback" not in err and not out.exists()
    assert not [p.name for p in tmp_path.iterdir() if p.name != "cache"], "a file was left behind"


def test_ctrl_c_inside_the_first_kernel_call(tmp_path):
    # with an empty numba cache the first call compiles for seconds: the signal lands in numba's compiler,
    # where an exception raised by the default handler can crash the process
    out = tmp_path / "a.npz"
    code, err = _interrupt_cli(tmp_path, ["atlas", "--quiet", "--out", str(out)], 3.0, numba_cache=tmp_path / "numba")
    assert code == 130 and "interrupted" in err and "Traceback" not in err, (code, err)
    assert not out.exists()


# ----------------------------------------------------------------- the sweep


def test_sweep_of_bad_values_over_the_public_functions():
    """Every case of tests/sweep_cases.py: a clear error or a finite result, no hang (a time limit), no crash."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).with_name("sweep_cases.py")
    try:
        done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired as exc:
        last = (exc.stdout or b"").decode().strip().splitlines()[-1:] if exc.stdout else []
        pytest.fail(f"the sweep hung after {last}")
    lines = done.stdout.strip().splitlines()
    bad = [line for line in lines if line.startswith("BAD")]
    assert done.returncode == 0 and not bad, bad[:10] or done.stderr[-2000:]
    assert lines[-1].endswith("0 bad") and int(lines[-1].split()[0]) > 500


CLI_CASES = [
    (["pronking", "--dx", "nan"], "expected a finite number"),
    (["pronking", "--dx", "1e400"], "expected a finite number"),
    (["pronking", "--dx", "100"], "failed on the way to dx = 100"),
    (["pronking", "--out", "z.txt"], "must end in .npy"),
    (["sweep", "--lb", "0.3:0.6", "--out", "m.zarr"], "expected a number or START:STOP:N"),
    (["sweep", "--kr", "2:1:3", "--out", "m.zarr"], "strictly increasing"),
    (["sweep", "--lb", "1.2", "--out", "m.zarr"], "lb must satisfy 0 < lb < 1"),
    (["sweep", "--out", "m.npz"], "must end in .zarr"),
    (["sweep", "--out", "m.zarr", "--jobs", "2", "--scheduler", "tcp://x:1"], "not allowed with argument"),
    (["sweep", "--out", "m.zarr", "--max-speed", "-1"], "expected a positive number"),
    (["atlas", "--out", "a.npz", "--max-speed", "0"], "expected a positive number"),
    (["atlas", "--out", "a.npz", "--max-speed", "1e9"], "max_speed must be at most"),
    (["atlas", "--out", "a.npz", "--lb", "0"], "lb must satisfy"),
    (["atlas", "--out", "a.npz", "--kr", "-1"], "kr must be > 0"),
    (["atlas", "--out", "a.npz", "--J", "inf"], "expected a finite number"),
    (["atlas", "--out", "a.npz", "--jobs", "-3"], "positive integer"),
    (["atlas"], "required: --out"),
    (["residual", "missing.npy"], "no such file"),
    (["residual", "z.txt"], "expected a .npy file"),
    (["nonsense"], "invalid choice"),
    (["sweep", "--lb", "0.4:0.6:1000000000", "--out", "m.zarr"], "the grid would have 1000000000 bodies"),
    (["sweep", "--lb", "0.4:0.6:3000", "--kr", "0.5:2:3000", "--out", "m.zarr"], "would have 9000000 bodies"),
    (["sweep", "--out", "m.zarr", "--max-bodies", "0"], "expected a positive integer"),
    (["sweep", "--out", "m.zarr", "--scheduler", ""], "the address is empty"),
    (["sweep", "--out", "nowhere/m.zarr"], "the folder nowhere does not exist"),
    (["sweep", "--out", "/etc/passwd/x.zarr"], "/etc/passwd is a file, not a folder"),
    (["sweep", "--out", "/proc/x.zarr"], "the folder /proc cannot be written to"),
    (["atlas", "--out", "nowhere/a.npz"], "the folder nowhere does not exist"),
    (["pronking", "--out", "nowhere/z.npy"], "the folder nowhere does not exist"),
    (["grade", ".", "--out", "nowhere/g.csv"], "the folder nowhere does not exist"),
    (["atlas", "--out", "a.npz", "--time-limit", "0.01", "--quiet"], "the time limit (0.01 s) ran out"),
    (["atlas", "--out", "a.npz", "--time-limit", "0"], "expected a positive number"),
    (["grade", ".", "--out", "g.csv", "--deadline", "tomorrow"], "not an ISO 8601 time"),
    (["grade", ".", "--out", "g.csv", "--format", "canvas"], "--roster and --format go together"),
    (["grade", ".", "--out", "g.csv", "--export", "e.csv"], "--roster and --format go together"),
    (["grade", ".", "--out", "g.csv", "--format", "moodle"], "invalid choice"),
    (["grade", ".", "--out", "g.csv", "--roster", "r.csv", "--format", "gradescope"], "--roster r.csv: no such file"),
    (["grade", ".", "--out", "g.csv", "--manual", "m.csv"], "--manual m.csv: no such file"),
    (["grade", ".", "--out", "g.csv", "--collected", "c.csv"], "give --deadline too"),
    (["grade", ".", "--out", "g.csv", "--deadline", "2027-01-15T23:59", "--collected", "c.csv"], "no such file"),
    (["grade", ".", "--out", "g.csv", "--packet", "/proc/packet"], "the folder /proc cannot be written to"),
]


@pytest.mark.parametrize("argv, match", CLI_CASES, ids=[" ".join(a) for a, _ in CLI_CASES])
def test_cli_bad_arguments_are_one_line(tmp_path, monkeypatch, capsys, argv, match):
    from quadgait.cli import main

    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, (code, err)
    assert match in err and "Traceback" not in err, err
    assert not list(tmp_path.iterdir()), "nothing is written on an error"


@pytest.mark.parametrize(
    "error, code, says",
    [
        (ConnectionRefusedError(111, "Connection refused"), 1, "quadgait pronking: error: Connection refused"),
        (FileNotFoundError(2, "No such file or directory", "gone.npy"), 1, "No such file or directory (gone.npy)"),
        (OSError(28, "No space left on device"), 74, "could not write to standard output: No space left on device"),
        (OSError(28, "No space left on device", "z.npy"), 74, "could not write to 'z.npy': No space left on device"),
    ],
    ids=["refused", "missing", "full-stdout", "full-file"],
)
def test_an_os_error_is_said_as_a_failed_write_only_when_it_is_one(monkeypatch, capsys, error, code, says):
    from quadgait import cli

    def fails(dx):
        raise error

    monkeypatch.setattr(cli, "find_pronking", fails)
    got = cli.main(["pronking", "--dx", "0.5"])
    err = capsys.readouterr().err
    assert got == code and says in err and len(err.strip().splitlines()) == 1, (got, err)
    if code == 1:
        assert "could not write" not in err


def test_every_cli_command_refuses_an_unknown_option_in_one_line(capsys):
    from quadgait.cli import build_parser, main

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name in sub.choices:  # commands added later are covered too
        with pytest.raises(SystemExit) as exc:
            main([name, "--no-such-option"])
        err = capsys.readouterr().err
        assert exc.value.code == 2 and "error:" in err and "Traceback" not in err, name


def test_a_tiny_max_speed_stores_nothing_beyond_it():
    with pytest.raises(qg.ContinuationError, match=r"outside \[0, 0.01\]"):
        qg.build_atlas(max_speed=0.01)


def test_a_read_only_z_is_not_a_new_kernel_type():
    from quadgait.model.layout import check_z

    z = qg.hopping_in_place()
    z.setflags(write=False)
    out = check_z(z)
    assert out.flags.writeable and np.array_equal(out, z)  # numba would compile read-only arrays as another type
    assert np.abs(qg.residual(z)).max() < 1e-9


def test_a_closed_pipe_is_not_a_traceback():
    import subprocess
    import sys

    cmd = f"{sys.executable} -m quadgait info | head -c 10"
    done = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=60)
    assert "Traceback" not in done.stderr and "BrokenPipe" not in done.stderr, done.stderr


# ----------------------------------------------------------------- output that cannot be written


def _full_device_run(tmp_path, argv, stdout="/dev/full", stderr=None):
    """``python -m quadgait argv`` with standard output (and, if asked, standard error) on ``/dev/full``:
    ``(exit code, what reached standard error)``."""
    import subprocess
    import sys

    env = dict(os.environ, QUADGAIT_CACHE=str(tmp_path / "cache"))
    with open(stdout, "w") as out, open(stderr or os.devnull, "w") as err_full:
        done = subprocess.run(
            [sys.executable, "-m", "quadgait", *argv],
            env=env,
            stdout=out,
            stderr=err_full if stderr else subprocess.PIPE,
            text=True,
            timeout=120,  # the hang limit: every case here ends in a few seconds
            cwd=tmp_path,
        )
    return done.returncode, done.stderr or ""


#: Every command with tiny inputs, its output on ``/dev/full``.
FULL_DEVICE_CASES = [
    ["info"],
    ["--help"],
    ["--version"],
    ["atlas", "--help"],
    ["pronking", "--dx", "0.5"],
    ["residual", "z.npy"],
    ["atlas", "--max-speed", "0.5", "--out", "a.npz", "--quiet"],
    ["sweep", "--lb", "0.5", "--kr", "1", "--max-speed", "0.5", "--out", "m.zarr", "--quiet"],
    ["grade", "subs", "--out", "g.csv", "--quiet"],
]

#: A process that imports the command line once, then runs each case as ``python -m quadgait`` does
#: (``quadgait.__main__.run``) in a forked child whose file descriptors 1 and 2 are the case's files: the
#: imports are paid once, and each case still writes to a real ``/dev/full``. Each child is killed as a hang
#: past its limit. Prints, per case, ``[exit code, standard error]`` as JSON.
_FORKED_RUNS = """
import json, os, sys, time
import quadgait.cli, quadgait.course.gradebook, quadgait.maps.morphology
from quadgait.__main__ import run
cases, limit, out = json.loads(sys.argv[1]), float(sys.argv[2]), []
for i, (argv, stdout, stderr, where) in enumerate(cases):
    err_file = os.path.join(where, "stderr.txt")
    pid = os.fork()
    if pid == 0:
        os.chdir(where)
        os.environ["QUADGAIT_CACHE"] = os.path.join(where, "cache")
        for fd, name in ((1, stdout), (2, stderr or err_file)):
            os.dup2(os.open(name, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
        code = 99  # an exception out of run: a traceback on the case's standard error, then this code
        try:
            code = run(argv)
        finally:
            os._exit(code)
    t0 = time.monotonic()
    while (done := os.waitpid(pid, os.WNOHANG))[0] == 0 and time.monotonic() - t0 < limit:
        time.sleep(0.02)
    if done[0] == 0:
        os.kill(pid, 9)
        os.waitpid(pid, 0)
        out.append([None, "a hang"])
        continue
    text = "" if stderr else open(err_file).read()
    out.append([os.waitstatus_to_exitcode(done[1]), text])
print(json.dumps(out))
"""


def _forked_runs(tmp_path, cases, limit=120):
    """``[(exit code or None for a hang, standard error)]`` of ``cases`` (``(argv, stdout, stderr or None)``),
    each in its own folder ``tmp_path/caseN`` holding ``z.npy`` and an empty ``subs`` folder (:data:`_FORKED_RUNS`)."""
    import json
    import subprocess
    import sys

    spec = []
    for i, (argv, stdout, stderr) in enumerate(cases):
        where = tmp_path / f"case{i}"
        (where / "subs").mkdir(parents=True)
        np.save(where / "z.npy", qg.hopping_in_place())
        spec.append([argv, stdout, stderr, str(where)])
    done = subprocess.run(
        [sys.executable, "-c", _FORKED_RUNS, json.dumps(spec), str(limit)],
        capture_output=True, text=True, timeout=limit * len(cases) + 60,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return [tuple(r) for r in json.loads(done.stdout)]


def test_output_to_a_full_device_ends_in_one_line_and_a_nonzero_code(tmp_path):
    results = _forked_runs(tmp_path, [(argv, "/dev/full", None) for argv in FULL_DEVICE_CASES])
    failures = []
    for argv, (code, err) in zip(FULL_DEVICE_CASES, results, strict=True):
        lines = err.strip().splitlines()
        ok = code not in (0, None) and len(lines) == 1 and "Traceback" not in err
        if argv[0] != "grade":  # grade stops first on the missing autograder (one line, exit code 2)
            ok = ok and code == 74 and "could not write to standard output" in lines[0]
        if not ok:
            failures.append(f"{' '.join(argv)}: exit {code}, {err!r}")
    assert not failures, failures


def test_a_real_process_with_output_on_a_full_device(tmp_path):
    """One case as a process of its own (the others above share their imports): the interpreter's own streams."""
    code, err = _full_device_run(tmp_path, ["info"])
    assert code == 74 and len(err.strip().splitlines()) == 1 and "could not write to standard output" in err, err


def test_errors_to_a_full_standard_error_end_with_a_nonzero_code(tmp_path):
    cases = [(["residual", "missing.npy"], os.devnull, "/dev/full"), (["info", "--bogus"], os.devnull, "/dev/full")]
    cases.append((["info"], os.devnull, "/dev/full"))
    codes = [code for code, _ in _forked_runs(tmp_path, cases)]
    assert codes[0] not in (0, None) and codes[1] not in (0, None), codes
    assert codes[2] == 0  # nothing went wrong, and nothing had to be said


def test_a_closed_pipe_on_the_help_is_quiet(tmp_path):
    import subprocess
    import sys

    done = subprocess.run(
        ["bash", "-c", f"{sys.executable} -m quadgait --help | head -c 0; exit ${{PIPESTATUS[0]}}"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 141 and done.stderr == "", (done.returncode, done.stderr)


def test_a_grid_too_large_is_refused_before_its_values_are_made():
    from quadgait.maps.morphology import body_map
    from quadgait.maps.store import MAX_BODIES, grid_axis

    with pytest.raises(ValueError, match="would have 1000000000 bodies"):
        body_map(lb="0.4:0.6:1000000000")
    with pytest.raises(ValueError, match="would have 9000000 bodies"):
        body_map(lb="0.4:0.6:3000", kr="0.5:2:3000")
    with pytest.raises(ValueError, match="at most 10 are allowed"):
        body_map(lb="0.4:0.6:11", max_bodies=10)
    with pytest.raises(ValueError, match=f"at most {MAX_BODIES} bodies"):
        grid_axis("lb", "0.4:0.6:1000000000")
    assert len(grid_axis("lb", "0.4:0.6:5")) == 5


def _cli_run(tmp_path, argv, limit=60):
    """``python -m quadgait argv`` in ``tmp_path``: ``(exit code, standard error)``; past ``limit`` seconds it is
    a hang, and the test fails."""
    import subprocess
    import sys

    env = dict(os.environ, QUADGAIT_CACHE=str(tmp_path / "cache"))
    try:
        done = subprocess.run(
            [sys.executable, "-m", "quadgait", *argv], env=env, cwd=tmp_path, capture_output=True, text=True,
            timeout=limit,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        pytest.fail(f"{' '.join(argv)}: a hang (no answer within {limit} s)")
    return done.returncode, done.stderr


def test_a_scheduler_address_that_is_not_a_scheduler_is_refused_within_a_bound(tmp_path, monkeypatch, capsys):
    import socket
    import threading

    from quadgait import cli

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "SCHEDULER_HANDSHAKE", 1.0)  # the command's own limit is 8 s; the logic is the same

    def sweep(address, limit=30):  # in a thread: a run still going after ``limit`` seconds fails as a hang
        got = []
        run = threading.Thread(
            target=lambda: got.append(cli.main(["sweep", "--out", "m.zarr", "--scheduler", address]))
        )
        run.daemon = True
        run.start()
        run.join(limit)
        if run.is_alive():
            pytest.fail(f"--scheduler {address}: a hang (no answer within {limit} s)")
        return got[0], capsys.readouterr().err

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    port = server.getsockname()[1]
    held = []
    threading.Thread(target=lambda: [held.append(server.accept()) for _ in range(4)], daemon=True).start()
    try:  # something that accepts TCP connections and never speaks
        code, err = sweep(f"tcp://127.0.0.1:{port}")
    finally:
        server.close()
    assert code == 2 and "is not a Dask scheduler (no answer within 1 s)" in err and "Traceback" not in err, err
    free = socket.socket()
    free.bind(("127.0.0.1", 0))
    port = free.getsockname()[1]
    free.close()  # a port where nothing listens
    code, err = sweep(f"tcp://127.0.0.1:{port}")
    assert code == 2 and "cannot connect within" in err and len(err.strip().splitlines()) == 1, err
    code, err = sweep("nonsense")
    assert code == 2 and "expected tcp://HOST:PORT" in err, err
    assert not (tmp_path / "m.zarr").exists()


def test_the_scheduler_handshake_limit_of_the_command_is_bounded():
    from quadgait import cli

    assert 0 < cli.SCHEDULER_CONNECT <= 5 and 0 < cli.SCHEDULER_HANDSHAKE <= 10  # "within a few seconds"


# -----------------------------------------------------------------
# Stores checked for what they claim (issue 26, item 3)


def _delete_a_chunk(store):
    (store / "exists" / "0.0.0.0").unlink()  # the body then read as "no family", done


#: A store damaged after a sweep, and the one line the resumed sweep says of it.
DAMAGED_STORES = [
    (_delete_a_chunk, "1 finished body was damaged (no exists chunk at lb=0.5 kr=1 J=2): computed again"),
]


@pytest.mark.parametrize("damage, says", DAMAGED_STORES, ids=[d.__name__ for d, _ in DAMAGED_STORES])
def test_a_resumed_sweep_says_in_one_line_which_bodies_were_damaged_and_computes_them(tmp_path, damage, says):
    argv = ["sweep", "--lb", "0.5", "--kr", "1", "--J", "2", "--max-speed", "0.5", "--out", "m.zarr", "--quiet"]
    code, err = _cli_run(tmp_path, argv)
    assert code == 0 and err == "", err
    made = qg.open_map(tmp_path / "m.zarr")
    assert made["exists"].any(), "the body has no family: deleting its exists chunk would change nothing"
    damage(tmp_path / "m.zarr")
    code, err = _cli_run(tmp_path, argv)
    assert code == 0 and err.splitlines() == [f"quadgait sweep: warning: m.zarr: {says}"], err
    resumed = qg.open_map(tmp_path / "m.zarr")
    assert resumed.identical(made)
