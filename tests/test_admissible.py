"""Admissibility of the families: stance forces, leg lengths, swing-foot clearance, the one-touchdown replay."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.analysis.admissible import N_VALUES, Admissibility, family_admissibility, measure, reproduces
from quadgait.atlas.storage import load_atlas, save_atlas


def test_hopping_in_place_keeps_its_feet_clear_and_pushes():
    z = qg.hopping_in_place(1.2)
    f_min, f_max, l_min, l_max, clearance = measure(z)
    assert f_min == pytest.approx(0.0, abs=1e-9) and f_max > 1.0  # pushes, and never pulls
    assert l_max == pytest.approx(1.0, abs=1e-9) and 0.5 < l_min < 1.0
    assert clearance == pytest.approx(0.0, abs=1e-9)  # the lowest swing-foot point is at touchdown
    assert reproduces(z)


def test_a_replay_that_lands_elsewhere_is_not_a_reproduction(atlas):
    z = atlas.point("BG", 6.0)
    assert reproduces(z)
    w = z.copy()
    w[13] += 1e-3  # the replay takes only the apex state: it lands LH where the gait does, not here
    assert not reproduces(w)


def test_every_family_has_its_row_and_the_book_s_facts_hold(atlas):
    rows = {a.label: a for a in atlas.admissibility}
    assert set(rows) == set(atlas.families)
    for lab, a in rows.items():
        assert a.points == len(atlas.families[lab]) and a.replayed >= min(8, a.points)
        assert a.pulling == 0 and a.force_min == 0.0, lab  # no leg of the default atlas pulls on the ground
        assert 0.5 < a.length_min < a.length_max <= 1.0 + 1e-9
        if lab != "P2":
            assert a.reproduced == a.replayed, lab  # the one-touchdown replay reproduces every gait sampled
    # the second pronking family lands its feet from below the ground: the replay reproduces almost none
    assert rows["P2"].reproduced <= rows["P2"].replayed // 4
    # only the pronking families keep their swinging feet above the ground (when slow); all others swing them
    # through it
    for lab in ("PF", "P2"):
        assert rows[lab].clear > 0 and rows[lab].clearance_max == pytest.approx(0.0, abs=1e-9)
    assert all(a.clear == 0 and a.clearance_max < 0 for lab, a in rows.items() if lab[0] != "P")
    again = family_admissibility("GE", atlas.families["GE"])
    assert np.array_equal(again.values(), rows["GE"].values())


def test_the_table_is_in_the_summary_and_the_file(atlas, tmp_path):
    assert "clearance" in atlas.summary() and "replay" in atlas.summary()
    back = load_atlas(save_atlas(atlas, tmp_path / "a.npz"))
    assert [a.label for a in back.admissibility] == [a.label for a in atlas.admissibility]
    assert all(
        np.array_equal(a.values(), b.values()) for a, b in zip(back.admissibility, atlas.admissibility, strict=True)
    )
    assert Admissibility.from_values("PF", np.arange(N_VALUES)).points == 0
