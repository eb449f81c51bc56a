import numpy as np
import pytest

import quadgait as qg
from quadgait.cli import main


def test_info(capsys):
    assert main(["info"]) == 0
    assert "td_LH" in capsys.readouterr().out


def test_pronking_saves_and_residual_reads(tmp_path, capsys):
    out = tmp_path / "z.npy"
    assert main(["pronking", "--dx", "0.5", "--out", str(out)]) == 0
    z = np.load(out)
    assert z.shape == (22,) and z[0] == pytest.approx(0.5)
    assert main(["residual", str(out)]) == 0
    assert "max |R|" in capsys.readouterr().out


def test_bad_arguments(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["pronking", "--dx", "fast"])
    assert "expected a number" in capsys.readouterr().err
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros(5))
    assert main(["residual", str(bad)]) == 2
    assert "shape (22,)" in capsys.readouterr().err
    junk = tmp_path / "junk.npy"
    junk.write_bytes(b"not an array")
    assert main(["residual", str(junk)]) == 2
    assert "not a readable" in capsys.readouterr().err
    assert main(["residual", str(tmp_path / "missing.npy")]) == 2
    assert main(["pronking", "--out", str(tmp_path / "z.txt")]) == 2


def test_atlas_command(tmp_path, capsys, monkeypatch):
    out = tmp_path / "atlas.npz"
    assert main(["atlas", "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "junction" in text and "GE" in text and "ms per point" in text
    import quadgait as qg

    assert set(qg.load_atlas(out).families) == set(qg.ATLAS_FAMILIES)
    with np.load(out) as f:  # the period-two family of pronking, followed from its period doubling
        assert f["PFx2"].ndim == 2 and f["PFx2"].shape[1] == 44 and len(f["PFx2"]) >= 10
    assert "PFx2" in text
    # bad arguments
    with pytest.raises(SystemExit):
        main(["atlas", "--out", str(out), "--jobs", "0"])
    assert "positive integer" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["atlas", "--out", str(out), "--max-speed", "-3"])
    assert main(["atlas", "--out", str(tmp_path / "atlas.txt")]) == 2

    # Ctrl-C while building: no file, a clear message
    def interrupted(*args, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr("quadgait.cli.build_atlas", interrupted)
    fresh = tmp_path / "fresh.npz"
    assert main(["atlas", "--out", str(fresh), "--quiet"]) == 130
    assert not fresh.exists() and not list(tmp_path.glob("*.tmp*"))
    assert "interrupted" in capsys.readouterr().err


@pytest.mark.slow
def test_atlas_of_another_body(tmp_path, capsys, monkeypatch):
    # the build itself is tested once (test_morphology, with the run's cached atlas of this body);
    # here: the body the options ask for reaches the builder, and its atlas is written and summarised
    # (a small atlas of the same body, up to apex speed 1.5, stands in for the one the builder would make)
    small = qg.build_atlas(qg.Params(kr=0.75), max_speed=1.5)
    asked = []
    monkeypatch.setattr("quadgait.cli.build_atlas", lambda p, **kw: asked.append((p, kw)) or small)
    out = tmp_path / "lopsided.npz"
    assert main(["atlas", "--out", str(out), "--kr", "0.75", "--J", "2", "--quiet"]) == 0
    assert asked == [(qg.Params(kr=0.75), {"max_speed": 10.0, "jobs": 1, "progress": False, "time_limit": None})]
    a = qg.load_atlas(out)
    assert a.params == qg.Params(kr=0.75) and "PF" not in a.families
    assert "BE" in capsys.readouterr().out
    assert main(["atlas", "--out", str(out), "--lb", "1.5", "--quiet"]) == 2
    assert "lb must satisfy 0 < lb < 1" in capsys.readouterr().err


def test_parser_documents_every_command():
    from quadgait.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert set(sub.choices) == {"info", "pronking", "residual", "atlas", "sweep", "curves", "grade"}
    for name, p in sub.choices.items():
        assert p.description, name
        for action in p._actions:
            assert action.help, (name, action.dest)


def test_output_paths_are_checked_before_the_work(tmp_path, capsys, monkeypatch):
    built = []
    monkeypatch.setattr("quadgait.cli.build_atlas", lambda *a, **kw: built.append(1))
    ro = tmp_path / "ro.npz"
    ro.write_bytes(b"keep me")
    ro.chmod(0o444)
    (tmp_path / "dir.npz").mkdir()
    (tmp_path / "plainfile").write_text("x")
    cases = [
        (["atlas", "--out", str(ro), "--quiet"], "read-only; it is not replaced"),
        (["atlas", "--out", str(tmp_path / "dir.npz"), "--quiet"], "is a folder"),
        (["atlas", "--out", str(tmp_path / "plainfile" / "a.npz"), "--quiet"], "is a file, not a folder"),
        (["pronking", "--out", str(tmp_path / "dir.npz.npy")], None),
    ]
    (tmp_path / "dir.npz.npy").mkdir()
    cases[-1] = (cases[-1][0], "is a folder")
    for argv, match in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert match in err and err.count("\n") == 1, err  # one line, no traceback
    assert not built and ro.read_bytes() == b"keep me"


def test_jobs_and_inputs_are_checked(tmp_path, capsys):
    for jobs in ("0", "33", "1" * 21, "two"):
        with pytest.raises(SystemExit):
            main(["atlas", "--out", str(tmp_path / "a.npz"), "--jobs", jobs])
        assert "--jobs" in capsys.readouterr().err
    empty = tmp_path / "empty.npy"
    empty.write_bytes(b"")
    assert main(["residual", str(empty)]) == 2
    assert "not a readable .npy" in capsys.readouterr().err
    cplx = tmp_path / "complex.npy"
    np.save(cplx, qg.hopping_in_place().astype(complex))
    assert main(["residual", str(cplx)]) == 2
    assert "complex" in capsys.readouterr().err
    assert main(["residual", str(tmp_path)]) == 2
