"""The assignment checkers accept the right answers and explain wrong ones."""

import numpy as np
import pytest

import quadgait as qg
import quadgait.assignments as qa


def test_hopping_checkers():
    t_fall, t_stance, T = qg.hopping_period(1.3)
    assert qa.check_hopping_period(T).startswith("correct")
    assert qa.check_stance_time(t_stance).startswith("correct")
    with pytest.raises(AssertionError, match="too small"):
        qa.check_hopping_period(2 * t_fall)  # forgot the stance
    with pytest.raises(AssertionError, match="number"):
        qa.check_hopping_period("fast")


def test_energy_checker():
    z = qg.find_pronking(2.0)
    E = 0.5 * z[0] ** 2 + z[1]
    assert qa.check_pronking_energy(E).startswith("correct")
    with pytest.raises(AssertionError, match="too large"):
        qa.check_pronking_energy(E + 0.5)


def test_classifier_checker():
    assert qa.check_classifier(qg.classify).startswith("correct")

    def naive(z):  # ignores the wrap of event times modulo T
        td = z[[13, 15, 17, 19]]
        hind = abs(td[0] - td[2]) < 1e-6
        front = abs(td[1] - td[3]) < 1e-6
        base = ("P" if abs(td[0] - td[1]) < 1e-6 else "B") if hind and front else "F" if hind else "H" if front else "G"
        return "PF" if base == "P" else base + ("G" if z[4] > 0 else "E")

    with pytest.raises(AssertionError, match="expected 'PF'"):
        qa.check_classifier(naive)


def test_atlas_checkers():
    atlas = qg.cached_atlas()
    hg = atlas.families["HG"]
    assert qa.check_fold_speed(hg[:, 0].min(), atlas=atlas).startswith("correct")
    with pytest.raises(AssertionError):
        qa.check_fold_speed(4.4, atlas=atlas)
    bg = atlas.families["BG"]
    z = bg[np.argmin(abs(bg[:, 0] - 6.0))]
    assert qa.check_duty_factor(qg.footfall(z)["duty"][0], atlas=atlas).startswith("correct")
    a = next(j.z[0] for j in atlas.junctions if j.name == "A")
    assert qa.check_junction_a(a).startswith("correct")  # the atlas's A, found by another route
    assert qa.check_balanced_kr(0.55 / 0.45).startswith("correct")
    with pytest.raises(AssertionError, match="torques"):
        qa.check_balanced_kr(1.0)


def test_clearance_and_secant_checkers():
    assert qa.check_clearance(qg.clearance(qg.find_pronking(8.0))).startswith("correct")
    with pytest.raises(AssertionError, match="too large"):
        qa.check_clearance(0.0)
    n = qa.reference_secant_points()
    assert qa.check_secant_points(n).startswith("correct")
    with pytest.raises(AssertionError, match="too few"):
        qa.check_secant_points(n // 2)
