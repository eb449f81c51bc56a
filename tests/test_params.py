import dataclasses
import re

import numpy as np
import pytest

import quadgait as qg


def test_defaults_follow_model_md():
    p = qg.Params()
    assert (p.k, p.omega2, p.J, p.lb, p.kr, p.L, p.l0) == (10, 20, 2, 0.5, 1, 1, 1)
    assert p.leg_stiffness() == (10.0, 10.0, 10.0, 10.0)
    assert p.joint_offsets() == (-0.5, 0.5, -0.5, 0.5)


def test_stiffness_ratio_keeps_total():
    p = qg.Params(kr=3.0)
    kh, kf = p.leg_stiffness()[:2]
    assert kh == pytest.approx(15.0) and kf == pytest.approx(5.0)
    assert sum(p.leg_stiffness()) == pytest.approx(4 * p.k)


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        qg.Params().k = 3


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"k": 0}, "k"),
        ({"k": -1}, "k"),
        ({"omega2": 0}, "omega2"),
        ({"J": -2}, "J"),
        ({"lb": 0}, "lb"),
        ({"lb": 1}, "lb"),
        ({"kr": 0}, "kr"),
        ({"L": 0}, "L"),
        ({"l0": -1}, "l0"),
        ({"k": float("nan")}, "k"),
        ({"J": float("inf")}, "J"),
        ({"k": "10"}, "k"),
    ],
)
def test_invalid_values_name_the_field(kw, field):
    with pytest.raises(ValueError, match=rf"Params\.{field}"):
        qg.Params(**kw)


def test_to_array_layout():
    p = qg.Params(lb=0.4, kr=2.0, J=3.0, omega2=15.0)
    a = p.to_array()
    np.testing.assert_allclose(a[:4], p.leg_stiffness())
    np.testing.assert_allclose(a[4:8], [-0.4, 0.6, -0.4, 0.6])
    np.testing.assert_allclose(a[8:], [15.0, 3.0, 1.0])


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"kr": 1e-6}, "Params.kr = 1e-06 is outside its range: from 0.05 to 20"),
        ({"kr": 1e6}, "Params.kr = 1000000.0 is outside its range"),
        ({"J": 1e-6}, "Params.J = 1e-06 is outside its range: from 0.05 to 50"),
        ({"L": 1e3}, "Params.L = 1000.0 is outside its range: from 0.5 to 2"),
        ({"k": 0.5}, "Params.k = 0.5 is outside its range"),
        ({"omega2": 1e4}, "Params.omega2 = 10000.0 is outside its range"),
        ({"lb": 0.99}, "Params.lb = 0.99 is outside its range: from 0.05 to 0.95"),
        ({"l0": 2.0}, "Params.l0 = 2.0 is outside its range: 1, the unit of length"),
    ],
)
def test_every_field_has_a_range_checked_when_made(kw, match):
    from quadgait.model.params import BODY_PARAMETERS, RANGES

    with pytest.raises(ValueError, match=re.escape(match)):
        qg.Params(**kw)
    assert set(RANGES) == {f.name for f in dataclasses.fields(qg.Params)} and RANGES.items() >= BODY_PARAMETERS.items()
    for name, (lo, hi) in RANGES.items():  # both ends are allowed
        qg.Params(**{name: lo})
        qg.Params(**{name: hi})
