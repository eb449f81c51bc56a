"""The continuation engine on small problems with known answers (no quadruped involved)."""

import numpy as np
import pytest

from quadgait.branching import crossing_direction
from quadgait.continuation import ContinuationOptions, Problem, continuation
from quadgait.solve import correct


class Circle(Problem):
    """x^2 + y^2 = 1: a closed curve with folds (in x) at (+-1, 0)."""

    def evaluate(self, u):
        return np.array([u[0] ** 2 + u[1] ** 2 - 1.0]), np.array([[2 * u[0], 2 * u[1]]])


class Pitchfork(Problem):
    """The pitchfork normal form mu*x - x^3 = 0, u = (mu, x): trivial branch x = 0, branch point at 0."""

    test_names = ("bordered",)

    def evaluate(self, u):
        mu, x = u
        return np.array([mu * x - x**3]), np.array([[x, mu - 3 * x**2]])

    def test_functions(self, u, J, t):
        return np.array([np.linalg.det(np.vstack([J, t]))])


def test_circle_points_folds_and_step_growth():
    opts = ContinuationOptions(step=0.01, step_max=0.2, max_points=60, speed_min=-2, speed_max=2)
    br = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts)
    assert np.abs(np.hypot(br.points[:, 0], br.points[:, 1]) - 1).max() < 1e-10
    steps = np.linalg.norm(np.diff(br.points, axis=0), axis=1)
    assert steps[0] < 0.02 and steps.max() > 0.19  # grew from step to step_max
    # it goes round: up first (eq. 8c keeps the sense), then through the fold at x = -1
    assert br.points[1, 1] > 0
    folds = br.of_kind("fold")
    assert folds, "the fold at x = -1 was not passed"
    assert min(abs(f.z[0] + 1) for f in folds) < 0.05
    assert br.special_points[-1].kind == "end" and br.special_points[-1].info["reason"] == "max_points"


def test_orientation_follows_direction():
    up = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(max_points=5))
    down = continuation(Circle(), [1.0, 0.0], [0.0, -1.0], ContinuationOptions(max_points=5))
    assert up.points[-1, 1] > 0 > down.points[-1, 1]


def test_speed_bound_lands_on_the_bound():
    opts = ContinuationOptions(step=0.05, max_points=500, speed_min=-0.5, speed_max=2)
    br = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts)
    assert br.special_points[-1].info["reason"] == "speed bound"
    assert br.points[-1, 0] == pytest.approx(-0.5, abs=1e-12)


def test_pitchfork_detection_location_and_switching():
    opts = ContinuationOptions(step=0.05, step_max=0.1, speed_min=-1, speed_max=1, max_points=200)
    trivial = continuation(Pitchfork(), [-1.0, 0.0], [1.0, 0.0], opts)
    (bp,) = trivial.of_kind("bp")
    assert abs(bp.u[0]) <= 1e-6 and abs(bp.u[1]) <= 1e-12
    assert bp.info["du"] <= 1e-6
    _, J = Pitchfork().evaluate(bp.u)
    v = crossing_direction(J, trivial.tangents[bp.index])
    assert abs(v @ trivial.tangents[bp.index]) < 1e-12
    for sign in (1, -1):
        c = correct(Pitchfork().evaluate, bp.u + sign * 0.05 * v, sign * v)
        assert c.converged
        new = continuation(Pitchfork(), c.u, sign * v, opts)
        mu, x = new.points.T
        np.testing.assert_allclose(mu, x**2, atol=1e-10)  # the parabola mu = x^2
        assert np.sign(x[-1]) == sign and x[-1] ** 2 > 0.5


def test_corrector_reports_failure():
    c = correct(Circle().evaluate, np.array([0.0, 0.0]), None, max_iter=3)
    assert not c.converged and c.reason in {"not finite", "diverged", "max_iter"}
    with pytest.raises(ValueError, match="tol"):
        correct(Circle().evaluate, np.array([1.0, 0.0]), None, tol=1e-6)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"step": 0}, "step_min"),
        ({"step": 1.0, "step_max": 0.5}, "step_min <= step <= step_max"),
        ({"grow": 1.0}, "grow"),
        ({"shrink": 1.5}, "shrink"),
        ({"tol": 1e-8}, "never accept more"),
        ({"max_points": 1}, "max_points"),
        ({"speed_min": 3, "speed_max": 1}, "speed_min < speed_max"),
        ({"max_iterations": 2.5}, "max_iterations"),
    ],
)
def test_options_are_checked(kw, match):
    with pytest.raises(ValueError, match=match):
        ContinuationOptions(**kw)


def test_start_must_converge():
    with pytest.raises(RuntimeError, match="starting point"):
        continuation(Circle(), [0.0, 0.0], [0.0, 1.0], ContinuationOptions(max_iterations=2))


def test_a_problem_can_be_continued_twice():
    import quadgait as qg

    # the gait problem remembers the branch it is on (for its stop rules); a new continuation starts afresh
    from quadgait.branching import GaitProblem

    prob = GaitProblem(symmetry="both")
    u0 = prob.reduce(qg.find_pronking(1.0))
    t0 = prob.forward_tangent(u0)
    short = qg.continuation(prob, u0, t0, qg.ContinuationOptions(step_max=0.1, speed_max=2.0))
    again = qg.continuation(prob, u0, t0, qg.ContinuationOptions(step_max=0.1, speed_max=2.0))
    assert again.special_points[-1].info["reason"] == short.special_points[-1].info["reason"] == "speed bound"
    np.testing.assert_array_equal(again.points, short.points)
