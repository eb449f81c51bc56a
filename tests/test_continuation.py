"""The continuation engine on small problems with known answers (no quadruped involved)."""

import dataclasses
import pickle

import numpy as np
import pytest

from quadgait.engine.core import ContinuationOptions, Kind, Problem, continuation, join_branches, prepend_point
from quadgait.engine.corrector import correct, secant_search
from quadgait.engine.errors import ContinuationError
from quadgait.gaits.branching import crossing_direction


class Circle(Problem):
    """x^2 + y^2 = 1: a closed curve with folds (in x) at (+-1, 0)."""

    def evaluate(self, u):
        return np.array([u[0] ** 2 + u[1] ** 2 - 1.0]), np.array([[2 * u[0], 2 * u[1]]])


class Ellipse(Problem):
    """(x/a)^2 + (y/b)^2 = 1, its axes an array attribute: a problem with a state of its own, which a run must leave."""

    def __init__(self, a=1.0, b=2.0):
        self.axes = np.array([a, b])
        self.names = ["x", "y"]

    def evaluate(self, u):
        a, b = self.axes
        return np.array([(u[0] / a) ** 2 + (u[1] / b) ** 2 - 1.0]), np.array([[2 * u[0] / a**2, 2 * u[1] / b**2]])


def state_of(prob) -> dict:
    """Every attribute of ``prob``, each as its pickle: a later change, in place or not, gives other bytes."""
    return {k: pickle.dumps(v) for k, v in vars(prob).items()}


def changed(before: dict, after: dict) -> list:
    """The attributes added, removed or changed between two :func:`state_of`."""
    return sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))


class Pitchfork(Problem):
    """The pitchfork normal form mu*x - x^3 = 0, u = (mu, x): trivial branch x = 0, branch point at 0."""

    test_names = ("bordered",)

    def evaluate(self, u):
        mu, x = u
        return np.array([mu * x - x**3]), np.array([[x, mu - 3 * x**2]])

    def test_functions(self, u, J, t):
        return np.array([np.linalg.det(np.vstack([J, t]))])


def test_circle_points_folds_and_step_growth():
    opts = ContinuationOptions(step=0.01, step_max=0.2, max_points=60, p_min=-2, p_max=2)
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


def test_stop_at_fold_ends_the_branch_just_past_the_first_fold():
    opts = ContinuationOptions(step=0.05, step_max=0.1, max_points=200, p_min=-2, p_max=2, stop_at_fold=True)
    # from (0, -1) to the right: x grows to the fold at (1, 0), then falls
    br = continuation(Circle(), [0.0, -1.0], [1.0, 0.0], opts)
    assert br.end_reason == "fold"
    assert len(br.of_kind("fold")) == 1 and abs(br.of_kind("fold")[0].z[0] - 1) < 0.01
    assert br.points[-1, 1] > 0 and br.points[-1, 0] < br.points[-2, 0]  # one point past it, x falling
    # without the option the same run goes on round the circle
    opts = ContinuationOptions(step=0.05, step_max=0.1, max_points=200, p_min=-2, p_max=2)
    on = continuation(Circle(), [0.0, -1.0], [1.0, 0.0], opts)
    assert len(on.points) > len(br.points) + 10 and len(on.of_kind("fold")) >= 2


def test_orientation_follows_direction():
    up = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(max_points=5))
    down = continuation(Circle(), [1.0, 0.0], [0.0, -1.0], ContinuationOptions(max_points=5))
    assert up.points[-1, 1] > 0 > down.points[-1, 1]


def test_parameter_bound_lands_on_the_bound():
    opts = ContinuationOptions(step=0.05, max_points=500, p_min=-0.5, p_max=2)
    br = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts)
    assert br.special_points[-1].info["reason"] == br.end_reason == "parameter bound"
    assert br.points[-1, 0] == pytest.approx(-0.5, abs=1e-12)


def test_pitchfork_detection_location_and_switching():
    opts = ContinuationOptions(step=0.05, step_max=0.1, p_min=-1, p_max=1, max_points=200)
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
        ({"p_min": 3, "p_max": 1}, "p_min < p_max"),
        ({"max_iterations": 2.5}, "max_iterations"),
    ],
)
def test_options_are_checked(kw, match):
    with pytest.raises(ValueError, match=match):
        ContinuationOptions(**kw)


def test_start_must_converge():
    with pytest.raises(ContinuationError, match="starting point"):
        continuation(Circle(), [0.0, 0.0], [0.0, 1.0], ContinuationOptions(max_iterations=2))


def test_a_stop_rule_sees_the_run_and_the_problem_stays_stateless():
    seen = []

    def stop(points, labels):
        seen.append(len(points))
        return "far enough" if points[-1][1] > 0.5 else None

    prob = Ellipse()
    before = state_of(prob)
    first = continuation(prob, [1.0, 0.0], [0.0, 1.0], ContinuationOptions(step=0.1), stop=stop)
    again = continuation(prob, [1.0, 0.0], [0.0, 1.0], ContinuationOptions(step=0.1), stop=stop)
    assert first.end_reason == again.end_reason == "far enough"
    np.testing.assert_array_equal(first.points, again.points)
    assert first.points[-1, 1] > 0.5 >= first.points[-2, 1]
    assert seen[0] == 2 and seen[: len(first.points) - 1] == list(range(2, len(first.points) + 1))
    assert changed(before, state_of(prob)) == []  # nothing of the run was kept in the problem


def test_a_run_that_keeps_something_in_the_problem_is_seen():
    # the check above can fail: an attribute added, or one of the problem's own arrays changed in place
    prob = Ellipse()
    before = state_of(prob)
    prob.last = np.zeros(2)
    assert changed(before, state_of(prob)) == ["last"]
    prob = Ellipse()
    before = state_of(prob)
    prob.axes[1] = 0.25
    assert changed(before, state_of(prob)) == ["axes"]


def test_a_gait_problem_can_be_continued_twice():
    import quadgait as qg
    from quadgait.gaits.branching import gait_stop
    from quadgait.gaits.problems import GaitProblem

    # A problem once remembered the branch it was on, for its stop rules, and a second continuation of it ended at
    # once ("closed loop"): the same problem and the same rule must serve any number of runs, whatever the problem
    # was asked in between, and give what a new problem and a new rule give.
    opts = qg.ContinuationOptions(step_max=0.1, p_max=2.0)
    prob = GaitProblem(symmetry="both")
    u0 = prob.reduce(qg.find_pronking(1.0))
    t0 = prob.forward_tangent(u0)
    rule = gait_stop("both")
    short = qg.continuation(prob, u0, t0, opts, stop=rule)
    prob.evaluate(prob.reduce(qg.find_pronking(3.0)))  # asked about another gait in between
    again = qg.continuation(prob, u0, t0, opts, stop=rule)
    fresh = GaitProblem(symmetry="both")
    new = qg.continuation(fresh, u0, fresh.forward_tangent(u0), opts, stop=gait_stop("both"))
    assert again.end_reason == short.end_reason == new.end_reason == "parameter bound"
    np.testing.assert_array_equal(again.points, short.points)
    np.testing.assert_array_equal(new.points, short.points)
    assert short.points[-1, 0] == pytest.approx(2.0, abs=1e-12)


def test_a_gait_problem_keeps_nothing_of_a_run():
    import quadgait as qg
    from quadgait.gaits.branching import gait_stop
    from quadgait.gaits.problems import GaitProblem

    prob = GaitProblem(symmetry="both")
    before = state_of(prob)
    u0 = prob.reduce(qg.find_pronking(1.0))
    qg.continuation(prob, u0, prob.forward_tangent(u0), qg.ContinuationOptions(p_max=1.5), stop=gait_stop("both"))
    assert changed(before, state_of(prob)) == []


def test_special_point_kinds_are_typed():
    br = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(step=0.1, max_points=80, p_min=-2))
    kinds = {s.kind for s in br.special_points}
    assert kinds == {Kind.FOLD, Kind.END} and all(isinstance(k, Kind) for k in kinds)
    assert Kind.FOLD == "fold" and br.of_kind("fold") == br.of_kind(Kind.FOLD)


def test_secant_search_finds_a_root_from_either_side():
    calls = []

    def f(s):
        calls.append(s)
        return np.cos(s) - s, s  # root at 0.7390851332151607 (the Dottie number)

    b = secant_search(f, 0.0, 1.0, 1.0, np.cos(1.0) - 1.0, lambda b, v: b.hi - b.lo < 1e-12 or abs(v) < 1e-15)
    assert b.converged and not b.failed
    assert abs(b.last - 0.7390851332151607) < 1e-12
    assert b.lo <= 0.7390851332151607 <= b.hi and b.hi - b.lo < 1e-12
    # a failed evaluation stops the search and says so
    b = secant_search(lambda s: None, 0.0, 1.0, 1.0, -1.0, lambda b, v: False)
    assert b.failed and not b.converged and b.last is None
    # the midpoint retry: the first try fails, the midpoint is taken
    tries = []
    b = secant_search(
        lambda s: tries.append(s) or (None if len(tries) == 1 else (s - 0.3, s)),
        0.0,
        1.0,
        -0.3,
        0.7,
        lambda b, v: abs(v) < 1e-12,
        retry_midpoint=True,
    )
    assert tries[1] == 0.5 and b.converged and abs(b.last - 0.3) < 1e-12


def test_secant_search_steps_across_a_root_near_an_end_when_given_the_width():
    """A root close to one end: the Illinois search alone needs many evaluations to close the bracket to 1e-6."""

    def run(width):
        calls = []

        def f(s):
            calls.append(s)
            return np.expm1(8 * (s - 0.02)), s  # root at 0.02, the function steep on the far side

        def done(b, v):
            return b.hi - b.lo <= 1e-6

        b = secant_search(f, 0.0, 1.0, np.expm1(-0.16), np.expm1(7.84), done, guard=0.05, width=width)
        assert b.converged and b.lo <= 0.02 <= b.hi and b.hi - b.lo <= 1e-6
        return len(calls)

    plain, across = run(0.0), run(1e-6)
    assert across < plain, (across, plain)
    assert across <= 12


class KeepingCircle(Circle):
    def point_data(self, u):
        return float(u[0])


def test_point_data_is_kept_through_joins_and_prepends():
    opts = ContinuationOptions(step=0.1, max_points=6)
    assert continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts).data is None  # nothing kept by default
    up = continuation(KeepingCircle(), [1.0, 0.0], [0.0, 1.0], opts)
    down = continuation(KeepingCircle(), [1.0, 0.0], [0.0, -1.0], opts)
    assert up.data == list(up.points[:, 0])
    both = join_branches(down, up)
    assert both.data == list(both.points[:, 0]) and len(both.data) == len(both.points)
    longer = prepend_point(up, KeepingCircle(), np.array([np.cos(-0.05), np.sin(-0.05)]))
    assert longer.data == list(longer.points[:, 0]) and len(longer.data) == len(up.data) + 1


def test_join_and_prepend():
    opts = ContinuationOptions(step=0.1, max_points=6)
    up = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts)
    down = continuation(Circle(), [1.0, 0.0], [0.0, -1.0], opts)
    both = join_branches(down, up)
    assert len(both.points) == len(up.points) + len(down.points) - 1
    assert np.all(np.diff(both.points[:, 1]) > 0)  # from y < 0 through (1, 0) to y > 0
    # tangents point along the joined branch
    steps = np.diff(both.points, axis=0)
    assert np.all(np.einsum("ij,ij->i", both.tangents[:-1], steps) > 0)
    assert both.special_points[0].kind == Kind.END and both.special_points[-1].kind == Kind.END
    assert [s.index for s in both.special_points] == [0, len(both.points) - 1]
    # one piece: reversed
    rev = join_branches(up)
    np.testing.assert_array_equal(rev.points, up.points[::-1])
    # a point put before the start
    u = np.array([np.cos(-0.05), np.sin(-0.05)])
    longer = prepend_point(up, Circle(), u)
    np.testing.assert_array_equal(longer.points[0], u)
    assert longer.tangents[0] @ up.tangents[0] > 0.9
    assert [s.index for s in longer.special_points] == [s.index + 1 for s in up.special_points]


def test_a_branch_and_its_special_points_cannot_be_changed_once_returned():
    opts = ContinuationOptions(step=0.01, step_max=0.2, max_points=60, p_min=-2, p_max=2)
    br = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts)
    fold, end = br.of_kind(Kind.FOLD)[0], br.end
    with pytest.raises(dataclasses.FrozenInstanceError):
        fold.index = 0
    assert isinstance(br.special_points, tuple)
    with pytest.raises(dataclasses.FrozenInstanceError):
        end.text = "another reason"
    with pytest.raises(dataclasses.FrozenInstanceError):
        br.special_points = ()
    with pytest.raises(AttributeError):  # a tuple: nothing to append to, sort or assign into
        br.special_points.append(fold)
    with pytest.raises(TypeError):
        br.special_points[0] = end
    # what changes one makes a new one, and leaves the old as it was
    moved = fold.shifted(fold.index + 3)
    assert moved is not fold and moved.index == fold.index + 3 and moved.z is fold.z
    assert end.info == {"reason": "max_points"} and end.info is not end.info  # the read-only view is a copy
    longer = dataclasses.replace(br, special_points=[*br.special_points, moved])
    assert isinstance(longer.special_points, tuple) and longer.special_points[-1] is moved
    assert len(br.special_points) == len(longer.special_points) - 1
    pickle.loads(pickle.dumps(br))  # a frozen branch still travels between processes


class Cliff(Problem):
    """y = x, whose equations stop making sense (NaN) beyond x = 0.5: the corrector fails there."""

    def evaluate(self, u):
        if u[0] > 0.5:
            return np.full(1, np.nan), np.full((1, 2), np.nan)
        return np.array([u[1] - u[0]]), np.array([[-1.0, 1.0]])


def test_end_reasons_are_enum_members_with_typed_details():
    from quadgait.engine.core import EndReason, Stop

    bound = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(step=0.1, p_min=0.5, p_max=2))
    assert bound.end.reason is EndReason.PARAMETER_BOUND and bound.end_reason == "parameter bound"
    cliff = continuation(Cliff(), [0.0, 0.0], [1.0, 1.0], ContinuationOptions(step=0.05, p_max=2))
    assert cliff.end.reason is EndReason.STEP_MIN and cliff.end.corrector == "not finite"
    assert cliff.end_reason == "step below step_min (not finite)" and cliff.points[-1, 0] <= 0.5
    budget = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(step=0.1, max_points=5, p_min=-2))
    assert budget.end.reason is EndReason.MAX_POINTS and budget.end.info == {"reason": "max_points"}
    fold = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(step=0.1, p_min=-2, stop_at_fold=True))
    assert fold.end.reason is EndReason.FOLD

    # a stop rule's own reason and details are kept on the end point; a plain string is STOPPED with that text
    def rule(pts, labels):
        return Stop(Kind.FOLD, "rule", junction=3, label="x") if len(pts) > 3 else None

    opts = ContinuationOptions(step=0.1, p_min=-2)
    kept = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts, stop=rule)
    assert (kept.end.reason, kept.end.text, kept.end.junction, kept.end.label) == (Kind.FOLD, "rule", 3, "x")
    plain = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts, stop=lambda pts, labels: len(pts) > 3 and "enough")
    assert plain.end.reason is EndReason.STOPPED and plain.end_reason == "enough"


def test_the_engine_kinds_are_generic_and_branch_points_have_typed_fields():
    from quadgait.gaits.problems import GaitKind

    assert set(Kind) == {Kind.BP, Kind.FOLD, Kind.END} and not hasattr(Kind, "STABILITY")
    assert GaitKind.SECTION == "section" and GaitKind.STABILITY == "stability"
    br = continuation(Pitchfork(), [-1.0, 0.0], [1.0, 0.0], ContinuationOptions(step=0.1, p_min=-2, p_max=1.0))
    (bp,) = br.of_kind(Kind.BP)
    assert bp.test == "bordered" and bp.du <= 1e-6 and bp.info == {"test": "bordered", "du": bp.du}


class Stuck(Problem):
    """The circle, with a corrector that fails once ``x`` drops below 0: every step from there is tried and halved."""

    def evaluate(self, u):
        F, J = Circle().evaluate(u)
        return (F if u[0] >= 0 else F + 1.0), J


def test_a_branch_that_keeps_failing_runs_out_of_its_step_budget_and_says_so():
    from quadgait.engine.errors import BudgetExceeded

    # step_min so small that halving alone would try about 1000 steps at the place where every one fails
    opts = ContinuationOptions(step=0.05, step_min=1e-300, max_points=200, max_steps=60)
    with pytest.raises(BudgetExceeded, match=r"step budget ran out .*max_steps = 60") as info:
        continuation(Stuck(), [1.0, 0.0], [0.0, 1.0], opts)
    assert info.value.what == "steps" and isinstance(info.value, ContinuationError)
    part = info.value.branch  # what was continued, up to where the steps ran out
    assert part.steps == 60 and len(part.points) > 5 and part.points[:, 0].min() >= 0
    # within its budget a branch reports the steps it tried: accepted ones and the halvings of failed ones
    br = continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(max_points=20))
    assert br.steps >= len(br.points) - 1
    assert join_branches(br, br).steps == 2 * br.steps
    with pytest.raises(ValueError, match="max_steps must be an integer >= 1"):
        ContinuationOptions(max_steps=0)


def test_a_deadline_stops_a_continuation_only_where_one_is_set():
    import pickle
    import time

    from quadgait.engine.core import check_deadline, deadline
    from quadgait.engine.errors import BudgetExceeded

    opts = ContinuationOptions(max_points=30)
    with deadline(time.monotonic() - 1.0, "the test's time limit"):
        with pytest.raises(
            BudgetExceeded, match=r"^the test.s time limit ran out \(on a branch, after 1 point and 0 steps"
        ) as info:
            continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts)
        with deadline(None):  # no limit inside does not lift the one outside
            with pytest.raises(BudgetExceeded):
                check_deadline("a stage")
    assert info.value.what == "time"
    again = pickle.loads(pickle.dumps(info.value))  # as a worker process hands it back
    assert type(again) is BudgetExceeded and again.what == "time" and str(again) == str(info.value)
    check_deadline("no limit here")  # outside: nothing is in force
    assert len(continuation(Circle(), [1.0, 0.0], [0.0, 1.0], opts).points) == 30


def test_insert_points_stores_points_in_their_places_and_moves_their_special_points():
    from quadgait.engine.core import Insertion, insert_points

    opts = ContinuationOptions(step=0.3, step_max=0.3, max_points=8, p_min=-2, p_max=2)
    up = continuation(Circle(), [0.0, -1.0], [1.0, 0.0], opts)  # from (0, -1) through the fold at (1, 0)
    fold = next(k for k, s in enumerate(up.special_points) if s.kind is Kind.FOLD)
    angle = np.arctan2(up.points[:, 1], up.points[:, 0])
    assert np.all(np.diff(angle) > 0)
    tip = np.array([1.0, 0.0])  # the fold itself, which the steps passed over
    mid = np.array([np.cos(angle[2] + 0.1), np.sin(angle[2] + 0.1)])  # between points 2 and 3
    first = np.array([np.cos(angle[0] - 0.2), np.sin(angle[0] - 0.2)])  # before the start
    ins = [Insertion(tip, (fold,)), Insertion(mid), Insertion(first, at="start", label="x"), Insertion(up.coords[4])]
    new, kept, placed = insert_points(up, Circle(), ins)
    assert len(new.points) == len(up.points) + 3  # the last insertion is point 4 itself: stored once
    np.testing.assert_array_equal(new.points[placed[0]], tip)
    assert placed[2] == 0 and placed[1] == kept[2] + 1 and placed[3] == kept[4]
    new_angle = np.arctan2(new.points[:, 1], new.points[:, 0])
    assert np.all(np.diff(new_angle) > 0)  # in order along the curve
    np.testing.assert_array_equal(new.points[kept], up.points)
    steps = np.diff(new.points, axis=0)
    assert np.all(np.einsum("ij,ij->i", new.tangents[:-1], steps) > 0)  # tangents along the branch
    assert new.labels[0] == "x" and np.abs(new.residuals).max() < 1e-12
    moved = new.special_points[[s.kind for s in new.special_points].index(Kind.FOLD)]
    assert moved.index == placed[0] and np.array_equal(moved.z, tip)
    assert new.special_points[-1].kind is Kind.END and new.special_points[-1].index == len(new.points) - 1
    assert up.special_points[fold].index != moved.index and len(up.points) == len(kept)  # up itself unchanged
    # a special point outside the branch's indices (join_branches gives -1 to one at the last point of its first
    # part) keeps its distance from the point it was next to
    outside = dataclasses.replace(up, special_points=[up.special_points[fold].shifted(-1), *up.special_points])
    shifted, kept, _ = insert_points(outside, Circle(), [Insertion(first, at="start")])
    assert shifted.special_points[0].index == kept[0] - 1 == 0
    with pytest.raises(ValueError, match="not a solution"):
        insert_points(up, Circle(), [Insertion(np.array([0.5, 0.5]))])
    with pytest.raises(ValueError, match="Insertion.at"):
        insert_points(up, Circle(), [Insertion(tip, at="middle")])
