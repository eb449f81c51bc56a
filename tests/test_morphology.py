"""Other bodies: continuation in a body parameter, junction paths, atlases of unbalanced bodies."""

import shutil

import numpy as np
import pytest

import quadgait as qg
from helpers import energy_slope, family_tangent
from quadgait.atlas.builder import default_options
from quadgait.atlas.core import PAPER_JUNCTIONS
from quadgait.atlas.storage import cache_path
from quadgait.gaits.bodies import JunctionPath, continue_junction, continue_parameter, junction_slope, junction_test
from quadgait.gaits.problems import GaitProblem, JunctionProblem
from quadgait.gaits.symmetry import is_near
from quadgait.maps import morphology
from quadgait.maps.morphology import junction_path, sweep_bodies


def test_balance():
    assert qg.is_balanced(qg.Params())
    assert qg.is_balanced(qg.Params(lb=0.4, kr=qg.balanced_kr(0.4)))
    assert not qg.is_balanced(qg.Params(kr=0.75))
    assert qg.balanced_kr(0.4) == pytest.approx(1.5)  # 0.4 * 1.5 = 0.6 = 1 - 0.4
    with pytest.raises(ValueError, match="0 < lb < 1"):
        qg.balanced_kr(1.2)
    with pytest.raises(ValueError, match="balanced"):
        qg.hopping_in_place(params=qg.Params(kr=0.75))


def test_continue_parameter_carries_a_gait_to_another_body(atlas):
    z0 = atlas.point("BG", 6.0)
    target = qg.Params(J=3.0)
    path = continue_parameter(z0, atlas.params, "J", 3.0)
    z = path.z
    assert z[0] == pytest.approx(z0[0], abs=1e-9)  # the apex speed is held
    assert np.abs(qg.residual(z, target)).max() < 1e-9
    assert np.abs(qg.residual(z, atlas.params)).max() > 1e-6  # it is a gait of the new body, not the old one
    assert path.branch.coords[-1, -1] == 3.0 and (path.name, path.value) == ("J", 3.0)
    assert qg.classify(z, params=target) == "BG"
    assert continue_parameter(z0, atlas.params, "J", 2.0).branch is None  # already there


def test_continue_parameter_reports_a_fold(atlas):
    # at dx = 6.38 the bounding gait exists only down to kr of about 0.87: the curve turns back
    z0 = atlas.families["BG"][len(atlas.families["BG"]) // 2]
    with pytest.raises(qg.ContinuationError, match="turns back") as err:
        continue_parameter(z0, atlas.params, "kr", 0.5)
    assert 0.5 < err.value.branch.coords[:, -1].min() < 0.95
    with pytest.raises(ValueError, match="allowed parameters"):
        continue_parameter(z0, atlas.params, "L", 2.0)
    with pytest.raises(ValueError, match="outside the allowed range"):
        continue_parameter(z0, atlas.params, "lb", 1.5)


def test_junction_path_against_J(atlas):
    jb = atlas.junction("B")
    path = continue_junction(jb.z, atlas.params, "J", (1.5, 3.0), test="hind")
    assert isinstance(path, JunctionPath) and path.parameter == "J"
    assert path.reached == (1.5, 3.0)
    assert path.residual.max() < 1e-9
    # every stored point is a zero of the hind-pair test function at its own body: the 4 x 4 hind-difference
    # block of the Jacobian is singular there (checked with an SVD, not with the code's determinant)
    C = GaitProblem(symmetry="both").blocks["hind"]
    for z, v in zip(path.z[::10], path.value[::10], strict=True):
        J = qg.jacobian(z, qg.Params(J=v))
        s = np.linalg.svd(C.T @ J @ C, compute_uv=False)
        assert s[-1] < 1e-6 * s[0]
    # the junction moves with J (about 4.41 at J = 1.5 and 4.60 at J = 3)
    dx = np.interp([1.5, 3.0], path.value, path.dx)
    assert dx[1] - dx[0] > 0.1
    assert path.distance(2.0, jb.z[0]) < 1e-9 and path.distance(2.0, jb.z[0] + 0.1) > 0.09
    # the slope at the body, from one tangent, is the path's slope (central difference over the path's points)
    slope = morphology.junction_sensitivity("B", "J")
    near = np.interp([1.98, 2.02], path.value, path.dx)
    assert slope == pytest.approx((near[1] - near[0]) / 0.04, rel=0.02)
    assert slope == pytest.approx(junction_slope(jb.z, atlas.params, "J"), rel=1e-12)
    with pytest.raises(ValueError, match="must contain"):
        continue_junction(jb.z, atlas.params, "J", (2.5, 3.0))
    with pytest.raises(ValueError, match="not defined on symmetry"):
        JunctionProblem(atlas.params, "J", "front", "hind")


@pytest.mark.slow
def test_unbalanced_body_atlas(unbalanced):
    p = qg.Params(kr=0.75)
    a = unbalanced
    assert a.params == p
    assert len(a.hopping) == 0  # an unbalanced body pitches: no hopping in place
    assert "PF" not in a.families  # no pronking: hind and front legs no longer land together
    assert {"BG", "FG", "HG", "GG"} <= set(a.families)
    for lab, pts in a.families.items():
        for z in pts[:: max(1, len(pts) // 8)]:
            assert np.abs(qg.residual(z, p)).max() < 1e-9, lab
            if not is_near(z, a.junction_z, 1e-12):  # a junction stored in a family is a gait of the one it is on
                shared = [k for k, o in a.families.items() if k != lab and is_near(z, o, 1e-12)]
                assert qg.classify(z, params=p) in {lab, *shared}  # where two families meet, both hold the point
            assert z[0] >= -1e-9
    assert not [j for j in a.junctions if j.name == "A"]  # the pitchfork on pronking has unfolded


def test_the_crossings_are_explained_and_nothing_on_the_body_is_unexplained(unbalanced):
    cats = {s.category for s in unbalanced.special}
    assert "through the apex" in cats and not cats & {"unexplained", "failed"}
    ends = [s for s in unbalanced.special if s.kind == "end" and s.category == "non-smooth"]
    # what is left is a grazing touchdown: a stance that shrinks to nothing cannot be crossed
    assert ends and all("grazing" in s.note for s in ends)
    assert not [s for s in unbalanced.special if s.category == "non-smooth" and "meets the apex" in s.note]


def test_a_multiplier_through_plus_one_at_an_energy_fold_is_explained_there(unbalanced):
    # Where a family's energy turns back a second multiplier joins the trivial one at +1, whether its apex speed turns
    # back there or not (energy is conserved: the family direction is the trivial multiplier's eigenvector). The
    # crossings explained so are checked at the located gaits: a second multiplier at +1 (the location's bracket, 1e-6
    # of a chord, leaves 3.1e-6 at most on this body), the energy's slope along the family zero (3e-9 at most here;
    # 5e-4 and more at the folds in apex speed but two), and no fold of the family within a continuation step
    # (default_options().step_max; the nearest is 0.79 away). Those the location did not put on the circle (it
    # followed another multiplier; BE near 0.104, which chapter 13 cites, is one) cannot be checked at a gait.
    p = unbalanced.params
    unlocated = {c.z.tobytes() for c in unbalanced.unlocated}
    at = [s for s in unbalanced.special if s.kind == "stability" and s.test == "+1" and "energy" in s.note]
    located = [s for s in at if s.z.tobytes() not in unlocated]
    assert located and all(s.category == "at a fold" for s in at)
    for s in located:
        assert np.abs(qg.residual(s.z, p)).max() <= 1e-9, s
        assert np.sort(np.abs(qg.floquet(s.z, p) - 1))[1] < 1e-5, s
        assert abs(energy_slope(s.z, family_tangent(s.z, s.label, p), p)) < 1e-5, s
        folds = [f.z for f in unbalanced.special if f.kind == "fold" and f.label == s.label]
        assert not is_near(s.z, folds, default_options().step_max), s


@pytest.mark.slow
def test_a_balanced_body_keeps_forward_gaits_only():
    # on J = 1.5 the half-bounds run down to apex speed 0; going on through it, into backward gaits, spawned a
    # branch point at dx = 0 on every crossing, 3096 points in all
    a = qg.cached_atlas(qg.Params(J=1.5))  # chapter 12 draws its junctions: one build for both
    for lab, pts in a.families.items():
        assert pts[:, 0].min() > -1e-12, lab
    he = [s for s in a.special if s.kind == "end" and s.label == "HE" and abs(s.dx) < 1e-12]
    assert he and he[0].category == "bound"
    assert a.n_points() < 1000
    # chapter 12 follows every junction of the paper's map to this body: each is here, between the paper's families,
    # and A is the multiple point, where every family but P2 starts
    for name, (parent, children, _) in PAPER_JUNCTIONS.items():
        assert any(j.name == name and j.parent == parent and j.child in children.split("/") for j in a.junctions), name
    at_a = [j for j in a.junctions if j.name == "A"]
    from_pf = [j.child for j in a.junctions if j.kind == "switch" and j.parent == "PF" and j.child != "P2"]
    assert sorted(j.child for j in at_a) == sorted(from_pf) and all(np.array_equal(j.z, at_a[0].z) for j in at_a)


def test_sweep_bodies():
    bodies = sweep_bodies((0.4, 0.5), (0.5, 1.0))
    assert [(b.lb, b.kr) for b in bodies] == [(0.4, 1.0), (0.5, 1.0), (0.5, 0.5)]


def test_junction_test_follows_the_broken_pair():
    assert junction_test("BG", "HG") == ("both", "hind")
    assert junction_test("BE", "FE") == ("both", "front")
    assert junction_test("FG", "GG") == ("hind", "hind")
    assert junction_test("HE", "GE") == ("front", "front")
    assert junction_test("PF", "BG") == ("both", "hind")
    with pytest.raises(ValueError, match="no pair-exchange test"):
        junction_test("BG", "BE")


def test_junction_path_is_cached_and_validated(tmp_path, monkeypatch, atlas):
    shutil.copy(cache_path(), tmp_path / cache_path().name)  # the run's atlas, not a second build
    monkeypatch.setenv("QUADGAIT_CACHE", str(tmp_path))
    first = junction_path("B", parameter="J", bounds=(1.9, 2.2))
    assert np.all(np.diff(first.dx) > 0)  # B moves up with J
    files = sorted(tmp_path.glob("junction_B_*.npz"))
    assert len(files) == 1
    with np.load(files[0]) as f:
        assert int(f["format"]) == 1 and str(f["parameter"]) == "J"
    again = junction_path("B", parameter="J", bounds=(1.9, 2.2))
    np.testing.assert_array_equal(again.z, first.z)
    files[0].write_bytes(b"not a zip file")  # a corrupt cache file is recomputed, not trusted
    third = junction_path("B", parameter="J", bounds=(1.9, 2.2))
    np.testing.assert_allclose(third.dx, first.dx, atol=1e-9)
    # junction A does not move with J (pronking does not pitch). It is a multiple point, where the
    # junction equations are singular, so its path is only good to about 1e-5 in speed.
    a = junction_path("A", parameter="J", bounds=(1.9, 2.2))
    assert np.ptp(a.dx) < 1e-4 and a.residual.max() < 1e-9
    with pytest.raises(ValueError, match="no junction 'Q'"):
        junction_path("Q", parameter="J", bounds=(1.9, 2.2))
