"""The assignment checkers accept right answers computed independently and explain wrong ones."""

import numpy as np
import pytest

import quadgait as qg
import quadgait.assignments as qa


def test_hopping_checkers():
    # the closed form worked out here: free fall from 1.3 to 1, then half an oscillation of the 4k spring
    # about y = 1 - 1/40 and back, more than half because the spring starts stretched by 1/40
    h, k4 = 0.3, 40.0
    w, v = np.sqrt(k4), np.sqrt(2 * h)
    phase = np.arctan2(v / w, 1 / k4)
    t_stance = 2 * (np.pi - phase) / w
    T = 2 * np.sqrt(2 * h) + t_stance
    assert qa.check_hopping_period(T).startswith("correct")
    assert qa.check_stance_time(t_stance).startswith("correct")
    with pytest.raises(AssertionError, match="too small"):
        qa.check_hopping_period(2 * np.sqrt(2 * h))  # forgot the stance
    with pytest.raises(AssertionError, match="too small"):
        qa.check_stance_time(np.pi / w)  # half an oscillation: forgot gravity
    with pytest.raises(AssertionError, match="number"):
        qa.check_hopping_period("fast")


def test_energy_checker():
    z = qg.find_pronking(2.0)
    E = 0.5 * z[0] ** 2 + z[1]  # at the apex dy = dphi = 0 on pronking, no spring compressed
    assert qa.check_pronking_energy(E).startswith("correct")
    with pytest.raises(AssertionError, match="too large"):
        qa.check_pronking_energy(E + 0.5)


def _classify_by_hand(z, tol=1e-6):
    T = z[21]
    td = np.mod(z[[13, 15, 17, 19]], T)

    def together(a, b):
        d = abs(a - b) % T
        return min(d, T - d) <= tol

    hind, front = together(td[0], td[2]), together(td[1], td[3])
    if hind and front:
        if together(td[0], td[1]):
            return "PF"
        base = "B"
    else:
        base = "F" if hind else "H" if front else "G"
    return base + ("G" if z[4] > 0 else "E")


def test_classifier_checker():
    assert qa.check_classifier(_classify_by_hand).startswith("correct")

    def naive(z):  # ignores the wrap of event times modulo T
        td = z[[13, 15, 17, 19]]
        hind = abs(td[0] - td[2]) < 1e-6
        front = abs(td[1] - td[3]) < 1e-6
        base = ("P" if abs(td[0] - td[1]) < 1e-6 else "B") if hind and front else "F" if hind else "H" if front else "G"
        return "PF" if base == "P" else base + ("G" if z[4] > 0 else "E")

    with pytest.raises(AssertionError, match="expected 'PF'"):
        qa.check_classifier(naive)

    def swapped(z):  # F and H the wrong way round
        lab = _classify_by_hand(z)
        return {"F": "H", "H": "F"}.get(lab[0], lab[0]) + lab[1:]

    with pytest.raises(AssertionError, match="expected 'F"):
        qa.check_classifier(swapped)


def test_atlas_checkers(atlas):
    # the fold: a parabola through the three slowest HG gaits has its vertex at the fold speed
    hg = atlas.families["HG"]
    i = int(np.argmin(hg[:, 0]))
    s = np.cumsum(np.r_[0, np.linalg.norm(np.diff(hg[i - 1 : i + 2], axis=0), axis=1)])
    a, b, c = np.polyfit(s, hg[i - 1 : i + 2, 0], 2)
    fold = c - b * b / (4 * a)
    assert qa.check_fold_speed(fold, atlas=atlas).startswith("correct")
    with pytest.raises(AssertionError):
        qa.check_fold_speed(4.4, atlas=atlas)
    # the duty factor: stance time over the stride, from the event times
    bg = atlas.families["BG"]
    z = bg[np.argmin(abs(bg[:, 0] - 6.0))]
    duty = ((z[14] - z[13]) % z[21]) / z[21]
    assert qa.check_duty_factor(duty, atlas=atlas).startswith("correct")
    with pytest.raises(AssertionError):
        qa.check_duty_factor(1 - duty, atlas=atlas)
    a = next(j.z[0] for j in atlas.junctions if j.name == "A")
    assert qa.check_junction_a(a).startswith("correct")  # the atlas's A, found from hopping in place
    assert qa.check_balanced_kr(0.55 / 0.45).startswith("correct")
    with pytest.raises(AssertionError, match="torques"):
        qa.check_balanced_kr(1.0)


def test_clearance_checker():
    # the lowest swinging foot, from the stride's states and the model's geometry (MODEL.md), by hand
    z = qg.find_pronking(8.0)
    tr = qg.simulate(z, samples=4000)
    lowest = np.inf
    for s, on in zip(tr.state, tr.contacts, strict=True):
        for leg, d in enumerate((-0.5, 0.5, -0.5, 0.5)):
            if not on[leg]:
                lowest = min(lowest, s[1] + d * np.sin(s[2]) - np.cos(s[2] + s[3 + leg]))
    assert lowest < 0  # fast pronking swings its feet through the ground
    assert qa.check_clearance(lowest).startswith("correct")
    with pytest.raises(AssertionError, match="too large"):
        qa.check_clearance(0.0)


def test_secant_checker():
    # the paper's fixed secant step, written out here: predict along the secant, correct orthogonally
    from quadgait.problems import GaitProblem
    from quadgait.solve import correct

    prob = GaitProblem(symmetry="both")
    u_prev = prob.reduce(qg.find_pronking(1.0))
    t = prob.forward_tangent(u_prev)
    u = correct(prob.evaluate, u_prev + 0.1 * t, t).u
    n = 2
    while u[0] < 10.0:
        sec = (u - u_prev) / np.linalg.norm(u - u_prev)
        u_prev, u = u, correct(prob.evaluate, u + 0.1 * sec, sec).u
        n += 1
    assert qa.check_secant_points(n).startswith("correct")
    with pytest.raises(AssertionError, match="too few"):
        qa.check_secant_points(n // 2)
    with pytest.raises(AssertionError, match="integer"):
        qa.check_secant_points(float(n))
