"""Event-driven replay: the atlas's gaits come back with events found from the motion."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.analysis.admissible import reproduces
from quadgait.model.layout import ZIDX


def test_one_touchdown_reproduces_every_atlas_point(atlas):
    for lab, pts in atlas.families.items():
        if lab == "P2":
            continue  # its feet touch down from below the ground (next test)
        for z in pts:
            tr = qg.replay(z)
            tau = np.mod(z[13:21], z[21])
            assert np.abs(tr.event_times - tau).max() < 1e-8, (lab, z[0])
            assert abs(tr.T - z[21]) < 1e-8, (lab, z[0])
            assert np.abs(tr.state[-1][ZIDX] - z[:13]).max() < 1e-8, (lab, z[0])


def test_the_second_pronking_family_lands_its_feet_from_below_the_ground(atlas):
    # P2's swinging foot dips below the ground and touches down on its way back up: a solution of the
    # periodic-orbit problem, but no foot that lands from above does so, and the one-touchdown replay does not
    z = atlas.point("P2", 4.0)
    tr = qg.simulate(z, samples=400)
    td = np.mod(z[13], z[21])
    before = tr.foot[(tr.t < td - 1e-9) & (tr.t > td - 0.05), 0, 1]
    assert before.max() < 0 and np.all(np.diff(before) > 0)  # just before touchdown: below the ground, rising
    assert not reproduces(z)


@pytest.mark.parametrize("rate", [-1e-11, 0.0, 1e-11])
def test_legs_at_rest_land_whatever_the_sign_of_their_rounding(rate):
    """Hopping in place: the legs do not swing, and a leg rate of 1e-11 either way must not turn the touchdown
    into a swing-through (the stride would fall through the ground)."""
    z = qg.hopping_in_place(1.2)
    z[[6, 8, 10, 12]] = rate
    tr = qg.replay(z)
    assert abs(tr.T - z[21]) < 1e-8
    assert np.abs(tr.event_times - np.mod(z[13:21], z[21])).max() < 1e-8


def test_two_strides_return_twice(atlas):
    z = atlas.point("HE")
    tr = qg.replay(z, strides=2)
    assert tr.T == pytest.approx(2 * z[21], abs=1e-8)
    np.testing.assert_allclose(tr.state[-1][ZIDX], z[:13], atol=1e-8)


def test_any_crossing_breaks_a_bounding_gait(atlas):
    """A plain event detector lands the front feet mid-swing, long before their touchdown; the stride falls apart."""
    z = atlas.point("BG", dx=6.0)
    early = qg.replay(z, rule="any-crossing", t_end=0.3)
    front_td = np.mod(z[[15, 19]], z[21])
    assert np.all(early.event_times[[2, 6]] < front_td - 0.5)  # the front legs land 0.6 too early
    assert np.isnan(qg.replay(z, t_end=0.3).event_times).all()  # the model's rule: no touchdown yet
    # by t = 0.5 the torso is far from the gait's motion
    wrong = qg.replay(z, rule="any-crossing", t_end=0.5)
    right = qg.simulate(z)
    k = np.searchsorted(right.t, 0.5)
    assert np.abs(wrong.state[-1][1:3] - right.state[k][1:3]).max() > 1e-2


def test_replay_arguments(atlas):
    z = atlas.point("PF")
    with pytest.raises(ValueError, match="rule"):
        qg.replay(z, rule="sometimes")
    with pytest.raises(ValueError, match="strides"):
        qg.replay(z, strides=0)
    with pytest.raises(ValueError, match="shape"):
        qg.replay(z[:5])
