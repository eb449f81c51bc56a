"""The stride, the residual and its Jacobian."""

import math

import numpy as np
import pytest

import quadgait as qg
from helpers import bounding_like, mirror

# ----------------------------------------------------------------- hopping in place


def test_hopping_period_closed_form():
    # independent route: integrate the vertical oscillator's phase directly
    k_total, h = 40.0, 0.2
    w = math.sqrt(k_total)
    v = math.sqrt(2 * h)
    # stance: y - ye = A cos(w t + p) from y = l0 (going down at v) back to y = l0
    A = math.hypot(1 / k_total, v / w)
    p0 = math.acos((1 / k_total) / A)
    t_st = (2 * math.pi - 2 * p0) / w
    t_fall, t_stance, T = qg.hopping_period(1.2)
    assert t_fall == pytest.approx(math.sqrt(0.4), rel=1e-14)
    assert t_stance == pytest.approx(t_st, rel=1e-12)
    assert T == pytest.approx(2 * t_fall + t_st, rel=1e-12)


@pytest.mark.parametrize("height", [1.05, 1.2, 1.6])
def test_residual_vanishes_at_hopping(height):
    z = qg.hopping_in_place(height)
    assert np.abs(qg.residual(z)).max() < 1e-9
    assert np.abs(qg.residual(z, backend="scipy")).max() < 1e-9


def test_residual_is_not_zero_off_the_hop(hop):
    z = hop.copy()
    z[21] *= 1.01
    assert np.abs(qg.residual(z)).max() > 1e-4


def test_corrector_finds_hopping(hop):
    from scipy.optimize import least_squares

    z0 = hop.copy()
    z0[13:21] += 0.01  # start off the solution, keep dx = 0 and the apex height
    z0[21] -= 0.02

    def fun(u):
        return np.concatenate([qg.residual(u), [u[0], u[1] - 1.2]])

    def jac(u):
        return np.vstack([qg.jacobian(u), np.eye(22)[[0, 1]]])

    sol = least_squares(fun, z0, jac=jac, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.abs(qg.residual(sol.x)).max() < 1e-10
    np.testing.assert_allclose(sol.x, hop, atol=1e-8)


def test_hopping_requires_balanced_torques():
    with pytest.raises(ValueError, match="balanced"):
        qg.hopping_in_place(params=qg.Params(lb=0.4))
    with pytest.raises(ValueError, match="apex_height"):
        qg.hopping_in_place(0.9)


def test_first_pronking_gait(pronking):
    z = pronking[1.0]
    assert z[0] == pytest.approx(1.0, abs=1e-10)
    assert np.abs(qg.residual(z)).max() < 1e-10
    assert qg.classify(z) == "PF"
    # pronking: all legs alike, the torso does not pitch
    assert abs(z[3]) < 1e-9 and abs(z[4]) < 1e-9
    np.testing.assert_allclose(z[13:21:2], z[13], atol=1e-9)


# ----------------------------------------------------------------- energy


def _segments(tr):
    """Index ranges of the samples between consecutive events (same contacts, no reset)."""
    cut = np.flatnonzero(np.diff(tr.t) == 0.0) + 1
    edges = np.concatenate([[0], cut, [len(tr.t)]])
    return [(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True) if b - a > 1]


def _stance_consistent(z, params):
    """Give every leg that is on the ground at t = 0 the rate at which its foot is at rest."""
    from quadgait.model.dynamics import touchdown
    from quadgait.model.layout import ZIDX

    T = z[21]
    s = np.zeros(14)
    s[ZIDX] = z[:13]
    for leg in range(4):
        if np.mod(z[13 + 2 * leg], T) > np.mod(z[14 + 2 * leg], T):
            touchdown(s, leg, params.to_array())
    out = z.copy()
    out[:13] = s[ZIDX]
    return out


def test_energy_conserved_within_each_contact_phase(params, pronking):
    """Any state whose stance feet are at rest, not only solutions: each phase conserves E."""
    rng = np.random.default_rng(3)
    for i in range(10):
        z = pronking[list(pronking)[i % len(pronking)]].copy()
        z[0] += rng.uniform(-0.5, 0.5)
        z[4] = rng.uniform(-1, 1)
        z[5:13] += 0.05 * rng.standard_normal(8)
        z[13:21] += 0.05 * rng.standard_normal(8)
        z[[13, 14]] = z[21] - 0.03, 0.05  # a short left-hind stance wrapping across t = 0
        z = _stance_consistent(z, params)
        tr = qg.simulate(z, samples=200)
        assert tr.contacts[0].any()
        for a, b in _segments(tr):
            assert np.ptp(tr.energy[a:b]) < 1e-10


def test_energy_conserved_over_solution_strides(hop, pronking):
    for z in [hop, *pronking.values()]:
        tr = qg.simulate(z, samples=300)
        assert np.ptp(tr.energy) < 1e-10


def test_energy_function_matches_definition(params):
    s = np.zeros(14)
    s[[1, 7, 8, 9]] = [0.9, 1.0, -0.5, 0.2]
    e_air = qg.energy(s, params)
    assert e_air == pytest.approx(0.5 * (1.0 + 0.25) + 0.5 * 2 * 0.04 + 0.9, rel=1e-14)
    e_one = qg.energy(s, params, contacts=[1, 0, 0, 0])
    assert e_one == pytest.approx(e_air + 0.5 * 10 * 0.1**2, rel=1e-12)  # vertical leg compressed by 0.1
    assert qg.energy(s, [1, 0, 0, 0], params) == e_one  # the order of version 0.1 still works
    assert qg.energy(s, qg.Params(J=4.0)) == pytest.approx(e_air + 0.5 * 2 * 0.04, rel=1e-14)
    with pytest.raises(ValueError, match="14 entries"):
        qg.energy(np.zeros(13))
    with pytest.raises(ValueError, match="4 flags"):
        qg.energy(s, params, contacts=[1, 0])


# ----------------------------------------------------------------- symmetry and backends


def test_mirror_symmetry_permutes_the_residual(pronking):
    rng = np.random.default_rng(5)
    z = bounding_like(pronking[3.0], rng)
    z[[13, 14]] += 0.03  # break left/right too
    r, rm = qg.residual(z), qg.residual(mirror(z))
    perm = np.arange(22)
    for a, b in ((0, 2), (1, 3)):
        perm[[5 + 2 * a, 6 + 2 * a, 5 + 2 * b, 6 + 2 * b]] = [5 + 2 * b, 6 + 2 * b, 5 + 2 * a, 6 + 2 * a]
        perm[[13 + 2 * a, 14 + 2 * a, 13 + 2 * b, 14 + 2 * b]] = [
            13 + 2 * b,
            14 + 2 * b,
            13 + 2 * a,
            14 + 2 * a,
        ]
    np.testing.assert_allclose(rm, r[perm], atol=1e-13)
    assert np.abs(r - r[perm]).max() > 1e-6  # the test state really is asymmetric


def _near_solutions(pronking):
    rng = np.random.default_rng(11)
    out = [qg.hopping_in_place(1.2) + 1e-2 * rng.standard_normal(22)]
    for z in pronking.values():
        out.append(z + 1e-3 * rng.standard_normal(22))
        out.append(bounding_like(z, rng))
    return out


def test_backends_agree_across_the_speed_range(pronking):
    """Compiled fixed-step DOP853 and SciPy's adaptive DOP853 (rtol = atol = 1e-12) agree to 1e-10."""
    for z in _near_solutions(pronking):
        assert np.abs(qg.residual(z) - qg.residual(z, backend="scipy")).max() < 1e-10, z[0]


@pytest.mark.slow
def test_step_rule_is_converged_across_the_speed_range(pronking):
    """Ten times smaller steps change the residual by less than 1e-11, from hopping to apex speed 10.5."""
    from quadgait.stride import orbit as stride

    P = qg.Params().to_array()
    fine = stride.STEP_RULE.copy()
    fine[0] /= 10
    for z in _near_solutions(pronking):
        coarse = stride._stride(z, P, False, stride.STEP_RULE)[0]
        ref = stride._stride(z, P, False, fine)[0]
        assert np.abs(coarse - ref).max() < 1e-11, z[0]


def test_event_times_wrap(pronking):
    z = pronking[3.0].copy()
    r = qg.residual(z)
    w = z.copy()
    w[13:21] += np.array([1, -1, 2, 0, -3, 1, 1, 1]) * z[21]
    np.testing.assert_allclose(qg.residual(w), r, atol=1e-12)


# ----------------------------------------------------------------- Jacobian


def _central(z, h=1e-6):
    J = np.empty((22, 22))
    for i in range(22):
        e = np.zeros(22)
        e[i] = h
        J[:, i] = (qg.residual(z + e) - qg.residual(z - e)) / (2 * h)
    return J


def _one_sided(z, h=1e-7):
    r0 = qg.residual(z)
    J = np.empty((22, 22))
    for i in range(22):
        e = np.zeros(22)
        e[i] = h
        J[:, i] = (qg.residual(z + e) - r0) / h
    return J


def _all_events_apart():
    """A bounding-like state at apex speed 2 whose eight event times all differ."""
    rng = np.random.default_rng(2)
    z = bounding_like(qg.find_pronking(2.0), rng)
    z[[13, 14]] += 0.02
    z[[17, 18]] -= 0.015
    z[[15, 16]] += 0.01
    return z


def test_jacobian_matches_central_differences_away_from_coincident_events():
    z = _all_events_apart()
    R, J = qg.residual_and_jacobian(z)
    np.testing.assert_allclose(R, qg.residual(z), atol=1e-15)
    Jn = _central(z)
    assert np.abs(J - Jn).max() < 1e-6 * max(1.0, np.abs(J).max())


def test_jacobian_time_columns_with_wrapped_events():
    z = _all_events_apart()
    z[13:21] += np.array([1, 0, -1, 0, 2, 1, 0, -2]) * z[21]
    J = qg.jacobian(z)
    Jn = _central(z)
    assert np.abs(J - Jn).max() < 1e-6 * max(1.0, np.abs(J).max())


@pytest.mark.parametrize("which", ["hop", "pronking"])
def test_jacobian_at_coincident_events_one_sided(which, hop, pronking):
    """Pronking has four simultaneous touchdowns: the residual is C1 there, one-sided differences agree."""
    z = hop if which == "hop" else pronking[3.0]
    J = qg.jacobian(z)
    Jn = _one_sided(z)
    assert np.abs(J - Jn).max() < 1e-5 * max(1.0, np.abs(J).max())
    Jm = _one_sided(z, h=-1e-7)  # differences from the other side
    assert np.abs(J - Jm).max() < 1e-5 * max(1.0, np.abs(J).max())


@pytest.mark.parametrize("gap", [0.0, 3e-16, 0.5 * qg.stride.DT_EULER, 2 * qg.stride.DT_EULER])
def test_paired_events_a_rounding_apart_give_the_same_stride(gap, pronking):
    """Paired legs' events a few 1e-16 apart (an Euler step) or exactly equal (no step) or just beyond DT_EULER
    (a DOP853 step): the residual and Jacobian agree with those of the exactly paired gait to rounding."""
    z = pronking[3.0].copy()
    z[13:21:2] = z[13]  # all touchdowns at one time, all lift-offs at another
    z[14:21:2] = z[14]
    R0, J0 = qg.residual_and_jacobian(z)
    zg = z.copy()
    zg[[15, 19]] += gap  # the front touchdowns a little later
    zg[[16, 18]] += 2 * gap  # and two lift-offs
    R, J = qg.residual_and_jacobian(zg)
    assert np.abs(R - R0).max() < 1e-13 + 1e3 * gap
    assert np.abs(J - J0).max() < 1e-11 * np.abs(J0).max() + 1e5 * gap
    # the discrete map stays continuous where the Euler step hands over to DOP853
    za, zb = z.copy(), z.copy()
    za[[15, 19]] += 0.999 * qg.stride.DT_EULER
    zb[[15, 19]] += 1.001 * qg.stride.DT_EULER
    assert np.abs(qg.residual(za) - qg.residual(zb)).max() < 1e-13


def test_jacobian_has_rank_21_on_a_solution(pronking):
    s = np.linalg.svd(qg.jacobian(pronking[3.0]), compute_uv=False)
    assert s[-1] < 1e-8 * s[0]
    assert s[-2] > 1e-6 * s[0]


# ----------------------------------------------------------------- simulate


def test_simulate_contents(pronking):
    z = pronking[3.0]
    tr = qg.simulate(z, samples=250)
    n = len(tr.t)
    assert n >= 250
    assert tr.state.shape == (n, 14) and tr.contacts.shape == (n, 4) and tr.grf.shape == (n, 4, 2)
    assert np.all(np.diff(tr.t) >= 0) and tr.t[0] == 0 and tr.t[-1] == pytest.approx(z[21])
    np.testing.assert_allclose(tr.state[0, 1:], tr.state[-1, 1:], atol=1e-9)  # periodic (not x)
    # stance feet are on the ground, legs shorter than rest, forces push up
    on = tr.contacts
    assert np.abs(tr.foot[..., 1][on]).max() < 1e-9
    assert np.all(tr.leg_lengths[on] <= 1 + 1e-9)
    assert np.all(tr.grf[..., 1][on] >= -1e-9)
    assert np.all(tr.grf[~on] == 0)
    # event states are the states at the event times, feet at ground height there
    np.testing.assert_allclose(tr.event_times, np.mod(z[13:21], z[21]))


# ----------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "z, match",
    [
        (np.zeros(21), "shape"),
        (np.zeros((22, 1)), "shape"),
        (np.r_[np.zeros(21), np.nan], "finite"),
        (np.r_[np.inf, np.zeros(20), 1.0], "finite.*dx"),
        (np.r_[np.zeros(21), 0.0], "T"),
        (np.r_[np.zeros(21), -1.0], "T"),
        ("abc", "real numbers"),
    ],
)
def test_bad_z(z, match):
    for f in (qg.residual, qg.jacobian, qg.simulate, qg.classify):
        with pytest.raises(ValueError, match=match):
            f(z)


def test_bad_backend_params_samples(hop):
    with pytest.raises(ValueError, match="backend"):
        qg.residual(hop, backend="matlab")
    with pytest.raises(ValueError, match="params"):
        qg.residual(hop, params={"k": 10})
    with pytest.raises(ValueError, match="samples"):
        qg.simulate(hop, samples=0)


# ----------------------------------------------------------------- classify


def test_classify_patterns():
    z = qg.hopping_in_place(1.2)
    assert qg.classify(z) == qg.classify(z, check=False) == "PF"  # a gait: checked by its residual
    with pytest.raises(ValueError, match="not a gait: max.R. = "):
        qg.classify(bounding_like(z, np.random.default_rng(0)))  # a footfall pattern, but no gait
    assert qg.classify(qg.find_pronking(1.0, params=qg.Params(k=12.0)), params=qg.Params(k=12.0)) == "PF"
    b = z.copy()
    b[[15, 19]] += 0.1
    b[4] = 0.2
    assert qg.classify(b, check=False) == "BG"
    b[4] = -0.2
    assert qg.classify(b, check=False) == "BE"
    f = b.copy()
    f[19] += 0.05
    assert qg.classify(f, check=False) == "FE"
    h = b.copy()
    h[17] += 0.05
    assert qg.classify(h, check=False) == "HE"
    f[4] = 0.2
    assert qg.classify(f, check=False) == "FG"
    h[4] = 0.2
    assert qg.classify(h, check=False) == "HG"
    g = f.copy()
    g[17] += 0.03
    g[4] = 0.1
    assert qg.classify(g, check=False) == "GG"
    g[4] = -0.1
    assert qg.classify(g, check=False) == "GE"
    near = z.copy()
    near[15] += 0.5 * qg.gaits.TD_TOL  # below the tolerance: still together
    assert qg.classify(near, check=False) == "PF"
    # touchdowns equal modulo T count as simultaneous
    w = z.copy()
    w[17] += z[21]
    assert qg.classify(w, check=False) == "PF"
    with pytest.raises(ValueError, match="tol"):
        qg.classify(z, tol=0, check=False)


# ----------------------------------------------------------------- one plan, one flight


def test_the_interval_plan_changes_one_leg_at_each_event(pronking):
    from quadgait.model.layout import stance_at_start
    from quadgait.stride.orbit import intervals

    for z in (_all_events_apart(), pronking[3.0], mirror(_all_events_apart())):
        bounds, contacts, events, tau, nwrap = intervals(z)
        assert bounds[0] == 0.0 and bounds[9] == z[21] and np.all(np.diff(bounds) >= 0)
        assert sorted(events) == list(range(8))
        np.testing.assert_array_equal(contacts[0], stance_at_start(tau))
        np.testing.assert_allclose(tau + nwrap * z[21], z[13:21], rtol=0, atol=1e-12)
        for q, e in enumerate(events):
            assert bounds[q + 1] == tau[e]
            changed = np.flatnonzero(contacts[q + 1] != contacts[q])
            assert list(changed) == [e // 2] and contacts[q + 1, e // 2] == (1 if e % 2 == 0 else 0)
        # the trajectory follows the same plan: its contacts between events are the plan's
        tr = qg.simulate(z, samples=50)
        np.testing.assert_array_equal(tr.event_times, tau)
        for q in range(9):
            inside = (tr.t > bounds[q]) & (tr.t < bounds[q + 1])
            assert (tr.contacts[inside] == contacts[q].astype(bool)).all()


def test_flight_kernels_are_the_general_step_with_every_leg_in_the_air():
    """The flight kernels integrate the legs alone and take the leg's derivatives from the generated code
    (``swing_acc_d``); the general step integrates all 14 states with the 14 x 14 variational equations. Both
    are the same DOP853 steps of the same equations, so they agree to rounding."""
    from quadgait.model.params import packed
    from quadgait.stride import _flight, _steps

    P = packed(qg.Params())
    rng = np.random.default_rng(5)
    air = np.zeros(4, dtype=np.int64)
    for _ in range(5):
        s = np.zeros(14)
        s[1], s[2] = 1.3, 0.2 * rng.standard_normal()
        s[3:7] = 0.4 * rng.standard_normal(4)
        s[7:14] = rng.standard_normal(7) * [3.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0]
        dt, n = 0.3, 12
        S0 = rng.standard_normal((14, 22))
        a, S = s.copy(), S0.copy()
        _flight.flight_var(a, S, dt, n, P, np.empty((_steps._NS, 8)), *_flight_work())
        b = s.copy()
        Phi = np.eye(14)
        K, KP = np.empty((_steps._NS, 14)), np.empty((_steps._NS, 14, 14))
        for _ in range(n):
            _steps._step_var(b, Phi, dt / n, air, P, K, KP, np.empty(14), np.empty((14, 14)), np.empty((7, 14)))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13)
        np.testing.assert_allclose(S, Phi @ S0, rtol=0, atol=1e-12 * np.abs(Phi @ S0).max())
        c = s.copy()
        _flight.flight(c, dt, n, P, np.empty((_steps._NS, 8)))
        np.testing.assert_array_equal(c, a)  # the residual's flight and the Jacobian's are the same steps


def _flight_work():
    from quadgait.stride import _steps

    return np.empty((_steps._NS, 4, 2, 3)), np.empty((4, 2, 3)), np.empty((2, 3))
