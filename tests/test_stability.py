"""Floquet multipliers: the exact return-map Jacobian against differences of the map, and the trivial multiplier."""

import copy
from dataclasses import fields

import numpy as np
import pytest

import quadgait as qg
from helpers import family_tangent
from quadgait.analysis.stability import (
    SECTION,
    difference_jacobian,
    floquet,
    is_stable,
    nontrivial,
    return_map,
    return_map_jacobian,
)


@pytest.fixture(scope="module")
def gaits(atlas):
    return {lab: atlas.point(lab) for lab in ("PF", "BG", "HE", "GG")}


@pytest.mark.parametrize("label", ["PF", "BG", "HE", "GG"])
def test_jacobian_matches_central_differences_of_the_map(gaits, label):
    z = gaits[label]
    M = return_map_jacobian(z)
    s0 = z[list(SECTION)]
    np.testing.assert_allclose(return_map(z), s0, atol=1e-9)  # a gait is a fixed point
    Mn = difference_jacobian(lambda s: return_map(z, state=s), s0, h=1e-6)
    assert np.abs(M - Mn).max() < 1e-5 * max(1.0, np.abs(M).max())


@pytest.mark.parametrize("label", ["PF", "BG", "HE", "GG"])
def test_floquet_matches_central_differences_of_the_replay(gaits, label):
    # the multipliers come from the exact Jacobian; the replay finds every event by root finding
    from quadgait.analysis.stability import replay_map, replay_map_jacobian

    z = gaits[label]
    M = return_map_jacobian(z)
    s0 = z[list(SECTION)]
    np.testing.assert_allclose(replay_map(z, state=s0), s0, atol=1e-8)
    Mn = replay_map_jacobian(z, h=1e-5)
    assert np.abs(M - Mn).max() < 1e-5 * max(1.0, np.abs(M).max())
    mu, mu_n = np.sort_complex(np.linalg.eigvals(M)), np.sort_complex(np.linalg.eigvals(Mn))
    assert np.abs(np.abs(mu) - np.abs(mu_n)).max() < 1e-4 * np.abs(mu).max()


def test_nontrivial_drops_the_multiplier_closest_to_one_and_only_it():
    # -1 has modulus 1 exactly, 1 + 5e-7 lies within 1e-6 of 1 as well: only 1 - 1e-9, the closest to 1, is dropped
    m = np.array([1.3, -1.0, 0.6 + 0.79j, 0.6 - 0.79j, 1 + 5e-7, 1 - 1e-9, 0.0])
    want = np.array([1.3, -1.0, 0.6 + 0.79j, 0.6 - 0.79j, 1 + 5e-7, 0.0])
    np.testing.assert_array_equal(np.sort_complex(nontrivial(m)), np.sort_complex(want))


def test_the_trivial_multiplier_is_the_family_direction_and_only_it_is_dropped(atlas):
    for lab, pts in atlas.families.items():
        for z in pts[:: max(1, len(pts) // 5)]:
            M = return_map_jacobian(z, atlas.params)
            m = floquet(z, atlas.params)
            left = list(m)
            for mu in nontrivial(m):
                left.remove(mu)  # every value it returns is one of the multipliers (ValueError if not)
            (trivial,) = left  # and it leaves out exactly one
            assert abs(trivial - 1) < 1e-6, (lab, z[0], trivial)
            # the one left out belongs to the family direction: the tangent of the family, on the section, is its
            # eigenvector (a neighbouring gait of the family is a fixed point of the map too)
            t = family_tangent(z, lab, atlas.params)[list(SECTION)]
            w, V = np.linalg.eig(M)
            v = V[:, np.argmin(np.abs(w - trivial))]
            assert abs(np.vdot(v, t)) / (np.linalg.norm(v) * np.linalg.norm(t)) > 1 - 1e-6, (lab, z[0])


def test_stability_flag():
    assert is_stable(np.array([1.0, 0.5, -0.3 + 0.2j]))
    assert not is_stable(np.array([1.0, 0.5, 1.2]))
    assert not is_stable(np.array([1.0, 0.5, -1.0]))


def test_stability_changes_along_the_atlas(atlas):
    from quadgait.analysis.stability import stability_changes

    pf = stability_changes(atlas.families["PF"], multipliers=atlas.multipliers["PF"])
    lost = [c for c in pf if 0.3 < c.dx < 1.0]
    # slow pronking loses stability by period doubling: a real multiplier leaves through -1
    assert len(lost) == 1 and lost[0].kind == "-1" and lost[0].located is False and lost[0].label == "PF"
    slow = (atlas.families["PF"][:, 0] > 0.1) & (atlas.families["PF"][:, 0] < 0.5)  # on both sides of dx = 0.1 ...
    assert slow.any() and atlas.stable("PF")[slow].all() and not atlas.stable("PF")[-1]
    located = [c for c in atlas.stability if c.label == "PF" and 0.3 < c.dx < 1.0]
    assert len(located) == 1 and located[0].kind == "-1"
    assert abs(located[0].mu + 1) < 1e-6  # located where the multiplier is -1
    assert abs(qg.residual(located[0].z)).max() < 1e-9
    k = int(np.searchsorted(atlas.families["PF"][:, 0], located[0].dx))
    assert np.array_equal(atlas.families["PF"][k], located[0].z)  # stored as a point of pronking ...
    assert lost[0].index in (k - 1, k)  # ... where its points' multipliers say it is (|mu| = 1 to 1e-9 there)
    # computed from the points alone (multipliers and labels found again) the same change is found
    again = stability_changes(atlas.families["PF"][:20])
    assert [(c.kind, c.index) for c in again] == [(c.kind, c.index) for c in pf if c.index < 19]


def test_plus_one_crossings_are_the_junctions(atlas):
    # a multiplier passes through +1 where a family branches off: located, it lands on the junctions
    junctions = {j.name: j.z[0] for j in atlas.junctions if j.name}
    plus_one = np.array([c.dx for c in atlas.stability if c.kind == "+1"])
    for name in "BCDEF":
        assert min(abs(plus_one - junctions[name])) < 1e-5, name
    near = [c for c in atlas.stability if c.kind == "+1" and min(abs(c.dx - v) for v in junctions.values()) < 1e-5]
    assert all(abs(c.mu - 1) < 1e-6 for c in near)


@pytest.mark.slow
def test_stability_changes_are_special_points():
    atlas = qg.build_atlas(max_speed=5.0)
    kinds = {s.info["change"] for br in atlas.branches for s in br.special_points if s.kind == "stability"}
    assert {"+1", "-1"} <= kinds
    n = sum(1 for br in atlas.branches for s in br.special_points if s.kind == "stability")
    assert n == len(atlas.stability) + len(atlas.unlocated)
    for br in atlas.branches:
        idx = [s.index for s in br.special_points]
        assert idx == sorted(idx) and br.special_points[-1].kind == "end"


def _values(points) -> list:
    """Every field of every special point, arrays as their bytes (``nan`` fields compare equal, as their repr)."""
    out = []
    for s in points:
        v = [getattr(s, f.name) for f in fields(s)]
        out.append([(a.dtype, a.shape, a.tobytes()) if isinstance(a, np.ndarray) else repr(a) for a in v])
    return out


def _bounding_from_a(atlas, n=14):
    """The first ``n`` points of bounding (BG) as the engine continues it from junction A: its fold marked at the
    point before it, no stability changes, and the point before A's branch point as its start."""
    from quadgait.gaits.branching import switch, switch_direction
    from quadgait.gaits.problems import GaitProblem

    pf = atlas.branches[0]
    a = next(s for s in pf.of_kind("bp") if s.test == "sym")
    prob = GaitProblem(symmetry="both")
    sw = switch_direction(prob, a.z, prob.embed(pf.tangents[a.index]), "sym")
    opts = qg.ContinuationOptions(max_points=n, step=0.05, step_max=0.25)
    return next(b for b in (switch(sw, options=opts, sign=k) for k in (1, -1)) if b.labels[-1] == "BG"), a.z


def test_locate_folds_and_mark_changes_return_new_branches_and_change_none(atlas):
    from quadgait.analysis.stability import floquet_many, locate_folds, mark_changes
    from quadgait.atlas.through import through_special_points

    raw, a = _bounding_from_a(atlas)
    before = copy.deepcopy(_values(raw.special_points))
    located, n = locate_folds(raw, atlas.params, "both")
    assert _values(raw.special_points) == before  # the branch given is not changed ...
    fold, was = located.of_kind("fold")[0], raw.of_kind("fold")[0]
    assert located is not raw and n == 1 and fold.located and was.located is None  # ... the new one has its fold
    assert not np.array_equal(fold.z, was.z) and np.array_equal(located.points, raw.points)
    mults = floquet_many(raw.points, atlas.params)
    at_folds = _values(located.special_points)
    marked, found = mark_changes(located, atlas.params, "both", mults)
    assert _values(located.special_points) == at_folds and found
    assert len(marked.special_points) == len(located.special_points) + len(found)
    marks = _values(marked.special_points)
    through, m, _ = through_special_points(marked, atlas.params, "both", mults, start=a)
    assert _values(marked.special_points) == marks and len(marked.points) == len(raw.points)  # ... nor this one
    assert len(through.points) > len(raw.points) and np.array_equal(through.points[0], a)
    assert len(m) == len(through.points)
    assert all(isinstance(b.special_points, tuple) for b in (raw, located, marked, through, *atlas.branches))


def test_nudged_stable_and_unstable_gaits(atlas):
    from quadgait.analysis.stability import apex_deviations, nudged_replay

    slow, bound = atlas.point("PF", dx=0.3), atlas.point("BG", dx=6.0)
    mu_slow = np.abs(nontrivial(floquet(slow))).max()
    mu_bound = np.abs(nontrivial(floquet(bound))).max()
    assert mu_slow < 1 < mu_bound
    d_slow = apex_deviations(slow, eps=1e-3, strides=6)
    d_bound = apex_deviations(bound, eps=1e-6, strides=6)
    assert d_slow.shape == d_bound.shape == (6,)
    assert d_slow[-1] < d_slow[0] and d_bound[-1] > 50 * d_bound[0]
    # an unstable gait's deviation grows by about its largest multiplier per stride
    rate = (d_bound[-1] / d_bound[2]) ** (1 / 3)
    assert abs(rate - mu_bound) < 0.1 * mu_bound
    tr = nudged_replay(slow, eps=0.05, strides=2)
    assert tr.T == pytest.approx(2 * slow[21], rel=0.05)
    assert tr.state[0, 9] == pytest.approx(slow[4] + 0.05)  # the nudge is to the apex pitch rate


def test_kept_jacobians_give_the_same_multipliers_as_recomputing_them(atlas):
    """The builder takes every point's multipliers from the Jacobians its continuation kept (Branch.data)."""
    from quadgait.analysis.stability import floquet, floquet_many

    for lab in ("PF", "BG", "HE", "GG"):
        pts = atlas.families[lab][:: max(1, len(atlas.families[lab]) // 5)]
        want = np.array([floquet(z, atlas.params) for z in pts])
        jac = [qg.jacobian(z, atlas.params) for z in pts]
        np.testing.assert_array_equal(floquet_many(pts, atlas.params, jac), want)
        np.testing.assert_array_equal(floquet_many(pts, atlas.params), want)
        k = int(np.flatnonzero((atlas.families[lab] == pts[1]).all(axis=1))[0])
        np.testing.assert_array_equal(atlas.multipliers[lab][k], want[1])  # what the builder stored
    # a wrong Jacobian gives other multipliers, so the comparison can fail
    bad = [J + 1e-3 * np.eye(22) for J in jac]
    assert np.abs(floquet_many(pts, atlas.params, bad) - want).max() > 1e-6
