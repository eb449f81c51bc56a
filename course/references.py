"""Reference values of the course's hidden tests, computed when the course is built.

A hidden test in ``course/assignments/`` writes ``REF["name"]`` where it
needs a reference; ``course/build.py`` calls the function ``name`` below
once, and writes the value into the autograder's test as a literal. Grading
then needs no call to the package for an answer, and the student's
environment holds none of these numbers.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp

import quadgait as qg
from quadgait.engine.corrector import correct
from quadgait.gaits.problems import GaitProblem
from quadgait.gaits.seeds import hopping_period
from quadgait.model.params import balanced_kr


@functools.cache
def _atlas():
    return qg.cached_atlas()


# a01: the model ------------------------------------------------------------------------------------------


def standing_cases():
    return [[k, 1.0 - 1.0 / (4 * k)] for k in (10.0, 7.5, 13.0, 40.0)]  # four legs of stiffness k carry M g = 1


LEG_CASES = [(10.0, 1.5), (10.0, 1.0), (12.5, 0.8), (7.0, 2.25), (20.0, 0.4)]


def leg_cases():
    out = []
    for k, kr in LEG_CASES:
        s = qg.Params(k=k, kr=kr, lb=1 / (1 + kr)).leg_stiffness()  # lb = 1/(1+kr) balances kr
        out.append([k, kr, [float(s[0]), float(s[1])]])
    return out


JOINT_CASES = [(0.0, 1.0, 0.0, 0.5), (1.2, 0.9, 0.3, 0.5), (-0.5, 1.1, -0.2, 0.4), (2.0, 0.8, 1.0, 0.65)]


def joint_cases():
    out = []
    for x, y, phi, lb in JOINT_CASES:
        state = np.zeros(14)
        state[:3] = x, y, phi
        j = qg.kinematics.joints(state, qg.Params(lb=lb, kr=balanced_kr(lb)))  # (4, 2): LH, LF, RH, RF
        out.append([x, y, phi, lb, [float(v) for v in j[0]], [float(v) for v in j[1]]])
    return out


# a02: the derivation (a spring-loaded inverted pendulum, derived here with SymPy) --------------------------

SLIP_CASES = [(0.95, 0.1, -0.2, 0.5, 20.0), (0.9, -0.3, 0.4, -1.0, 10.0), (1.0, 0.0, 0.0, 0.0, 40.0)]


def slip_cases():
    t = sp.symbols("t")
    k = sp.symbols("k", positive=True)
    r, th = sp.Function("r")(t), sp.Function("theta")(t)
    x, y = r * sp.sin(th), r * sp.cos(th)  # foot at the origin, theta from the vertical
    L = (sp.diff(x, t) ** 2 + sp.diff(y, t) ** 2) / 2 - y - k * (1 - r) ** 2 / 2
    eqs = [sp.diff(sp.diff(L, sp.diff(q, t)), t) - sp.diff(L, q) for q in (r, th)]
    sol = sp.solve(eqs, [sp.diff(r, t, 2), sp.diff(th, t, 2)], dict=True)[0]
    R, TH, DR, DTH = sp.symbols("R TH DR DTH")
    subs = {sp.diff(r, t): DR, sp.diff(th, t): DTH, r: R, th: TH}
    f = sp.lambdify((R, TH, DR, DTH, k), [sol[sp.diff(q, t, 2)].subs(subs) for q in (r, th)])
    return [[*case, [float(v) for v in f(*case)]] for case in SLIP_CASES]


# a03: one stride -------------------------------------------------------------------------------------------


HOP_CASES = [(1.3, 10.0), (1.1, 10.0), (1.5, 14.0), (1.2, 7.5), (1.05, 25.0)]


def hop_cases():
    return [[h, k, *(float(v) for v in hopping_period(h, qg.Params(k=k))[1:])] for h, k in HOP_CASES]


def _apex_energy(z):
    return float(qg.energy(np.r_[0.0, z[1], z[3], z[5:13:2], z[0], z[2], z[4], z[6:13:2]]))


def energy_cases():
    """Gaits of several families and speeds (pitching ones among them), with their energy."""
    atlas = _atlas()
    zs = [qg.find_pronking(2.0), qg.find_pronking(5.5), atlas.point("BG", 6.0), atlas.point("HE", 5.0)]
    return [[[float(v) for v in z], _apex_energy(z)] for z in zs]


def drift_2():
    tr = qg.simulate(qg.find_pronking(2.0))
    return float(np.abs(tr.energy - tr.energy[0]).max())


# a04: the Poincare section -----------------------------------------------------------------------------


def T_pronk():
    return float(qg.find_pronking(2.0)[21])


# a05: continuation -------------------------------------------------------------------------------------


def _secant(d, start, stop):
    prob = GaitProblem(symmetry="both")
    u0 = prob.reduce(qg.find_pronking(start))
    t = prob.forward_tangent(u0)
    points = [u0, correct(prob.evaluate, u0 + d * t, t).u]
    while prob.parameter(points[-1]) < stop:
        secant = (points[-1] - points[-2]) / np.linalg.norm(points[-1] - points[-2])
        points.append(correct(prob.evaluate, points[-1] + d * secant, secant).u)
    return points


def n_secant():
    return len(_secant(0.1, 1.0, 8.0))


def n_secant_02():
    return len(_secant(0.2, 1.0, 5.0))


# a06: pronking and bounding ----------------------------------------------------------------------------


def duty_BG():
    z = _atlas().point("BG", 6.0)
    return float(qg.footfall(z)["duty"][0])


def _junction_a(**body):
    from quadgait.gaits.branching import first_pronking_branch_point

    return float(first_pronking_branch_point(qg.Params(**body), start=3.0, p_max=8.0))


def junction_A_k125():
    return _junction_a(k=12.5)


def junction_A_w25():
    return _junction_a(omega2=25.0)


# a07: half-bounding ------------------------------------------------------------------------------------


def _hg():
    """The HG family of a07's body: a stiffer swing spring than the book's."""
    return qg.cached_atlas(qg.Params(omega2=22.0)).families["HG"]


def fold_HG():
    return float(_hg()[:, 0].min())


# a08: galloping ----------------------------------------------------------------------------------------

ORDER_CASES = [
    ([0.44, 0.72, 0.445, 0.62], 1.33),
    ([0.1, 0.5, 0.2, 0.4], 1.0),
    ([0.9, 0.3, 0.05, 0.2], 1.0),
    ([1.7, 0.3, 0.6, 0.45], 1.5),  # LH's touchdown is 1.7 = 0.2 modulo T
    ([0.0, 0.6, 0.3, 0.5], 1.0),
]


def _order(td, T):
    td = np.mod(td, T)
    return [qg.LEGS[i] for i in np.argsort(td, kind="stable")]


def _kind(td, T):
    """The package's test (the one of fine_label), with the pairs landing in turn as the assignment asks."""
    return qg.gaits.gallop_kind(td, T, in_turn=True)


def order_cases():
    return [[td, T, _order(td, T)] for td, T in ORDER_CASES]


#: Touchdown times (LH, LF, RH, RF) and periods of gallops of every kind, with either hind foot first, and
#: hind pairs that wrap round t = 0.
KIND_CASES = [
    ([0.1, 0.5, 0.2, 0.6], 1.0),  # LH RH LF RF: transverse
    ([0.2, 0.6, 0.1, 0.5], 1.0),  # RH LH RF LF: transverse
    ([0.1, 0.6, 0.2, 0.5], 1.0),  # LH RH RF LF: rotary
    ([0.2, 0.5, 0.1, 0.6], 1.0),  # RH LH LF RF: rotary
    ([0.9, 0.3, 0.05, 0.2], 1.0),  # RH RF LF LH: read round, LH RH RF LF: rotary
    ([0.95, 0.5, 1.05, 0.6], 1.0),  # LH at 0.95, RH at 0.05: transverse across t = 0
    ([0.1, 0.3, 0.2, 0.4], 1.0),  # LH RH LF RF: transverse
    ([0.1, 0.3, 0.5, 0.7], 1.0),  # LH LF RH RF: neither
    ([0.1, 0.4, 0.2, 0.3], 1.0),  # LH RH RF LF: rotary
    ([0.44, 0.72, 0.445, 0.62], 1.33),  # LH RH RF LF: rotary
]


#: The speed of the gallop the assignment classifies: inside GG's range, away from junction F (5.91), where GG
#: starts and its hind feet land together (a tie that the assignment's reading and the book's order break apart).
GG_SPEED = 5.8


#: Cases on which the assignment's reading and the book's convention disagree, left out of the graded kinds. LH
#: 0.2, LF 0.3, RF 0.45, RH 0.6 in a stride of 1.5: read round the stride from RH (RH LH LF RF), the assignment's
#: text has the hind feet one after the other and calls it rotary; by the book's convention (chapter 8,
#: gaits.gallop_kind) the hind pair is LH then RH 0.4 later (less than half a stride), and the front pair lands
#: between them: neither. The model solution answers rotary, so the case stays an ordering case only.
UNSETTLED_KINDS = [([1.7, 0.3, 0.6, 0.45], 1.5)]


def kind_cases():
    atlas = _atlas()
    cases = [c for c in (*KIND_CASES, *ORDER_CASES) if c not in UNSETTLED_KINDS]
    for key in ("GG", "GG~H", "GG~LR"):  # a gallop of the atlas and two of its mirror images
        z = atlas.gaits(key)[int(np.argmin(np.abs(atlas.gaits(key)[:, 0] - GG_SPEED)))]
        cases.append(([float(v) for v in z[[13, 15, 17, 19]]], float(z[21])))
    out = [[td, T, _kind(td, T)] for td, T in cases]
    kinds = [k for *_, k in out]
    assert {kinds.count(k) >= 3 for k in ("transverse", "rotary")} == {True} and "neither" in kinds
    return out


def kind_GG():
    z = _atlas().point("GG", GG_SPEED)
    return _kind(z[[13, 15, 17, 19]], z[21])


# a09: the atlas ---------------------------------------------------------------------------------------


def classify_cases():
    out = []
    for td, dphi in (
        ([0.3, 0.3, 0.3, 0.3], 0.0),
        ([0.3, 0.5, 0.3, 0.5], 0.2),
        ([0.3, 0.5, 0.3, 0.5], -0.2),
        ([0.3, 0.5, 0.3, 0.6], 0.2),
        ([0.3, 0.5, 0.3, 0.6], -0.2),
        ([0.3, 0.5, 0.35, 0.5], 0.2),
        ([0.3, 0.5, 0.35, 0.5], -0.2),
        ([0.3, 0.5, 0.33, 0.6], 0.1),
        ([0.3, 0.5, 0.33, 0.6], -0.1),
        ([0.3, 0.5, 1.6, 0.5], 0.3),  # RH is 1.6 = 0.3 modulo T = 1.3: the hind pair lands together
        ([0.0, 0.6, 1.3, 0.6], -0.3),  # 0 and T are the same time
    ):
        z = np.zeros(22)
        z[[13, 15, 17, 19]], z[21], z[4] = td, 1.3, dphi
        out.append([td, 1.3, dphi, qg.classify(z, check=False)])
    return out


# a10: reproducibility (clearance) ---------------------------------------------------------------------


def clearance_8():
    return float(qg.clearance(qg.find_pronking(8.0)))


def clearance_BG6():
    return float(qg.clearance(_atlas().point("BG", 6.0)))


# a11: stability ---------------------------------------------------------------------------------------


#: a11's body: stiffer legs than the book's.
BODY_11 = qg.Params(k=12.0)


def mu_max_2():
    return _pf_max(2.0, BODY_11)


def n_zero_2():
    return int(np.sum(np.abs(qg.floquet(qg.find_pronking(2.0))) < 1e-8))


# a12: morphology ---------------------------------------------------------------------------------------

KR_CASES = [0.3, 0.45, 0.5, 0.6, 0.7]


def kr_cases():
    return [[lb, balanced_kr(lb)] for lb in KR_CASES]


def families_045():
    return sorted(qg.build_atlas(qg.Params(lb=0.45, kr=balanced_kr(0.45)), progress=False).families)


def newton_guess():
    """A pronking gait at apex speed 2, every entry nudged (the start of a04's Newton iteration)."""
    z = qg.find_pronking(2.0)
    return [float(v) for v in z + 1e-3 * np.random.default_rng(1).standard_normal(22)]


DUTY_CASES = [([0.2, 0.5, 0.2, 0.5], [0.4, 0.7, 0.4, 0.7], 1.0), ([0.9, 0.3, 0.8, 0.35], [0.1, 0.6, 0.05, 0.62], 1.2)]


def duty_cases():
    out = []
    for td, lo, T in DUTY_CASES:
        z = np.zeros(22)
        z[[13, 15, 17, 19]], z[[14, 16, 18, 20]], z[21] = td, lo, T
        out.append([td, lo, T, [float(v) for v in qg.footfall(z)["duty"]]])
    return out


def fold_HG_refined():
    """The vertex, in apex speed, of the parabola through the three HG gaits around the slowest (against arclength)."""
    hg = _hg()
    i = int(np.argmin(hg[:, 0]))
    s = np.cumsum(np.r_[0, np.linalg.norm(np.diff(hg[i - 1 : i + 2], axis=0), axis=1)])
    a, b, c = np.polyfit(s, hg[i - 1 : i + 2, 0], 2)
    return float(c - b * b / (4 * a))


def _pf_max(dx, params=None):
    from quadgait.analysis.stability import nontrivial

    return float(np.abs(nontrivial(qg.floquet(qg.find_pronking(dx, params=params), params=params))).max())


def pf_stable_limit():
    """The apex speed where slow pronking of a11's body loses stability (bisection to 1e-6)."""
    lo, hi = 0.3, 1.0
    assert _pf_max(lo, BODY_11) < 1 < _pf_max(hi, BODY_11)
    while hi - lo > 1e-6:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if _pf_max(mid, BODY_11) < 1 else (lo, mid)
    return (lo + hi) / 2


MU_CASES = [[1.0000001, 0.5, -0.3, 0.2], [2.0, 1.0 - 1e-9, 0.9, 0.1], [0.999999, 0.8, 0.8, 0.0]]


def mu_cases():
    return [[m, float(np.abs(np.delete(m, int(np.argmin(np.abs(np.array(m) - 1))))).max())] for m in MU_CASES]
