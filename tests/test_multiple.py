"""The multiple point A: its null space, the reduced equations, and the branches started from it."""

import numpy as np
import pytest

from quadgait import multiple
from quadgait.builder import default_options
from quadgait.layout import DX, LIFTOFF, PHI, TOUCHDOWN, canonical
from quadgait.problems import GaitProblem
from quadgait.symmetry import images, polyline_distance

LH, LF, RH, RF = range(4)


@pytest.fixture(scope="module")
def at_a(atlas):
    pf = atlas.branches[0]
    s = next(s for s in pf.of_kind("bp") if s.info["test"] == "sym")
    t = GaitProblem(symmetry="both").embed(pf.tangents[s.index])
    return multiple.analyse(s.z, t)


@pytest.fixture(scope="module")
def started(at_a, atlas):
    """Every branch from A; the half-bounds end on the junctions B-E (found as branch points of bounding)."""
    targets = [j for j in atlas.junctions if j.name in "BCDE" and j.kind == "switch"]
    free = multiple.follow(at_a, options=default_options(), names=("bounding", "pace", "trot"))
    bounded = multiple.follow(
        at_a, options=default_options(), targets=[j.z for j in targets], names=("half-bound F", "half-bound H")
    )
    return free + bounded, [j.name for j in targets]


def test_null_space_is_four_dimensional_and_splits_by_symmetry(at_a):
    assert at_a.dimensions == {"sym": 2, "hind": 1, "front": 1}
    s = at_a.singular_values
    assert s[-3:].max() < 1e-7 < 1e-2 < s[-4]  # three zero singular values and a clear gap (the fourth is free)
    K = at_a.kernel
    np.testing.assert_allclose(K.T @ K, np.eye(4), atol=1e-9)
    J = np.delete(GaitProblem().full(GaitProblem().reduce(at_a.z))[1], 1, axis=0)
    assert np.abs(J @ K).max() < 1e-7


def test_reduced_equations_have_the_equivariant_form(at_a):
    C = at_a.coefficients
    t, b, h, f = range(4)
    assert at_a.forbidden() < 1e-4  # every term that symmetry forbids is absent
    assert abs(C[0, b, t]) > 1e-3 and abs(C[0, h, h]) > 1e-3
    # along pronking the hind and front blocks are the same: the same t-coefficient, opposite split terms
    # (to the precision of A, located to |du| <= 1e-6)
    assert C[1, t, h] == pytest.approx(C[2, t, f], rel=1e-4)
    assert C[0, h, h] == pytest.approx(-C[0, f, f], rel=1e-4)


def test_directions_and_branch_count(at_a):
    names = [d.name for d in at_a.directions]
    assert names == ["bounding", "half-bound F", "half-bound H", "pace", "trot"]
    assert at_a.n_branches() == 16
    d = {d.name: d for d in at_a.directions}
    assert np.allclose(d["bounding"].xi[2:], 0) and np.allclose(d["half-bound F"].xi[2], 0)
    assert np.allclose(d["pace"].xi[:2], 0) and d["pace"].xi[2] == pytest.approx(d["pace"].xi[3], rel=1e-4)


def test_a_regular_point_is_refused(atlas):
    pf = atlas.branches[0]
    t = GaitProblem(symmetry="both").embed(pf.tangents[20])
    with pytest.raises(ValueError, match="null space of dimension 1"):
        multiple.analyse(pf.points[20], t)


def _distance(points, family):
    fam = canonical(family)
    return max(min(polyline_distance(w, fam) for w in images(z)) for z in points)


def _located_bps(atlas, family):
    """The cleanly located branch points inside the atlas's branches of ``family`` (not at A, not at their ends)."""
    out = []
    for br in atlas.branches:
        for s in br.of_kind("bp"):
            i = min(s.index, len(br.labels) - 1)
            if br.labels[i] == family and s.info["du"] <= 1e-5 and 0 < s.index < len(br.points) - 2:
                out.append(s.z[DX])
    return out


@pytest.mark.parametrize(
    ("name", "sense", "family", "end"),
    [
        ("bounding", 1, "BE", ""),
        ("bounding", -1, "BG", ""),
        ("half-bound F", 1, "FG", "D"),
        ("half-bound F", -1, "FE", "E"),
        ("half-bound H", 1, "HG", "B"),
        ("half-bound H", -1, "HE", "C"),
    ],
)
def test_branches_from_a_are_the_families_reached_through_b_to_e(started, atlas, name, sense, family, end):
    branches, names = started
    br = next(b for d, s, b in branches if d.name == name and s == sense)
    if end:  # it ends on the junction where the atlas's family branches off bounding
        assert br.end_reason.startswith("reached junction")
        assert names[int(br.end_reason.split()[-1])] == end
    else:
        assert br.end_reason == "parameter bound"
    assert max(set(br.labels), key=br.labels.count) == family
    # the same speed farthest from A (a fold, to the spacing of unlocated folds, or the bound) ...
    dx_a = br.points[0, DX]

    def farthest(P):
        lo, hi = P[:, DX].min(), P[:, DX].max()
        return lo if abs(lo - dx_a) > abs(hi - dx_a) else hi

    located = [s.z for s in br.special_points if s.kind in ("bp", "fold")]  # a fold may fall between points
    assert farthest(np.vstack([br.points, *located])) == pytest.approx(farthest(atlas.families[family]), abs=5e-3)
    # ... and the same branch points on the way
    mine = [s.z[DX] for s in br.of_kind("bp")]
    for dx in _located_bps(atlas, family):
        assert min(abs(np.array(mine) - dx)) < 1e-5


def test_the_gallops_from_a_are_a_pace_and_a_trot_with_the_pitch_at_rest(started, atlas):
    got = {d.name: b for d, s, b in started[0] if d.name in ("pace", "trot")}
    for name, partner in (("pace", LF), ("trot", RF)):
        P = got[name].points
        assert np.abs(P[:, PHI]).max() < 1e-9 and np.abs(P[:, 4]).max() < 1e-9  # no pitching at all
        np.testing.assert_allclose(P[:, TOUCHDOWN[LH]], P[:, TOUCHDOWN[partner]], atol=1e-9)
        np.testing.assert_allclose(P[:, LIFTOFF[LH]], P[:, LIFTOFF[partner]], atol=1e-9)
        assert np.abs(P[:, TOUCHDOWN[LH]] - P[:, TOUCHDOWN[RH]]).max() > 0.1  # left and right apart
        assert P[:, DX].max() == pytest.approx(10.0) and P[:, DX].min() < P[0, DX] - 0.05  # slower first, then turns
        mid = P[len(P) // 2 : len(P) // 2 + 1]
        assert min(_distance(mid, pts) for pts in atlas.families.values()) > 0.1  # none of the paper's nine
