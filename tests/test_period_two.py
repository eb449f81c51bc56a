"""The period-two problem: two strides, each in the one-stride layout, joined apex to apex."""

import numpy as np
import pytest

import quadgait as qg
from quadgait.analysis.period_two import (
    period_two_floquet,
    period_two_floquet_many,
    two_stride_difference_jacobian,
    two_stride_map_jacobian,
)
from quadgait.analysis.stability import is_stable, nontrivial
from quadgait.gaits.period_two import (
    PeriodTwoProblem,
    doubling_direction,
    period_two_branch,
    stride_difference,
    switch_at_doubling,
)
from quadgait.model.layout import ZIDX
from quadgait.stride.period_two import (
    REDUNDANT,
    doubled,
    period_two_residual,
    period_two_residual_and_jacobian,
    stride_jacobians,
)

#: Where pronking of the default body loses stability by a multiplier through -1.
DOUBLING_SPEED = 0.6122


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


# --------------------------------------------------------------------------- the branch born at the doubling


@pytest.fixture(scope="module")
def doubling(atlas):
    """Pronking's period doubling, as the atlas located it."""
    change = next(c for c in atlas.stability if c.label == "PF" and c.kind == "-1")
    assert abs(change.dx - DOUBLING_SPEED) < 1e-4
    return change.z


@pytest.fixture(scope="module")
def branch(doubling):
    return period_two_branch(doubling)


def _same_multipliers(a, b, tol):
    return max(max(np.abs(b - x).min() for x in a), max(np.abs(a - x).min() for x in b)) <= tol


def test_the_doubling_is_where_the_antiperiodic_equations_are_singular(doubling, slow_pronk):
    w, ratio = doubling_direction(doubling)
    assert ratio < 1e-9 and abs(np.linalg.norm(w) - 1) < 1e-12
    R, J = period_two_residual_and_jacobian(np.concatenate([doubling + 1e-7 * w, doubling - 1e-7 * w]))
    assert np.abs(R).max() < 1e-12  # [w, -w] solves the period-two equations to first order
    assert doubling_direction(slow_pronk)[1] > 1e-3  # a stable pronk: no multiplier -1
    with pytest.raises(qg.ContinuationError, match="no multiplier -1"):
        switch_at_doubling(slow_pronk)


def test_the_problem_is_the_period_two_equations_restricted(branch):
    prob = PeriodTwoProblem()
    z = branch.points[5]
    u = prob.reduce(z)
    assert len(u) == 28 and prob.parameter(u) == z[0]
    np.testing.assert_allclose(prob.embed(u), z, rtol=0, atol=1e-14)  # the points lie in Fix(G) stride by stride
    F, JF = prob.evaluate(u)
    R, J = period_two_residual_and_jacobian(prob.embed(u))
    np.testing.assert_allclose(F, prob.B2.T @ R, rtol=0, atol=1e-15)
    np.testing.assert_allclose(JF, prob.B2.T @ J @ prob.B2, rtol=0, atol=1e-12)


def test_the_branch_is_followed_and_its_points_solve_the_equations(branch):
    P = branch.points
    assert P.shape[1] == 44 and len(P) >= 10
    assert all(np.abs(period_two_residual(z)).max() < 1e-9 for z in P)
    assert branch.residuals.max() < 1e-9
    assert all(lab == "PF|PF" for lab in branch.labels)  # both strides are pronks


def test_it_starts_at_the_doubling_and_its_two_strides_differ(branch, doubling):
    P = branch.points
    assert np.abs(P[0] - doubled(doubling)).max() < 0.02  # eps = 0.01 away from [z*, z*]
    assert abs(0.5 * (P[0, 0] + P[0, 22]) - DOUBLING_SPEED) < 1e-3  # the mean apex speed
    diffs = np.array([stride_difference(z) for z in P])
    assert diffs.min() > 1e-3  # not the period-one branch counted twice
    assert diffs[1:].min() > diffs[0] and diffs.max() > 1.0  # growing away from the doubling


@pytest.mark.parametrize("index", [3, 20])
def test_the_replay_with_events_found_by_the_motion_comes_back_after_two_strides(branch, index):
    z = branch.points[index]
    one = qg.replay(z[:22], strides=1)  # stride 1 alone ends where stride 2 starts, not where it began
    np.testing.assert_allclose(one.state[-1][ZIDX], z[22:35], rtol=0, atol=1e-9)
    two = qg.replay(z[:22], strides=2)
    np.testing.assert_allclose(two.state[-1][ZIDX], z[:13], rtol=0, atol=1e-9)
    assert abs(two.T - z[21] - z[43]) < 1e-9


def test_the_strides_exchanged_are_the_same_gait(branch):
    z = branch.points[12]
    assert np.abs(period_two_residual(np.concatenate([z[22:], z[:22]]))).max() < 1e-9


def test_the_jacobian_blocks_are_the_strides_own(branch):
    z = branch.points[10]
    J1, J2 = stride_jacobians(branch.data[10])
    np.testing.assert_allclose(J1, qg.jacobian(z[:22]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(J2, qg.jacobian(z[22:]), rtol=0, atol=1e-12)


@pytest.mark.parametrize("index", [2, 10, 25])
def test_its_multipliers_agree_with_differences_of_the_two_stride_map(branch, index):
    z = branch.points[index]
    M = two_stride_map_jacobian(z, J=branch.data[index])
    np.testing.assert_allclose(M, two_stride_map_jacobian(z), rtol=0, atol=1e-10)
    D = two_stride_difference_jacobian(z)
    assert np.abs(M - D).max() <= 1e-6 * np.abs(M).max()
    assert _same_multipliers(period_two_floquet(z), np.linalg.eigvals(D), 1e-5)


def test_a_doubled_gait_has_the_squares_of_its_multipliers(slow_pronk, bounding):
    for z in (slow_pronk, bounding):
        assert _same_multipliers(period_two_floquet(doubled(z)), qg.floquet(z) ** 2, 1e-9)


def test_along_the_branch_one_multiplier_is_one_and_near_the_doubling_it_is_stable(branch):
    M = period_two_floquet_many(branch.points, jacobians=branch.data)
    assert M.shape == (len(branch.points), 12)
    assert np.abs(M - 1).min(axis=1).max() < 1e-6  # the family direction
    # the -1 of pronking squared: one multiplier just below 1 at the start; pronking is unstable there, this is not
    assert abs(nontrivial(M[0])[0] - 1) < 1e-2
    assert all(is_stable(m) for m in M[1:5])
    assert not all(is_stable(m) for m in M)


def test_the_multipliers_need_a_period_two_gait(slow_pronk):
    z = doubled(slow_pronk)
    z[22 + 1] += 1e-4
    with pytest.raises(ValueError, match="is not a gait"):
        period_two_floquet(z)
