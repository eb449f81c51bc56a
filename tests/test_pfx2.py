"""The period-two family PFx2 in the atlas: followed from pronking's period doubling, stored, saved and loaded."""

import numpy as np
import pytest

import quadgait as qg
from helpers import rewrite_npz
from quadgait.analysis.period_two import period_two_floquet, two_stride_difference_jacobian
from quadgait.analysis.stability import ON_CIRCLE, nontrivial
from quadgait.atlas.core import assemble
from quadgait.atlas.period_two import PERIOD_TWO, STEP_MAX, check_period_two, empty, mean_speed
from quadgait.atlas.storage import load_atlas, save_atlas
from quadgait.gaits.period_two import PeriodTwoProblem
from quadgait.stride.period_two import HALF, period_two_residual


@pytest.fixture(scope="module")
def pfx2(atlas):
    return atlas.gaits(PERIOD_TWO)


@pytest.fixture(scope="module")
def doubling(atlas):
    return next(c for c in atlas.stability if c.label == "PF" and c.kind == "-1")


def _same_multipliers(a, b, tol):
    return max(max(np.abs(b - x).min() for x in a), max(np.abs(a - x).min() for x in b)) <= tol


def test_it_is_stored_apart_from_the_one_stride_families(atlas, pfx2):
    assert pfx2.shape[1] == 44 and len(pfx2) >= 10
    assert PERIOD_TWO not in atlas.families and PERIOD_TWO not in atlas.multipliers
    assert PERIOD_TWO not in atlas.keys()  # code that iterates the keys gets (n, 22) gaits only
    assert atlas.period_two_multipliers[PERIOD_TWO].shape == (len(pfx2), 12)
    assert atlas.stable(PERIOD_TWO).shape == atlas.largest_multiplier(PERIOD_TWO).shape == (len(pfx2),)
    assert not pfx2.flags.writeable


def test_every_stored_point_solves_the_period_two_equations(atlas, pfx2):
    worst = max(np.abs(period_two_residual(z, atlas.params)).max() for z in pfx2)
    assert worst <= 1e-9
    bad = pfx2.copy()
    bad[3, 22 + 1] += 1e-6
    with pytest.raises(RuntimeError, match=r"PFx2\[3\] has max\|R\|"):
        check_period_two(atlas.params, {PERIOD_TWO: bad})
    fields = {**empty(), "period_two": {PERIOD_TWO: bad}}  # the atlas is assembled only from checked points
    with pytest.raises(RuntimeError, match=r"PFx2\[3\] has max\|R\|"):
        assemble([], atlas.hopping, [], atlas.params, period_two=fields)
    assert assemble([], atlas.hopping, [], atlas.params, period_two={**fields, "period_two": {PERIOD_TWO: pfx2}})


def test_the_first_point_is_the_doubled_gait_at_the_located_doubling(pfx2, doubling):
    np.testing.assert_allclose(pfx2[0, :HALF], pfx2[0, HALF:], rtol=0, atol=0)
    np.testing.assert_allclose(pfx2[0, :HALF], doubling.z, rtol=0, atol=1e-8)
    assert abs(mean_speed(pfx2[1])[0] - doubling.dx) < 1e-3 and np.abs(pfx2[1] - pfx2[0]).max() > 1e-4


def test_the_points_are_in_branch_order_and_the_branch_ends_where_stride_1_stops_going_forward(atlas, pfx2):
    dx1, dx2 = pfx2[:, 0], pfx2[:, HALF]
    assert np.all(np.diff(dx1) < 0) and np.all(np.diff(dx2) > 0)  # stride 1 the slower, slowing down
    u = PeriodTwoProblem(atlas.params).reduce(pfx2.T).T
    steps = np.linalg.norm(np.diff(u, axis=0), axis=1)
    assert steps.max() <= 1.5 * STEP_MAX and steps.min() > 1e-3  # neighbours along the branch, none repeated
    assert abs(dx1[-1]) < 1e-9 and "reaches 0" in atlas.period_two_ends[PERIOD_TWO]
    mean = mean_speed(pfx2)
    assert mean.max() > mean[0] + 0.1 and mean[-1] < mean.max()  # the mean speed turns back on the way


@pytest.mark.parametrize("index", [5, 30, 50])
def test_the_stored_multipliers_agree_with_differences_of_the_two_stride_map(atlas, pfx2, index):
    z = pfx2[index]
    mu = atlas.period_two_multipliers[PERIOD_TWO][index]
    assert _same_multipliers(mu, period_two_floquet(z, atlas.params), 1e-9)
    assert _same_multipliers(mu, np.linalg.eigvals(two_stride_difference_jacobian(z, atlas.params)), 1e-5)


def test_it_is_stable_just_past_the_doubling_and_each_located_change_is_on_the_unit_circle(atlas):
    stable, mu = atlas.stable(PERIOD_TWO), atlas.period_two_multipliers[PERIOD_TWO]
    assert stable[1:10].all() and not stable.all()
    changes = [c for c in atlas.period_two_stability if not c.reason]
    assert len(changes) >= 3 and {c.kind for c in changes} >= {"-1", "complex"}
    for c in changes:
        assert c.label == PERIOD_TWO and c.located and c.z.shape == (44,)
        assert np.abs(period_two_residual(c.z, atlas.params)).max() <= 1e-9
        m = nontrivial(period_two_floquet(c.z, atlas.params))
        assert np.abs(np.abs(m) - 1).min() <= ON_CIRCLE
        assert np.array_equal(atlas.gaits(PERIOD_TWO)[c.index], c.z)  # a stored point of the family ...
        outside = [int((np.abs(nontrivial(mu[k])) > 1 + 1e-9).sum()) for k in (c.index - 1, c.index + 1)]
        assert outside[0] != outside[1]  # ... between whose neighbours a multiplier crosses the circle


def test_its_classification_and_admissibility(atlas, pfx2):
    assert set(atlas.period_two_labels(PERIOD_TWO)) == {"PF|PF"}
    assert atlas.fine_labels(PERIOD_TWO) == ["PF|PF"] * len(pfx2)
    (row,) = atlas.period_two_admissibility
    assert row.label == PERIOD_TWO and row.points == len(pfx2) and row.pulling == 0
    assert row.reproduced == row.replayed > 0


def test_the_summary_lists_it_and_its_special_points(atlas, pfx2):
    text = atlas.summary()
    assert "mean dx min" in text and f"{mean_speed(pfx2).max():.4f}" in text
    kinds = [line.split()[1] for line in text.splitlines() if line.startswith(PERIOD_TWO)]
    assert kinds.count("start") == kinds.count("end") == 1
    assert kinds.count("stability") == len(atlas.period_two_stability)
    assert "switched at the period doubling of PF" in text and atlas.period_two_ends[PERIOD_TWO] in text


def test_save_and_load_keep_it(atlas, tmp_path):
    back = load_atlas(save_atlas(atlas, tmp_path / "a.npz"))
    assert np.array_equal(back.gaits(PERIOD_TWO), atlas.gaits(PERIOD_TWO))
    assert np.array_equal(back.period_two_multipliers[PERIOD_TWO], atlas.period_two_multipliers[PERIOD_TWO])
    assert back.period_two_ends == atlas.period_two_ends
    assert back.period_two_admissibility == atlas.period_two_admissibility
    for a, b in zip(back.period_two_stability, atlas.period_two_stability, strict=True):
        assert (a.label, a.kind, a.mu, a.index, a.located, a.reason) == (
            b.label,
            b.kind,
            b.mu,
            b.index,
            b.located,
            b.reason,
        )
        assert np.array_equal(a.z, b.z)
    assert back.summary() == atlas.summary()


def test_an_old_file_without_it_loads_and_a_bad_one_is_refused(atlas, tmp_path):
    good = save_atlas(atlas, tmp_path / "good.npz")

    def format5(d):
        d["format"] = np.array(5)
        for k in [k for k in d if k.startswith(("PFx2", "period_two"))]:
            d.pop(k)

    old = tmp_path / "old.npz"
    rewrite_npz(good, old, format5)
    back = load_atlas(old)
    assert back.period_two == {} and back.period_two_stability == () and back.n_points() == atlas.n_points()
    # no period-two table or special points (the explanation of PF's doubling, stored as made, still names it)
    assert not [line for line in back.summary().splitlines() if line.startswith(PERIOD_TWO)]
    assert [line for line in atlas.summary().splitlines() if line.startswith(PERIOD_TWO)]
    cases = {
        "shape": (lambda d: d.__setitem__("PFx2", d["PFx2"][:, :43]), r"\(n, 44\)"),
        "shifted": (lambda d: d["PFx2"].__setitem__(-1, d["PFx2"][-1] * 1.001), r"PFx2\[.*not a period-two gait"),
        "multipliers": (lambda d: d.pop("PFx2_multipliers"), "PFx2_multipliers must be"),
        "change": (
            lambda d: d["period_two_stability_z"].__setitem__(0, d["period_two_stability_z"][0] * 1.01),
            "change",
        ),
    }
    for name, (change, match) in cases.items():
        bad = tmp_path / f"{name}.npz"
        rewrite_npz(good, bad, change)
        with pytest.raises(ValueError, match=match):
            load_atlas(bad)


def test_without_a_located_doubling_there_is_none():
    slow = qg.build_atlas(max_speed=0.5)  # pronking stops before its doubling
    assert slow.period_two == {} and not any(c.label == "PF" and c.kind == "-1" for c in slow.stability)
    unlocated = qg.build_atlas(max_speed=1.0, locate_changes=False, admissibility=False)  # as a body map's
    assert unlocated.period_two == {} and unlocated.period_two_admissibility is None
