"""Branches continued through touchdowns that cross the apex (quadgait.gaits.branching.across_apex, gait_continuation).

The stride starts at the apex, and each leg's rate there is an unknown: the
swing rate for a leg in the air, the rate the foot-fixed stance sets for a
leg on the ground. Where a touchdown moves across the apex that unknown
jumps, so the continuation refuses such a step (GaitProblem.same_chart) and
crosses on purpose. On the body with soft hind legs (kr = 0.75) bounding
used to end at dx 0.807 this way; it now goes on, into BE. (That body's
special-point table is checked in test_morphology, with its atlas.)
"""

from dataclasses import replace

import numpy as np
import pytest

import quadgait as qg
import quadgait.gaits.branching as branching
from quadgait.analysis.special import diagnose, explain
from quadgait.atlas.builder import default_options
from quadgait.gaits.branching import AT_APEX, GaitEnd
from quadgait.gaits.primaries import from_balanced_body
from quadgait.gaits.problems import GaitKind, GaitProblem
from quadgait.model.dynamics import touchdown
from quadgait.model.layout import (
    DX,
    PERIOD,
    RATE,
    TOUCHDOWN,
    ZIDX,
    apex_offsets,
    apex_state,
    event_times,
    stance_at_start,
)
from quadgait.model.params import packed


@pytest.fixture(scope="module")
def bounding(atlas):
    """The soft hind body's bounding branch, carried over from the paper's body as the builder does it."""
    opts = replace(default_options(), p_min=0.0)
    return from_balanced_body(qg.Params(kr=0.75), opts, atlas)[0]


def _legs(names: str) -> list:
    return [("LH", "LF", "RH", "RF").index(n[3:]) for n in names.split()]


def test_same_chart_refuses_a_step_across_the_apex(atlas):
    prob = GaitProblem(atlas.params, "none")
    z = atlas.families["GG"][3].copy()
    T = z[PERIOD]
    before, after = z.copy(), z.copy()
    before[TOUCHDOWN[0]], after[TOUCHDOWN[0]] = 1e-4 * T, -1e-4 * T
    assert not prob.same_chart(prob.reduce(before), prob.reduce(after))
    assert prob.same_chart(prob.reduce(before), prob.reduce(before + 1e-6))
    # far from the apex, the nearest apex changing (d from +T/2 to -T/2) is no crossing
    far1, far2 = z.copy(), z.copy()
    far1[TOUCHDOWN[0]], far2[TOUCHDOWN[0]] = 0.4999 * T, 0.5001 * T
    assert prob.same_chart(prob.reduce(far1), prob.reduce(far2))


def test_bounding_of_the_soft_hind_body_goes_on_through_the_apex(bounding):
    # it ended (step below step_min) where the hind touchdowns reach the apex, before the crossing was made: the
    # touchdowns on the apex are the hind pair's, at the last points up to the first crossing's mark only, closing in
    first = bounding
    secs = first.of_kind(GaitKind.SECTION)
    assert secs and secs[0].detail.events == "td_LH td_RH"
    k = secs[0].index
    np.testing.assert_array_equal(first.points[k], secs[0].z)
    d = np.array([apex_offsets(z)[0] / z[PERIOD] for z in first.points[: k + 2]])  # LH, LF, RH, RF; of the stride
    on = np.abs(d) < AT_APEX
    run = np.flatnonzero(on.any(axis=1))
    assert run.tolist() == list(range(run[0], k + 1)) and (on[run] == [True, False, True, False]).all()
    assert (np.diff(np.abs(d[run, 0])) < 0).all() and d[k, 0] * d[k + 1, 0] < 0  # then the next point is past it
    assert first.end_reason == "parameter bound" and first.points[:, DX].max() > 6.0
    assert {"BG", "BE"} <= set(first.labels)


def test_every_crossing_is_continuous_in_the_gait_and_jumps_only_in_the_legs_rates(bounding):
    crossings = [(bounding, s) for s in bounding.of_kind(GaitKind.SECTION)]
    assert len(crossings) == 2  # into stance at dx 0.807, back into flight at 0.904
    p = qg.Params(kr=0.75)
    P = packed(p)
    for br, s in crossings:
        a, b = br.points[s.index], br.points[s.index + 1]
        assert max(np.abs(qg.residual(a, p)).max(), np.abs(qg.residual(b, p)).max()) <= 1e-9
        legs = _legs(s.detail.events)
        da, db = apex_offsets(a)[0], apex_offsets(b)[0]
        T = a[PERIOD]
        assert all(da[leg] * db[leg] < 0 and abs(db[leg]) < 2e-3 * T for leg in legs)  # just across the apex
        others = np.ones(22, bool)
        others[RATE[legs]] = False
        assert np.abs(b - a)[others].max() < default_options().step_max  # at most one continuation step apart
        on_ground = stance_at_start(event_times(b))
        assert all(bool(on_ground[leg]) == (s.detail.into == "stance") for leg in legs)
        for leg in legs:
            if on_ground[leg]:  # the rate at t = 0 is the one the touchdown sets
                st = apex_state(b)
                touchdown(st, leg, P)
                assert abs(st[ZIDX[RATE[leg]]] - b[RATE[leg]]) < 1e-9
            assert abs(b[RATE[leg]] - a[RATE[leg]]) > 1e-3  # the unknown does jump


def test_a_branch_out_of_crossings_ends_on_its_budget(bounding, monkeypatch):
    monkeypatch.setattr(branching, "MAX_CROSSINGS", 0)
    first = bounding
    sec = first.of_kind(GaitKind.SECTION)[0]
    k = sec.index - 3  # three points before bounding's first crossing
    prob = GaitProblem(qg.Params(kr=0.75), "both")
    br = branching.gait_continuation(prob, first.coords[k], first.tangents[k], default_options())
    assert br.end_reason == "crossing budget (0 crossings of the apex)" and not br.of_kind(GaitKind.SECTION)
    assert br.end.reason is GaitEnd.CROSSING_BUDGET
    assert abs(br.points[-1, DX] - sec.z[DX]) < 1e-3
    end = next(s for s in explain([br], []) if s.kind == "end")
    assert end.category == "budget" and "td_LH meets the apex" in end.note


@pytest.mark.parametrize(
    ("td", "lo", "words"),
    [
        ([0.1, 0.3, 0.5, 0.7], [0.2, 0.3004, 0.65, 0.85], "the stance of LF shrinks to nothing"),
        ([0.1, 0.3, 0.5, 0.7], [0.2, 0.2996, 0.65, 0.85], "the flight of LF shrinks to nothing"),
    ],
)
def test_diagnose_says_a_stance_or_a_flight_shrinks(td, lo, words):
    z = np.zeros(22)
    z[21] = 1.0
    z[[13, 15, 17, 19]], z[[14, 16, 18, 20]] = td, lo
    assert words in diagnose(z)
