"""Bifurcation curves over the body (quadgait.atlas.curves): folds, period doublings, branch points and tori."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import quadgait as qg
from quadgait.analysis.stability import floquet, nontrivial
from quadgait.atlas.core import build_id
from quadgait.atlas.curves import CURVE_TOL, follow, load_curves, save_curves, starts
from quadgait.cli import main
from quadgait.engine.core import Kind
from quadgait.gaits.symmetry import symmetry_of_label


@pytest.fixture(scope="module")
def pd_curves(atlas):
    """Pronking's period doubling followed along the balanced line, lb from 0.45 to 0.55."""
    return qg.bifurcation_curves(atlas, "lb", 0.45, 0.55, kinds=("pd",), balanced=True)


def _fold(atlas, label="BG"):
    return next(s for s in starts(atlas, "J", kinds=("fold",)) if s.family == label and not s.reason)


def _tangent_dx(z, params, label):
    """The apex-speed component of the family's unit tangent at ``z`` (0 at a fold), computed afresh."""
    prob = qg.gaits.problems.GaitProblem(params, symmetry_of_label(label))
    u = prob.reduce(z)
    return float(prob.tangent(u, prob.evaluate(u)[1])[0])


def test_pd_curve_passes_pronkings_doubling(pd_curves, atlas):
    (c,) = pd_curves.of("pd", "PF")
    assert c.balanced and c.reached == (0.45, 0.55)
    at_default = c.dx[np.argmin(np.abs(c.value - 0.5))]
    assert abs(at_default - 0.6122) < 5e-5
    sp = next(s for s in atlas.stability if s.label == "PF" and s.kind == "-1")
    assert abs(at_default - sp.dx) < 1e-6


def test_every_curve_point_solves_its_equations(pd_curves):
    for c in pd_curves:
        assert len(c.value) >= 3 and np.all(c.residual <= CURVE_TOL)
        for i in range(len(c.value)):
            body = c.body(pd_curves.params, i)
            assert qg.is_balanced(body) and body.lb == c.value[i]
            assert np.abs(qg.residual(c.z[i], body)).max() <= CURVE_TOL  # measured again, here
            mu = nontrivial(floquet(c.z[i], body))
            assert np.min(np.abs(mu + 1.0)) <= 1e-8  # a multiplier -1: a period doubling


def test_fold_curve_in_J_passes_the_default_fold(atlas):
    st = _fold(atlas)
    c = follow(atlas.params, "J", False, st, (1.95, 2.05))
    assert c.reached == (1.95, 2.05) and np.all(c.residual <= CURVE_TOL)
    i = int(np.argmin(np.abs(c.value - 2.0)))
    assert c.value[i] == 2.0 and abs(c.dx[i] - st.z[0]) < 1e-6
    for k in (0, len(c.value) // 2, len(c.value) - 1):  # a fold of its own body: the tangent has no speed part
        body = c.body(atlas.params, k)
        assert np.abs(qg.residual(c.z[k], body)).max() <= CURVE_TOL
        assert abs(_tangent_dx(c.z[k], body, "BG")) < 1e-6


@pytest.mark.slow
def test_fold_curve_in_J_passes_the_fold_of_another_body(atlas):
    other = qg.build_atlas(qg.Params(J=2.1), admissibility=False)
    fold = next(b for b in other.branches for s in b.special_points if s.kind is Kind.FOLD and b.labels[0] == "BG")
    dx = next(s.z[0] for s in fold.special_points if s.kind is Kind.FOLD)
    c = follow(atlas.params, "J", False, _fold(atlas), (2.0, 2.1))
    assert c.value[0] == 2.0 and c.value[-1] == 2.1 and abs(c.dx[0] - _fold(atlas).z[0]) < 1e-6
    assert abs(c.dx[-1] - dx) < 1e-6  # the fold the builder finds on the other body (they agree to about 1e-12)


def test_balanced_only_points_are_skipped_off_the_balanced_line(atlas):
    found = starts(atlas, "lb", kinds=("pd",))
    pf = next(s for s in found if s.family == "PF")
    assert "balanced" in pf.reason
    assert not next(s for s in starts(atlas, "lb", True, ("pd",)) if s.family == "PF").reason
    assert not next(s for s in starts(atlas, "J", kinds=("pd",)) if s.family == "PF").reason  # J keeps the balance


@pytest.mark.parametrize(
    "args, kw, words",
    [
        (("x", 0.4, 0.6), {}, "cannot continue in 'x'"),
        (("lb", 0.4, 0.6), {"kinds": ("fold", "hopf")}, "unknown kind 'hopf'"),
        (("lb", 0.5, 0.5), {}, "start < stop"),
        (("lb", 0.6, 0.4), {}, "start < stop"),
        (("lb", 0.6, 0.7), {}, "must contain"),
        (("J", 1.0, 3.0), {"balanced": True}, "balanced"),
        (("lb", 0.4, 0.6), {"kinds": ()}, "non-empty"),
    ],
)
def test_bad_arguments_one_line(atlas, args, kw, words):
    with pytest.raises(ValueError, match=words) as exc:
        qg.bifurcation_curves(atlas, *args, **kw)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--parameter", "x", "--range", "0.4:0.6"], "invalid choice"),
        (["--parameter", "lb", "--range", "0.6:0.4"], "START < STOP"),
        (["--parameter", "lb", "--range", "0.6"], "START:STOP"),
        (["--parameter", "lb", "--range", "0.6:0.7"], "must contain"),
        (["--parameter", "J", "--range", "1:3", "--balanced"], "--balanced"),
        (["--parameter", "lb", "--range", "0.4:0.6", "--kinds", "fold,hopf"], "unknown kind"),
    ],
)
def test_cli_bad_arguments(tmp_path, capsys, argv, words):
    try:
        code = main(["curves", *argv, "--out", str(tmp_path / "c.npz"), "--quiet"])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert words in err.strip().splitlines()[-1]
    assert not (tmp_path / "c.npz").exists()


def test_cli_out_refused_before_work(tmp_path, capsys):
    code = main(["curves", "--parameter", "lb", "--range", "0.4:0.6", "--out", str(tmp_path / "no" / "c.npz")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "does not exist" in err


def test_npz_round_trip(pd_curves, tmp_path):
    path = save_curves(pd_curves, tmp_path / "c.npz")
    back = load_curves(path)
    assert back.parameter == "lb" and back.balanced and back.params == pd_curves.params
    assert back.version == pd_curves.version == build_id()
    assert len(back) == len(pd_curves) and len(back.skipped) == len(pd_curves.skipped)
    for a, b in zip(pd_curves, back, strict=True):
        assert (a.kind, a.family, a.label, a.ends) == (b.kind, b.family, b.label, b.ends)
        np.testing.assert_array_equal(a.value, b.value)
        np.testing.assert_array_equal(a.z, b.z)
    with np.load(path, allow_pickle=False) as f:
        arr = f["curve_0"]
        assert arr.ndim == 2 and arr.shape[1] >= 2
        np.testing.assert_array_equal(arr[:, 0], pd_curves[0].value)
        np.testing.assert_array_equal(arr[:, 1], pd_curves[0].dx)


def _rewritten(path, out, **changes):
    with np.load(path, allow_pickle=False) as f:
        data = {k: f[k] for k in f.files}
    data.update(changes)
    np.savez(out, **data)
    return out


def test_damaged_or_foreign_files_refused(pd_curves, tmp_path):
    path = save_curves(pd_curves, tmp_path / "c.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip at all")
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.zeros(3))
    bad = pd_curves[0]
    worse = np.column_stack([bad.value, bad.dx, bad.residual + 1e-6, bad.z])
    cases = {
        junk: "not an .npz",
        foreign: "not a quadgait curves file",
        _rewritten(path, tmp_path / "r.npz", curve_0=worse): "damaged",
        _rewritten(path, tmp_path / "v.npz", format_version=np.array(99)): "format",
        _rewritten(path, tmp_path / "k.npz", kind=np.array(["hopf"])): "unknown kind",
        _rewritten(path, tmp_path / "s.npz", curve_0=worse[:, :1]): "shape",
    }
    for p, words in cases.items():
        with pytest.raises(ValueError, match=words) as exc:
            load_curves(p)
        assert "\n" not in str(exc.value) and str(p) in str(exc.value)


def test_curve_dx_at_interpolates(pd_curves):
    c = dataclasses.replace(pd_curves[0], value=np.array([0.0, 1.0, 0.5]), dx=np.array([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(c.dx_at(0.75), [1.75, 2.5])
    assert len(c.dx_at(2.0)) == 0


def test_cli_writes_curves_that_load(atlas, tmp_path, capsys):
    out = tmp_path / "c.npz"
    code = main(["curves", "--parameter", "J", "--range", "1.98:2.02", "--kinds", "pd", "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    back = load_curves(out)
    assert back.parameter == "J" and not back.balanced and back.params == qg.Params()
    (pd,) = back.of("pd", "PF")  # J keeps the body balanced: pronking's doubling is followed
    assert pd.reached == (1.98, 2.02) and np.all(pd.residual <= CURVE_TOL)
    assert "wrote" in capsys.readouterr().out


@pytest.mark.slow
def test_the_curves_do_not_depend_on_the_processes(atlas):
    one, two = (qg.bifurcation_curves(atlas, "J", 1.98, 2.02, kinds=("fold",), jobs=j) for j in (1, 2))
    assert [c.label for c in one] == [c.label for c in two] and len(one) >= 5
    assert [s.reason for s in one.skipped] == [s.reason for s in two.skipped]
    for a, b in zip(one, two, strict=True):
        np.testing.assert_array_equal(a.z, b.z)


# -- the curves shipped with the book (chapter 16), written by make curves
SHIPPED = Path(__file__).parents[1] / "book" / "data"
#: file -> (parameter, balanced, range), as the Makefile's curves target writes them
SHIPPED_CURVES = {
    "curves_lb.npz": ("lb", False, (0.35, 0.65)),
    "curves_lb_balanced.npz": ("lb", True, (0.35, 0.65)),
    "curves_kr.npz": ("kr", False, (0.5, 2.0)),
    "curves_J.npz": ("J", False, (1.5, 2.5)),
    "curves_k.npz": ("k", False, (8.0, 12.0)),
    "curves_omega2.npz": ("omega2", False, (15.0, 25.0)),
}


def _shipped(name):
    if not (SHIPPED / name).exists():
        pytest.fail(f"{SHIPPED / name} is missing: make curves")
    return load_curves(SHIPPED / name)  # validated: every point's residual at most 1e-9


@pytest.mark.shipped
@pytest.mark.parametrize("name", SHIPPED_CURVES)
def test_the_shipped_curves_are_made_by_this_version_of_the_algorithm(name):
    cs = _shipped(name)
    parameter, balanced, bounds = SHIPPED_CURVES[name]
    assert cs.version == build_id(), f"quadgait._version.ALGORITHM changed since {name} was made: run make curves"
    assert (cs.parameter, cs.balanced, cs.params) == (parameter, balanced, qg.Params())
    assert len(cs) >= 1 and all(np.all(c.residual <= CURVE_TOL) for c in cs)
    assert all(bounds[0] <= c.value.min() and c.value.max() <= bounds[1] for c in cs)


@pytest.mark.parametrize("name, family, kind", [("curves_lb.npz", "BG", "fold"), ("curves_J.npz", "PF", "pd")])
@pytest.mark.shipped
def test_the_shipped_curves_are_what_the_package_computes(atlas, name, family, kind):
    # one curve of each file followed again here, from the same special point over the same range
    cs = _shipped(name)
    parameter, balanced, bounds = SHIPPED_CURVES[name]
    st = next(s for s in starts(atlas, parameter, balanced, (kind,)) if s.family == family and not s.reason)
    shipped = next(c for c in cs if c.label == st.label)
    ran = follow(atlas.params, parameter, balanced, st, bounds)
    assert ran.ends == shipped.ends
    np.testing.assert_allclose(ran.value, shipped.value, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ran.z, shipped.z, rtol=0, atol=1e-7)
