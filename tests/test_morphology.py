"""Other bodies: continuation in a body parameter, junction paths, atlases of unbalanced bodies."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.morphology import (
    JunctionProblem,
    balanced_kr,
    continue_junction,
    continue_parameter,
    is_balanced,
    sweep_bodies,
)


@pytest.fixture(scope="module")
def atlas():
    return qg.cached_atlas()


def test_balance():
    assert is_balanced(qg.Params())
    assert is_balanced(qg.Params(lb=0.4, kr=balanced_kr(0.4)))
    assert not is_balanced(qg.Params(kr=0.75))
    with pytest.raises(ValueError, match="0 < lb < 1"):
        balanced_kr(1.2)


def test_continue_parameter_carries_a_gait_to_another_body(atlas):
    z0 = atlas.point("BG", 6.0)
    target = qg.Params(J=3.0)
    z, br = continue_parameter(z0, atlas.params, "J", 3.0)
    assert z is not None
    assert z[0] == pytest.approx(z0[0], abs=1e-9)  # the apex speed is held
    assert np.abs(qg.residual(z, target)).max() < 1e-9
    assert np.abs(qg.residual(z, atlas.params)).max() > 1e-6  # it is a gait of the new body, not the old one
    assert br.coords[-1, -1] == 3.0
    assert qg.classify(z) == "BG"


def test_continue_parameter_reports_a_fold(atlas):
    # at dx = 6.38 the bounding gait exists only down to kr of about 0.87: the curve turns back
    z0 = atlas.families["BG"][len(atlas.families["BG"]) // 2]
    z, br = continue_parameter(z0, atlas.params, "kr", 0.5)
    assert z is None
    assert 0.5 < br.coords[:, -1].min() < 0.95
    with pytest.raises(ValueError, match="allowed parameters"):
        continue_parameter(z0, atlas.params, "L", 2.0)
    with pytest.raises(ValueError, match="outside the allowed range"):
        continue_parameter(z0, atlas.params, "lb", 1.5)


def test_junction_path_against_J(atlas):
    jb = next(j for j in atlas.junctions if j.name == "B")
    path = continue_junction(jb.z, atlas.params, "J", (1.5, 3.0), test="hind")
    assert path["reached"] == (1.5, 3.0)
    assert path["residual"].max() < 1e-9
    # every stored point is a zero of the hind-pair test function at its own body
    prob = JunctionProblem(atlas.params, "J", "both", "hind")
    for z, v in zip(path["z"][::10], path["value"][::10], strict=True):
        J = qg.jacobian(z, qg.Params(J=v))
        block = prob.C.T @ J @ prob.C
        s = np.linalg.svd(block, compute_uv=False)
        assert s[-1] < 1e-6 * s[0]
    # the junction moves with J (about 4.41 at J = 1.5 and 4.60 at J = 3)
    dx = np.interp([1.5, 3.0], path["value"], path["dx"])
    assert dx[1] - dx[0] > 0.1
    with pytest.raises(ValueError, match="must contain"):
        continue_junction(jb.z, atlas.params, "J", (2.5, 3.0))


def test_unbalanced_body_atlas():
    p = qg.Params(kr=0.75)
    a = qg.build_atlas(p)
    assert a.params == p
    assert len(a.hopping) == 0  # an unbalanced body pitches: no hopping in place
    assert "PF" not in a.families  # no pronking: hind and front legs no longer land together
    assert {"BG", "FG", "HG", "GG"} <= set(a.families)
    for lab, pts in a.families.items():
        for z in pts[:: max(1, len(pts) // 8)]:
            assert np.abs(qg.residual(z, p)).max() < 1e-9, lab
            assert qg.classify(z) == lab
            assert z[0] >= -1e-9
    assert not [j for j in a.junctions if j.name == "A"]  # the pitchfork on pronking has unfolded


def test_sweep_bodies():
    bodies = sweep_bodies((0.4, 0.5), (0.5, 1.0))
    assert [(b.lb, b.kr) for b in bodies] == [(0.4, 1.0), (0.5, 1.0), (0.5, 0.5)]


def test_junction_path_is_cached_and_validated(tmp_path, monkeypatch):
    from quadgait.morphology import junction_path, junction_test

    monkeypatch.setenv("QUADGAIT_CACHE", str(tmp_path))
    assert junction_test("BG", "HG") == ("both", "hind")
    assert junction_test("BE", "FE") == ("both", "front")
    assert junction_test("FG", "GG") == ("hind", "hind")
    assert junction_test("PF", "BG") == ("both", "hind")
    first = junction_path("B", "J", (1.9, 2.2))
    assert np.all(np.diff(first["dx"]) > 0)  # B moves up with J
    files = sorted(tmp_path.glob("junction_B_*.npz"))
    assert len(files) == 1
    again = junction_path("B", "J", (1.9, 2.2))
    np.testing.assert_array_equal(again["z"], first["z"])
    files[0].write_bytes(b"not a zip file")  # a corrupt cache file is recomputed, not trusted
    third = junction_path("B", "J", (1.9, 2.2))
    np.testing.assert_allclose(third["dx"], first["dx"], atol=1e-9)
    # junction A does not move with J (pronking does not pitch). It is a multiple point, where the
    # junction equations are singular, so its path is only good to about 1e-5 in speed.
    a = junction_path("A", "J", (1.9, 2.2))
    assert np.ptp(a["dx"]) < 1e-4 and a["residual"].max() < 1e-9
    with pytest.raises(ValueError, match="no junction 'Q'"):
        junction_path("Q", "J", (1.9, 2.2))
