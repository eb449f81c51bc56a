"""Branches through their special points: junctions, folds and stability changes are stored points of the atlas."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.engine.core import Kind
from quadgait.gaits.problems import GaitKind
from quadgait.gaits.symmetry import images
from quadgait.model.layout import DX

#: The families that start at junction A (the multiple point on pronking).
THROUGH_A = ("BG", "BE", "FG", "FE", "HG", "HE", "GP")


def _stored(z, points, tol=1e-12) -> bool:
    """Whether ``z`` or one of its mirror images is a row of ``points`` (to ``tol``)."""
    return any(np.linalg.norm(points - w, axis=1).min() <= tol for w in images(z))


def test_every_family_through_a_starts_at_a(atlas):
    a = atlas.junction("A").z
    for lab in THROUGH_A:
        first = atlas.families[lab][0]
        assert np.abs(first - a).max() <= 1e-8, lab  # not one step (|dZ| = 0.05) away from it
        assert atlas.families[lab][0, DX] == pytest.approx(a[DX], abs=1e-8)
    assert _stored(a, atlas.families["PF"])  # and A is a point of pronking too


def test_every_junction_is_a_stored_point_of_both_its_families(atlas):
    for j in atlas.junctions:
        child = atlas.families[j.child]
        if j.child != "P2":  # P2 leaves hopping in place, which is not a family (and ends where pronking leaves it)
            assert _stored(j.z, atlas.families[j.parent]), j
        assert _stored(j.z, child), j
        end = 0 if j.kind == "switch" else -1  # where the child starts, or where it ends
        assert any(np.abs(child[end] - w).max() <= 1e-12 for w in images(j.z)), j


def test_every_located_fold_stability_change_and_branch_point_is_a_stored_point_of_its_branch(atlas):
    n = 0
    for br in atlas.branches:
        for s in br.special_points:
            located = (
                (s.kind is Kind.FOLD and s.located)
                or (s.kind is GaitKind.STABILITY and s.located and not s.detail.reason)
                or (s.kind is Kind.BP and s.du <= 1e-6)
            )
            if located:
                assert np.array_equal(br.points[s.index], s.z), (br.labels[0], s)
                assert np.abs(qg.residual(s.z, atlas.params)).max() <= 1e-9
                n += 1
    assert n >= 40  # 48 on the default atlas
    for c in atlas.stability:  # the atlas's record of each change, at the point of its family
        assert _stored(c.z, atlas.families[c.label], 0.0), c


def test_no_fold_tip_is_cut(atlas):
    # HE stopped at 6.119 with its fold at 6.1371 before: every fold's apex speed is a family's extreme there
    folds = [(br, s) for br in atlas.branches for s in br.of_kind(Kind.FOLD)]
    assert folds and all(s.located for _, s in folds)
    for br, s in folds:
        k = s.index
        around = br.points[max(0, k - 1) : k + 2, DX]
        assert abs(around - s.z[DX]).min() == 0.0  # the tip is stored ...
        assert s.z[DX] in (around.max(), around.min()), (br.labels[k], s.z[DX], around)  # ... and is the turn
    he = atlas.families["HE"]
    assert he[:, DX].max() == pytest.approx(6.1371, abs=1e-3)


def test_the_gallop_is_stored_as_one_family_through_its_label_change(atlas):
    # one branch from F (on FG) to G (on HE): its GG part ends where its GE part starts, on the same point
    gg, ge = atlas.families["GG"], atlas.families["GE"]
    assert np.array_equal(gg[-1], ge[0])
    np.testing.assert_allclose(gg[0], atlas.junction("F").z, atol=1e-12)
    assert any(np.abs(ge[-1] - w).max() <= 1e-12 for w in images(atlas.junction("G").z))


def test_multipliers_of_stored_special_points_are_their_own(atlas):
    # the multipliers computed for the points inserted are those of the gaits there
    for lab in ("HE", "FG", "PF"):
        pts, mus = atlas.families[lab], atlas.multipliers[lab]
        for k in (0, int(np.argmax(pts[:, DX])), len(pts) - 1):
            got = np.sort_complex(np.round(mus[k], 8))
            want = np.sort_complex(np.round(qg.floquet(pts[k], atlas.params), 8))
            np.testing.assert_allclose(got, want, atol=1e-6)


def test_an_unbalanced_body_is_seeded_from_the_same_gaits_whatever_its_reference_stores(atlas):
    # the seeds are points at fixed fractions of the reference's families: the points stored at its special
    # points and junctions must not shift them (they did: the body maps of unbalanced bodies changed)
    from dataclasses import replace

    from quadgait.atlas.builder import AtlasBuilder, default_options
    from quadgait.gaits.primaries import _stepped

    plain = AtlasBuilder(atlas.params, replace(default_options(), p_min=0.0)).build(stability=False)
    for lab in ("PF", "BG", "BE"):
        assert len(atlas.families[lab]) > len(plain.families[lab])  # the atlas stores more ...
        assert np.array_equal(_stepped(atlas, lab), plain.families[lab])  # ... than its continuation stepped to
