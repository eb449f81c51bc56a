"""The period-two problem: two strides, each in the one-stride layout, joined apex to apex."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.stride.period_two import (
    REDUNDANT,
    doubled,
    period_two_residual,
    period_two_residual_and_jacobian,
)


@pytest.fixture(scope="module")
def slow_pronk():
    return qg.find_pronking(0.3)


@pytest.fixture(scope="module")
def bounding(atlas):
    z = atlas.point("BG", 5.0)
    assert np.abs(qg.residual(z)).max() < 1e-9
    return z


def _central(f, z, h=1e-6):
    cols = []
    for j in range(len(z)):
        e = np.zeros(len(z))
        e[j] = h
        cols.append((f(z + e) - f(z - e)) / (2 * h))
    return np.array(cols).T


def test_the_top_level_name_is_the_module_function():
    assert qg.period_two_residual is period_two_residual


@pytest.mark.parametrize("gait", ["slow_pronk", "bounding"])
def test_a_period_one_gait_counted_twice_solves_it(gait, request):
    z = request.getfixturevalue(gait)
    R = qg.period_two_residual(np.concatenate([z, z]))
    assert R.shape == (44,)
    assert np.abs(R).max() < 1e-9
    R2, J2 = period_two_residual_and_jacobian(doubled(z))
    np.testing.assert_allclose(R2, R, rtol=0, atol=1e-13)  # the same equations (the two kernels round apart)
    assert J2.shape == (44, 44)


@pytest.mark.parametrize("gait", ["slow_pronk", "bounding"])
@pytest.mark.parametrize("entry", [1, 4, 21, 22 + 1, 22 + 7, 22 + 21])
def test_a_perturbed_one_does_not(gait, entry, request):
    z = doubled(request.getfixturevalue(gait))
    z[entry] += 1e-4
    assert np.abs(period_two_residual(z)).max() > 1e-7


def test_two_different_period_one_strides_do_not_join(slow_pronk):
    # each stride meets its own event and apex conditions, but stride 1 ends where it began, not where stride 2 starts
    other = qg.find_pronking(0.4, z0=slow_pronk)
    R = period_two_residual(np.concatenate([slow_pronk, other]))
    assert np.abs(R[13:22]).max() < 1e-9 and np.abs(R[35:44]).max() < 1e-9
    np.testing.assert_allclose(R[:13], slow_pronk[:13] - other[:13], atol=1e-9)
    np.testing.assert_allclose(R[22:35], other[:13] - slow_pronk[:13], atol=1e-9)
    assert abs(R[0]) > 0.09  # the apex speeds differ by 0.1


def test_each_half_is_the_one_stride_residual_when_the_strides_agree(bounding):
    R = period_two_residual(doubled(bounding))
    one = qg.residual(bounding)
    np.testing.assert_array_equal(R[:22], one)
    np.testing.assert_array_equal(R[22:], one)


@pytest.mark.parametrize("gait", ["slow_pronk", "bounding"])
def test_the_jacobian_is_exact(gait, request):
    z = doubled(request.getfixturevalue(gait))
    z += 1e-3 * np.random.default_rng(3).standard_normal(44)  # the two strides apart: no symmetry helps
    R, J = period_two_residual_and_jacobian(z)
    np.testing.assert_allclose(R, period_two_residual(z), rtol=0, atol=1e-12)
    fd = _central(period_two_residual, z)
    assert np.abs(J - fd).max() <= 1e-6 * np.abs(J).max()


def test_its_rank_is_43_on_a_doubled_gait_and_the_redundant_row_is_y(bounding):
    _, J = period_two_residual_and_jacobian(doubled(bounding))
    s = np.linalg.svd(J, compute_uv=False)
    assert s[-1] < 1e-9 * s[0] < s[-2]
    s = np.linalg.svd(np.delete(J, REDUNDANT, axis=0), compute_uv=False)
    assert s[-1] > 1e-6 * s[0]  # 43 rows of full rank: the tangent is their null vector


@pytest.mark.parametrize(
    "bad, words",
    [
        (np.zeros(22), "shape (44,)"),
        (np.zeros(45), "shape (44,)"),
        ("forty-four", "44 real numbers"),
        (np.full(44, 1j), "complex"),
        (np.r_[np.ones(43), np.nan], "NaN or inf at entries 43"),
        (np.r_[np.ones(21), 0.0, np.ones(22)], "stride 1"),
        (np.r_[np.ones(43), -1.0], "stride 2"),
    ],
)
def test_bad_input_is_refused_in_one_line(bad, words):
    for f in (period_two_residual, period_two_residual_and_jacobian):
        with pytest.raises(ValueError) as err:
            f(bad)
        assert words in str(err.value) and "\n" not in str(err.value)
