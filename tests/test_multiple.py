"""The multiple point A: its null space, the reduced equations, and the branches started from it."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.atlas.builder import default_options
from quadgait.gaits import multiple
from quadgait.gaits.branching import switch, switch_direction
from quadgait.gaits.families import FAMILIES
from quadgait.gaits.problems import GaitProblem
from quadgait.gaits.symmetry import images, polyline_distance
from quadgait.model.layout import DX, LIFTOFF, PHI, TOUCHDOWN, canonical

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
    targets = [j for j in atlas.junctions if j.name and j.name in "BCDE"]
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


def _from_junction(atlas, name):
    """The half-bound switched onto at junction ``name`` (B-E) on a bounding branch, the way the atlas once
    reached the half-bounds, followed until it ends on A."""
    j = next(j for j in atlas.junctions if j.name == name)
    br, s = next((b, s) for b in atlas.branches for s in b.of_kind("bp") if np.linalg.norm(s.z - j.z) < 1e-9)
    prob = GaitProblem(symmetry="both")
    sw = switch_direction(prob, s.z, prob.embed(br.tangents[s.index]), s.info["test"])
    return switch(sw, options=default_options(), targets=[atlas.junction("A").z])


def _farthest(br, dx_a):
    """The apex speed farthest from A's on a branch (its points and its located special points)."""
    dx = np.r_[br.points[:, DX], [s.z[DX] for s in br.special_points if s.kind in ("bp", "fold")]]
    return dx[np.argmax(np.abs(dx - dx_a))]


@pytest.mark.parametrize(
    ("name", "sense", "family", "end"),
    [
        ("bounding", 1, "BG", ""),
        ("bounding", -1, "BE", ""),
        ("half-bound F", 1, "FG", "D"),
        ("half-bound F", -1, "FE", "E"),
        ("half-bound H", 1, "HG", "B"),
        ("half-bound H", -1, "HE", "C"),
    ],
)
def test_branches_from_a_are_the_families_reached_through_b_to_e(started, atlas, name, sense, family, end):
    branches, names = started
    br = next(b for d, s, b in branches if d.name == name and s == sense)
    assert max(set(br.labels), key=br.labels.count) == family
    dx_a = atlas.junction("A").z[DX]
    if not end:
        assert br.end_reason == "parameter bound"
        assert _farthest(br, dx_a) == pytest.approx(10.0)
        return
    # it ends on the junction where its family meets bounding ...
    assert br.end_reason.startswith("reached junction")
    assert names[int(br.end_reason.split()[-1])] == end
    # ... and the branch switched onto there runs back to A: the same curve, with the same special points
    back = _from_junction(atlas, end)
    assert back.end_reason.startswith("reached junction") and max(set(back.labels), key=back.labels.count) == family
    assert _farthest(br, dx_a) == pytest.approx(_farthest(back, dx_a), abs=5e-3)  # a fold, to the point spacing
    located = [s.z[DX] for s in back.of_kind("bp") if s.info["du"] <= 1e-5 and s.index < len(back.points) - 2]
    mine = np.array([s.z[DX] for s in br.of_kind("bp")])
    for dx in located:
        assert min(abs(mine - dx)) < 1e-5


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
        assert min(_distance(mid, atlas.families[lab]) for lab in FAMILIES) > 0.1  # none of the paper's nine
        assert _distance(mid, atlas.families["GP"]) < 1e-6 if name == "pace" else True  # the atlas's GP


def test_a_stiffer_body_switches_at_its_less_precisely_located_multiple_point():
    # k = 15: the symmetric test's zero at A is bracketed to 1.1e-5, above builder.LOCATED; the analysis of
    # the reduced equations (forbidden terms 1.5e-5 of the largest) shows the point is good enough
    a = qg.build_atlas(qg.Params(k=15), max_speed=6.5, locate_changes=False)
    assert {"BG", "BE", "FG", "FE", "HG", "HE", "GP"} <= set(a.families)
    assert {j.child for j in a.junctions if j.name == "A" and j.kind == "switch"} >= {"BG", "FG", "HG", "GP"}
