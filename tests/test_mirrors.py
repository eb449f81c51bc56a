"""Fine labels (footfall order) on hand-built patterns, and the mirror images an atlas stores."""

import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

import quadgait as qg
from quadgait.atlas.storage import load_atlas, save_atlas
from quadgait.gaits.families import MIRRORS, fine_label, footfall_sequence, gallop_kind, mirror_key
from quadgait.gaits.symmetry import swap


def pattern(td, dphi=0.01, T=1.0):
    """A hand-built ``Z``: touchdowns of LH, LF, RH, RF (stance 0.2 each), apex pitch rate ``dphi``."""
    z = np.zeros(22)
    z[21], z[4] = T, dphi
    z[[13, 15, 17, 19]] = td
    z[[14, 16, 18, 20]] = np.array(td) + 0.2
    return z


@pytest.mark.parametrize(
    ("td", "fine", "sequence"),
    [
        ([0.1, 0.1, 0.1, 0.1], "PF", "LH+LF+RH+RF"),
        ([0.1, 0.3, 0.1, 0.3], "BG", "LH+RH LF+RF"),
        ([0.1, 0.3, 0.1, 0.4], "FG.L", "LH+RH LF RF"),
        ([0.1, 0.4, 0.1, 0.3], "FG.R", "LH+RH RF LF"),
        ([0.1, 0.3, 0.2, 0.3], "HG.L", "LH RH LF+RF"),
        ([0.2, 0.3, 0.1, 0.3], "HG.R", "RH LH LF+RF"),
        ([0.1, 0.3, 0.2, 0.4], "GG.TL", "LH RH LF RF"),  # transverse: both pairs start on the left
        ([0.1, 0.4, 0.2, 0.3], "GG.XL", "LH RH RF LF"),  # rotary: hind starts left, front right
        ([0.2, 0.3, 0.1, 0.4], "GG.XR", "RH LH LF RF"),
        ([0.2, 0.4, 0.1, 0.3], "GG.TR", "RH LH RF LF"),
        ([0.1, 0.1, 0.5, 0.5], "GP.L", "LH+LF RH+RF"),  # pace
        ([0.1, 0.5, 0.5, 0.1], "GT.L", "LH+RF LF+RH"),  # trot
        ([0.9, 0.3, 0.1, 0.4], "GG.TL", "LH RH LF RF"),  # cyclic: LH at 0.9 leads RH, 0.2 later across the wrap
        ([0.1, 0.3, 0.6, 0.4], "GG.A", "LH LF RF RH"),  # the hind pair half a stride apart: no leading leg
    ],
)
def test_fine_labels_of_hand_built_patterns(td, fine, sequence):
    assert fine_label(pattern(td)) == fine
    assert footfall_sequence(pattern(td)) == sequence


def test_the_suspension_letter_and_the_coarse_label_stay():
    assert fine_label(pattern([0.1, 0.3, 0.2, 0.4], dphi=-0.01)) == "GE.TL"
    assert qg.classify(pattern([0.1, 0.3, 0.2, 0.4]), check=False) == "GG"


@pytest.mark.parametrize(
    ("td", "T", "kind", "in_turn"),
    [
        ([0.1, 0.5, 0.2, 0.6], 1.0, "transverse", "transverse"),  # LH RH LF RF
        ([0.2, 0.5, 0.1, 0.6], 1.0, "rotary", "rotary"),  # RH LH LF RF
        ([0.95, 0.5, 1.05, 0.6], 1.0, "transverse", "transverse"),  # the hind pair across t = 0
        # the hind and the front pair interleave (LH LF RH RF): the leads say transverse, the pairs do not land in turn
        ([0.1, 0.3, 0.5, 0.7], 1.0, "transverse", "neither"),
        # LH LF RF RH: the front pair lands between LH and RH 0.4 later; read from RH (RH LH LF RF) the hind feet
        # are one after the other, 1.1 of the stride apart, which the cyclic reading called rotary
        ([1.7, 0.3, 0.6, 0.45], 1.5, "transverse", "neither"),
        ([0.1, 0.1, 0.5, 0.5], 1.0, "neither", "neither"),  # pace
        ([0.1, 0.5, 0.5, 0.1], 1.0, "neither", "neither"),  # trot: the cyclic reading (RH LH RF LF) said transverse
        ([0.1, 0.3, 0.6, 0.4], 1.0, "neither", "neither"),  # the hind pair half a stride apart: no first leg
    ],
)
def test_the_kind_of_a_gallop_and_its_edge_cases(td, T, kind, in_turn):
    assert gallop_kind(td, T) == kind and gallop_kind(td, T, in_turn=True) == in_turn
    sys.path.insert(0, str(Path(__file__).parents[1] / "course"))
    try:
        import references  # the course's reference answers use the package's test (issue 25)
    finally:
        sys.path.pop(0)
    assert references._kind(td, T) == in_turn


def test_fine_labels_are_the_kind_of_every_gallop_of_the_atlas(atlas):
    n = 0
    for key in atlas.keys():
        for z in atlas.gaits(key):
            fine = fine_label(z)
            if fine[:2] in ("GG", "GE"):
                n += 1
                want = {"T": "transverse", "X": "rotary"}.get(fine[3], "neither")
                assert gallop_kind(z[[13, 15, 17, 19]], z[21]) == want, (key, fine)
    assert n >= 100


@pytest.mark.parametrize(
    ("td", "pair", "fine"),
    [
        ([0.1, 0.3, 0.1, 0.4], "F", "FG.R"),
        ([0.1, 0.3, 0.2, 0.3], "H", "HG.R"),
        ([0.1, 0.3, 0.2, 0.4], "H", "GG.XR"),  # swapping the hind legs makes a transverse gallop rotary
        ([0.1, 0.3, 0.2, 0.4], "F", "GG.XL"),
        ([0.1, 0.3, 0.2, 0.4], "LR", "GG.TR"),  # the left/right mirror keeps it transverse, led from the right
        ([0.1, 0.1, 0.5, 0.5], "H", "GT.R"),  # the pace's image under S_H is a trot
    ],
)
def test_mirror_images_of_hand_built_patterns(td, pair, fine):
    assert fine_label(swap(pattern(td), pair)) == fine


def test_mirror_keys():
    assert mirror_key("GG", "H") == "GG~H" and mirror_key("FE", "F") == "FE~F"
    for bad, pair in (("PF", "H"), ("BG", "LR"), ("FG", "H"), ("HE", "F")):
        with pytest.raises(ValueError, match="has no image"):
            mirror_key(bad, pair)
    with pytest.raises(ValueError, match="unknown gait label"):
        mirror_key("XX", "H")


def test_the_atlas_stores_every_mirror_image(atlas):
    expected = {mirror_key(k, p) for k in atlas.families for p in MIRRORS[k[0]]}
    assert set(atlas.mirrors) == expected
    assert {"FG~F", "HE~H", "GG~H", "GG~F", "GG~LR", "GP~H"} <= expected
    for key, pts in atlas.mirrors.items():
        fam, pair = key.split("~")
        assert np.array_equal(pts, np.array([swap(z, pair) for z in atlas.families[fam]]))
        for z in pts[:: max(1, len(pts) // 4)]:
            assert np.abs(qg.residual(z)).max() <= 1e-9, key


def _main(labels):
    return Counter(labels).most_common(1)[0][0]


def test_a_family_and_its_mirrors_differ_in_footfall_order(atlas):
    for fam in atlas.families:
        own = _main(atlas.fine_labels(fam))
        images = [_main(atlas.fine_labels(mirror_key(fam, p))) for p in MIRRORS[fam[0]]]
        assert len({own, *images}) == 1 + len(images), (fam, own, images)  # all different
    # the paper's gallops are transverse; swapping one pair gives the rotary gallop with the same coarse label
    assert _main(atlas.fine_labels("GG"))[:4] == "GG.T" and _main(atlas.fine_labels("GG~H"))[:4] == "GG.X"
    assert _main(atlas.fine_labels("GP"))[:3] == "GP." and _main(atlas.fine_labels("GP~H"))[:3] == "GT."


def test_mirrors_survive_the_file_and_old_files_get_them(atlas, tmp_path):
    path = save_atlas(atlas, tmp_path / "a.npz")
    back = load_atlas(path)
    assert back.mirrors.keys() == atlas.mirrors.keys()
    assert all(np.array_equal(back.mirrors[k], atlas.mirrors[k]) for k in atlas.mirrors)
    with np.load(path) as f:
        data = dict(f)
    # a file from before mirrors were stored (format 3): they are computed on load
    old = {k: v for k, v in data.items() if "~" not in k}
    old["format"] = np.array(3)
    np.savez(tmp_path / "old.npz", **old)
    assert load_atlas(tmp_path / "old.npz").mirrors.keys() == atlas.mirrors.keys()
    # a stored mirror that is not the image of its family is refused
    bad = dict(data)
    bad["GG~H"] = bad["GG~H"].copy()
    bad["GG~H"][0, 13] += 1e-6
    np.savez(tmp_path / "bad.npz", **bad)
    with pytest.raises(ValueError, match="GG~H is not the image of GG"):
        load_atlas(tmp_path / "bad.npz")
