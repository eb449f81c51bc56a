"""Every special point of the atlas explained (quadgait.analysis.special), folds located, the table in the summary."""

import numpy as np
import pytest

import quadgait as qg
from helpers import energy_slope, family_tangent
from quadgait.analysis.special import CATEGORIES, diagnose
from quadgait.analysis.stability import floquet
from quadgait.atlas.storage import load_atlas, save_atlas
from quadgait.gaits.primaries import hopping_branch
from quadgait.gaits.problems import GaitProblem
from quadgait.gaits.symmetry import is_near, symmetry_of_label
from quadgait.model.layout import DX


def test_every_special_point_of_the_default_atlas_is_explained(atlas):
    assert atlas.special
    cats = {s.category for s in atlas.special}
    assert cats <= set(CATEGORIES)
    assert not cats & {"unexplained", "failed", "budget"}, [s for s in atlas.special if s.category == "unexplained"]
    hop = hopping_branch(atlas.params)  # explained with the branches: its end and its two branch points
    branches = [*atlas.branches, hop]
    n = sum(len(br.special_points) for br in branches)
    starts = sum(1 for br in branches for s in br.special_points if s.kind == "end" and s.index == 0)
    assert len(atlas.special) == n - starts  # every special point of every branch, none left out
    assert [s.kind for s in hop.special_points] == ["bp", "bp", "end"]


def test_the_ends_of_hopping_in_place_are_explained(atlas):
    hop = [s for s in atlas.special if s.label == "PF" and abs(s.dx) < 1e-9 and s.kind in ("bp", "end")]
    notes = [s.note for s in hop]
    assert any("where PF branches off" in n for n in notes) and any("where P2 branches off" in n for n in notes)
    end = next(s for s in hop if s.kind == "end")
    # hopping in place ends where the apex reaches one leg length: a lift-off meets the apex
    assert end.category == "non-smooth" and "meets the apex" in end.note and abs(end.z[1] - 1.0) < 1e-6


#: A located crossing has a second multiplier this close to +1: the location narrows the chord between two branch
#: points to 1e-6 (stability.locate_change), over which the multiplier moves by less (2.6e-8 at most on this atlas).
MU_TOL = 1e-6
#: The energy's slope along the family at a located crossing at a fold in energy (1.3e-6 at most on this atlas, the
#: location's bracket and the differences); at the folds in apex speed it is 1.8e-3 or more.
SLOPE_TOL = 1e-5
#: Where a crossing at a branch point lies from that branch point or junction: both are located to 1e-6 of a chord.
Z_TOL = 1e-5
#: The +1 crossings the location did not put on the circle: it followed another multiplier, which ends at |mu| =
#: 0.910 on FE (near 3.839) and 1.0003 on HE (near 6.137). Their cause is checked at the two points around them.
UNLOCATED = ["FE", "HE"]


def _slopes_across(branch, lo, hi, params):
    """The energy's slope along the family at the points ``lo`` and ``hi`` of ``branch``, both taken forwards."""
    chord = branch.points[hi] - branch.points[lo]
    out = []
    for z, label in zip(branch.points[[lo, hi]], [branch.labels[lo], branch.labels[hi]], strict=True):
        t = family_tangent(z, label, params)
        out.append(energy_slope(z, t * np.sign(t @ chord), params))
    return out


def test_every_plus_one_crossing_sits_on_its_cause(atlas):
    # A real multiplier through +1 happens where the family's energy turns back or where another family meets it.
    # Energy is conserved, so the family's direction is the trivial multiplier's eigenvector; where the energy turns
    # back a second multiplier joins it at +1 (near a fold in apex speed, not at it). Checked on the gaits, not by
    # special's rule (a fold or branch point within SAME_SPEED in apex speed or between the same two points).
    p = atlas.params
    crossings = [s for s in atlas.special if s.kind == "stability" and s.test == "+1"]
    assert {s.category for s in crossings} == {"at a fold", "at a branch pt"}
    marks = {s.z.tobytes(): (br, s.index) for br in atlas.branches for s in br.special_points if s.kind == "stability"}
    unlocated = {c.z.tobytes() for c in atlas.unlocated}
    meeting = [s.z for s in atlas.special if s.kind == "bp"] + [j.z for j in atlas.junctions]
    for s in crossings:
        located = s.z.tobytes() not in unlocated
        assert np.abs(qg.residual(s.z, p)).max() <= 1e-9, s
        if located:
            assert np.sort(np.abs(floquet(s.z, p) - 1))[1] < MU_TOL, s  # the trivial multiplier and this one
        if s.category == "at a branch pt":
            assert located and is_near(s.z, meeting, Z_TOL), s
            continue
        br, k = marks[s.z.tobytes()]  # the energy turns back at its point k (located), or between k and k + 1
        # points of the branch that are special points of it (stored there, quadgait.atlas.through), not steps
        special = [j for j, z in enumerate(br.points) if any(np.array_equal(z, o.z) for o in br.special_points)]
        stored = k in special and np.array_equal(br.points[k], s.z)
        step = next(j for j in range(k + 1, len(br.points)) if j not in special)  # the next step of the continuation
        before, after = _slopes_across(br, *((k - 1, k + 1) if stored else (k, step)), p)
        assert before * after < 0, (s, before, after)
        if located:  # and at the crossing itself it is stationary
            assert abs(energy_slope(s.z, family_tangent(s.z, s.label, p), p)) < SLOPE_TOL, s
    assert sorted(c.label for c in atlas.unlocated if c.kind == "+1") == UNLOCATED


def test_the_gallop_stability_change_near_5_71_is_at_its_located_fold(atlas):
    folds = [s for s in atlas.special if s.label == "GG" and s.kind == "fold" and 5.6 < s.dx < 5.8]
    change = [s for s in atlas.special if s.label == "GG" and s.kind == "stability" and 5.6 < s.dx < 5.8]
    assert len(folds) == len(change) == 1
    assert abs(folds[0].dx - change[0].dx) < 1e-4  # once 0.018 apart: the fold was marked at the point before


def test_located_folds_have_no_speed_component_in_their_tangent(atlas):
    folds = [(br, s) for br in atlas.branches for s in br.of_kind("fold")]
    assert folds and all(s.info["located"] for _, s in folds)
    for br, s in folds:
        lab = br.labels[min(s.index, len(br.labels) - 1)]
        prob = GaitProblem(symmetry=symmetry_of_label(lab))
        u = prob.reduce(s.z)
        assert np.abs(qg.residual(s.z)).max() <= 1e-9
        t = prob.tangent(u, prob.evaluate(u)[1])
        assert abs(t[DX]) < 1e-4, (lab, s.z[DX], t[DX])


def test_the_crossing_of_the_pace_and_the_gallop_is_seen_from_both(atlas):
    cross = [s for s in atlas.special if s.category == "crossing"]
    assert {s.label for s in cross} >= {"GP"}
    gp = next(s for s in cross if s.label == "GP")
    other = [s for s in cross if s.label in ("GG", "GE")]
    assert other and abs(other[0].dx - gp.dx) < 1e-3


def test_the_summary_and_the_file_keep_the_table(atlas, tmp_path):
    text = atlas.summary()
    assert "explanation" in text and "multiple point" in text and "crossing" in text
    back = load_atlas(save_atlas(atlas, tmp_path / "a.npz"))
    assert [(s.label, s.kind, s.category, s.note) for s in back.special] == [
        (s.label, s.kind, s.category, s.note) for s in atlas.special
    ]
    assert np.array_equal(np.array([s.z for s in back.special]), np.array([s.z for s in atlas.special]))
    assert "explanation" in back.summary()


def _events(td, lo, T=1.0):
    z = np.zeros(22)
    z[21] = T
    z[[13, 15, 17, 19]] = td
    z[[14, 16, 18, 20]] = lo
    return z


def test_diagnose_names_the_events_that_meet():
    # hand-built strides: a touchdown close to the apex; a stance shrinking to nothing; nothing close
    assert diagnose(_events([0.002, 0.3, 0.5, 0.7], [0.2, 0.45, 0.65, 0.85])).startswith("td_LH meets the apex")
    assert diagnose(_events([0.1, 0.3, 0.5, 0.7], [0.2, 0.3004, 0.65, 0.85])).startswith("td_LF meets lo_LF")
    assert diagnose(_events([0.1, 0.3, 0.5, 0.7], [0.2, 0.45, 0.65, 0.85])) == ""
    # events that a symmetry pairs (the two hind legs together) are one event, not a meeting
    assert diagnose(_events([0.1, 0.3, 0.1, 0.7], [0.2, 0.45, 0.2, 0.85])) == ""
    # wrapped times: a lift-off just before the end of the stride meets the apex at t = 0
    assert "lo_RF meets the apex" in diagnose(_events([0.1, 0.3, 0.5, 0.7], [0.2, 0.45, 0.65, 0.9995]))


def test_kinds_and_categories_are_typed_and_equal_to_their_strings(atlas):
    from quadgait.analysis.special import Category, Special
    from quadgait.analysis.stability import StabilityChange
    from quadgait.engine.core import Kind
    from quadgait.gaits.branching import JunctionKind
    from quadgait.gaits.problems import GaitKind, SectionCrossing, point_kind

    assert all(isinstance(j.kind, JunctionKind) for j in atlas.junctions)
    assert {j.kind for j in atlas.junctions} == {"switch", "end"}
    assert all(isinstance(s.kind, (Kind, GaitKind)) and isinstance(s.category, Category) for s in atlas.special)
    assert point_kind("stability") is GaitKind.STABILITY and point_kind(Kind.FOLD) is Kind.FOLD
    with pytest.raises(ValueError, match="unknown kind of special point 'kink'"):
        point_kind("kink")
    with pytest.raises(ValueError):
        Special("BG", "fold", "", atlas.special[0].z, "no such category", "")
    # a gait-layer point carries its layer's typed record; the engine's own kinds carry none
    for br in atlas.branches:
        for sp in br.special_points:
            if sp.kind is GaitKind.STABILITY:
                assert isinstance(sp.detail, StabilityChange) and sp.info["change"] == sp.detail.kind
                assert any(c is sp.detail for c in [*atlas.stability, *atlas.unlocated]) or not sp.detail.located
            elif sp.kind is GaitKind.SECTION:
                assert isinstance(sp.detail, SectionCrossing) and sp.detail.into in ("stance", "flight")
            else:
                assert sp.detail is None
