"""Floquet multipliers: the exact return-map Jacobian against differences of the map, and the trivial multiplier."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.stability import SECTION, floquet, is_stable, nontrivial, return_map, return_map_jacobian


@pytest.fixture(scope="module")
def gaits():
    atlas = qg.cached_atlas()
    return {lab: atlas.point(lab) for lab in ("PF", "BG", "HE", "GG")}


@pytest.mark.parametrize("label", ["PF", "BG", "HE", "GG"])
def test_jacobian_matches_central_differences_of_the_map(gaits, label):
    z = gaits[label]
    M = return_map_jacobian(z)
    s0 = z[list(SECTION)]
    np.testing.assert_allclose(return_map(s0, z), s0, atol=1e-9)  # a gait is a fixed point
    h = 1e-6
    Mn = np.empty_like(M)
    for j in range(len(s0)):
        e = np.zeros(len(s0))
        e[j] = h
        Mn[:, j] = (return_map(s0 + e, z) - return_map(s0 - e, z)) / (2 * h)
    assert np.abs(M - Mn).max() < 1e-5 * max(1.0, np.abs(M).max())


def test_trivial_multiplier_on_every_family():
    atlas = qg.cached_atlas()
    for lab, pts in atlas.families.items():
        for z in pts[:: max(1, len(pts) // 5)]:
            m = floquet(z)
            assert np.min(np.abs(m - 1)) < 1e-6, lab
            assert len(nontrivial(m)) == 11


def test_stability_flag():
    assert is_stable(np.array([1.0, 0.5, -0.3 + 0.2j]))
    assert not is_stable(np.array([1.0, 0.5, 1.2]))
    assert not is_stable(np.array([1.0, 0.5, -1.0]))


def test_stability_changes_along_the_atlas():
    from quadgait.stability import stability_changes

    atlas = qg.cached_atlas()
    pf = stability_changes(atlas.families["PF"], atlas.multipliers["PF"])
    lost = [c for c in pf if 0.3 < c["dx"] < 1.0]
    assert len(lost) == 1 and lost[0]["kind"] == "complex"  # slow pronking loses stability through a complex pair
    assert atlas.stable("PF")[1] and not atlas.stable("PF")[-1]
    # a multiplier passes through +1 where a family branches off (junctions B, C, F, G)
    junctions = {j.name: j.z[0] for j in atlas.junctions if j.name}
    plus_one = [
        c["dx"]
        for lab in atlas.families
        for c in stability_changes(atlas.families[lab], atlas.multipliers[lab])
        if c["kind"] == "+1"
    ]
    for name in "BCFG":
        assert min(abs(np.array(plus_one) - junctions[name])) < 0.03, name
