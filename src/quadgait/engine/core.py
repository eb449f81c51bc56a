"""Pseudo-arclength continuation with step control, fold and branch-point detection.

The engine knows nothing of the quadruped: it continues the zero set of any :class:`Problem` (``m`` equations in
``n`` unknowns whose solutions form a curve) along which a scalar **parameter** ``p`` (:meth:`Problem.parameter`)
is watched and bounded (tested on small problems with known answers). The gait problems (whose ``p`` is the apex
speed or a body parameter) are in :mod:`quadgait.gaits.problems`.

One step (the paper's Fig. 2, with its fixed secant step made adaptive):

1. **predict** along the unit tangent, ``u_pred = u + ds * t``;
2. **correct** with :func:`quadgait.engine.corrector.correct` in the hyperplane through ``u_pred`` orthogonal to ``t``;
3. the new **tangent** is the null vector of the new Jacobian, oriented by ``t_new . (u_new - u) > 0`` (eq. (8c));
4. **step control**: on failure (or a step :meth:`Problem.same_chart` refuses) halve ``ds`` and retry (down to
   ``step_min``); after a quick convergence (at most ``fast_iterations`` Newton steps) grow it by ``grow`` (up to
   ``step_max``).

Folds (``p`` turns back) need no special handling: the arclength parametrisation passes them, and they are
recorded as special points of kind :attr:`Kind.FOLD`. Branch points show themselves as sign changes of the
problem's test functions between two consecutive points; they are located by a safeguarded secant search along
the branch to ``|du| <= bp_tol`` (:func:`.corrector.secant_search`) and recorded with kind :attr:`Kind.BP`. A
branch ends (kind :attr:`Kind.END`) when ``p`` leaves ``[p_min, p_max]``, at the point budget, when the step falls
below ``step_min``, at the first branch point or fold if the options say so, or when the run's stop rule says so.

Bounded work: a branch has at most ``max_points`` points (then it ends, as above) and tries at most ``max_steps``
predictor-corrector steps, accepted or not (then :class:`~.errors.BudgetExceeded` is raised: a branch whose
steps keep failing is not a result). Both are counts, so whether a branch runs out depends only on the problem and
the options. A time limit applies only inside :func:`deadline`, where a caller asks for one.

A problem is its equations and nothing else. What one run must remember (the branch so far, where to stop) lives
in the run: the stop rule passed to :func:`continuation` sees the points and labels accepted so far.
"""

from __future__ import annotations

import contextlib
import contextvars
import enum
import time
from dataclasses import dataclass, fields, replace

import numpy as np

from .corrector import ACCEPT_MAX, correct, null_vector, secant_search
from .errors import BudgetExceeded, ContinuationError


@dataclass(frozen=True)
class ContinuationOptions:
    """Options of :func:`continuation`, all with defaults.

    Parameters
    ----------
    step, step_min, step_max : float
        First arclength step and the bounds of the adaptive step (defaults 0.05, 1e-5, 0.25).
    grow, shrink : float
        Step factor after a quick convergence (> 1, default 1.5) and after a failure (in (0, 1), default 0.5).
    fast_iterations, max_iterations : int
        A correction in at most ``fast_iterations`` Newton steps counts as quick (default 3); at most
        ``max_iterations`` steps per correction (default 8).
    tol : float
        Convergence threshold on ``max |R|`` (default 1e-10; at most 1e-9).
    max_points : int
        Point budget of one branch (default 400): the branch ends there (reason :attr:`EndReason.MAX_POINTS`).
    max_steps : int
        Step budget of one branch (default 4000): predictor-corrector steps tried, the failed ones included;
        :class:`~.errors.BudgetExceeded` when it runs out.
    p_min, p_max : float
        The branch ends when the problem's parameter ``p`` leaves this interval (default: unbounded; the gait
        problems' defaults are :func:`~quadgait.gaits.problems.gait_options`).
    detect_bp : bool
        Watch the test functions for sign changes (default True).
    stop_at_bp, stop_at_fold : bool
        End the branch at the first branch point, or just past the first fold (defaults False: record and go on).
    bp_tol : float
        Branch points are located to ``|du| <= bp_tol`` (default 1e-6).
    skip_start : int
        Sign changes within the first ``skip_start`` steps are ignored (default 1): a branch that starts at a
        branch point starts where its test functions vanish.
    """

    step: float = 0.05
    step_min: float = 1e-5
    step_max: float = 0.25
    grow: float = 1.5
    shrink: float = 0.5
    fast_iterations: int = 3
    max_iterations: int = 8
    tol: float = 1e-10
    max_points: int = 400
    max_steps: int = 4000
    p_min: float = -np.inf
    p_max: float = np.inf
    detect_bp: bool = True
    stop_at_bp: bool = False
    stop_at_fold: bool = False
    bp_tol: float = 1e-6
    skip_start: int = 1

    def __post_init__(self):
        def need(cond, msg):
            if not cond:
                raise ValueError(f"ContinuationOptions: {msg}")

        for name in ("step", "step_min", "step_max", "grow", "shrink", "tol", "bp_tol", "p_min", "p_max"):
            v = getattr(self, name)
            bound = name in ("p_min", "p_max")  # may be infinite: unbounded
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and (np.isfinite(v) or bound and v == v)
            need(ok, f"{name} must be a {'number (not NaN)' if bound else 'finite number'}, got {v!r}")
        need(0 < self.step_min <= self.step <= self.step_max, "need 0 < step_min <= step <= step_max")
        need(self.grow > 1, f"grow must be > 1, got {self.grow}")
        need(0 < self.shrink < 1, f"shrink must be in (0, 1), got {self.shrink}")
        need(0 < self.tol <= ACCEPT_MAX, f"tol must be in (0, {ACCEPT_MAX}] (never accept more), got {self.tol}")
        need(self.bp_tol > 0, "bp_tol must be > 0")
        for name, least in (
            ("fast_iterations", 0),
            ("max_iterations", 1),
            ("max_points", 2),
            ("max_steps", 1),
            ("skip_start", 0),
        ):
            v = getattr(self, name)
            need(isinstance(v, int) and not isinstance(v, bool) and v >= least, f"{name} must be an integer >= {least}")
        need(self.p_min < self.p_max, "need p_min < p_max")


class Problem:
    """What :func:`continuation` needs from a problem; subclass and override.

    ``evaluate(u) -> (F, J)`` is required; the rest have neutral defaults. A problem holds its equations only:
    nothing about the branch being followed (that is the run's, see :func:`continuation`).
    """

    #: Names of the test functions (one per entry of :meth:`test_functions`).
    test_names: tuple = ()

    def evaluate(self, u):
        """Residual (m,) and Jacobian (m, n) at ``u``."""
        raise NotImplementedError

    def evaluation(self, u):
        """``(F, J, context)``: :meth:`evaluate` and what else the problem computed with it (default ``None``), which
        the engine hands back to :meth:`test_functions` and :meth:`point_data` at that point (no memo)."""
        F, J = self.evaluate(u)
        return F, J, None

    def tangent(self, u, J):
        """Unit tangent of the solution curve at ``u`` (any orientation)."""
        return null_vector(J)

    def test_functions(self, u, J, t):
        """Values whose sign changes mark branch points, shape ``(len(test_names),)`` (with a context from
        :meth:`evaluation`, called as ``test_functions(u, J, t, context)``)."""
        return np.zeros(0)

    def parameter(self, u) -> float:
        """The parameter ``p``, bounded by ``p_min``/``p_max`` and watched for folds (default: the first coordinate)."""
        return float(u[0])

    def parameter_gradient(self, u):
        """Gradient of :meth:`parameter` (unit vector along the first coordinate by default)."""
        return np.eye(len(u))[0]

    def project(self, u):
        """Applied to every Newton iterate (identity by default)."""
        return u

    def embed(self, u):
        """The point as stored in ``Branch.points`` (identity by default)."""
        return np.asarray(u, dtype=float)

    def label(self, u) -> str:
        """A label per point (empty by default)."""
        return ""

    def point_data(self, u):
        """Anything to keep with each accepted point, in ``Branch.data`` (``None`` by default: nothing kept;
        with a context from :meth:`evaluation`, called as ``point_data(u, context)``)."""

    def same_chart(self, u, v) -> bool:
        """Whether a step from ``u`` to the corrected ``v`` may be taken (always, by default)."""
        return True


class Kind(enum.StrEnum):
    """Kinds of special point the engine marks (equal to their strings: ``Kind.BP == "bp"``).

    The gait layer adds its own kinds (:class:`.problems.GaitKind`); all are :class:`SpecialPoint` objects.
    """

    BP = "bp"  #: A branch point, where a test function changes sign (see ``test`` and ``du``).
    FOLD = "fold"  #: A fold, where the parameter turns back.
    END = "end"  #: The end of the branch (see ``reason``).


class EndReason(enum.StrEnum):
    """Why the engine ended a branch (:attr:`SpecialPoint.reason`); a stop rule's reasons are its own enum members."""

    PARAMETER_BOUND = "parameter bound"  #: The parameter reached ``p_min`` or ``p_max``.
    MAX_POINTS = "max_points"  #: The point budget is used up.
    STEP_MIN = "step below step_min"  #: The corrector failed down to ``step_min`` (see ``corrector``).
    BRANCH_POINT = "branch point"  #: The first branch point, with ``stop_at_bp``.
    FOLD = "fold"  #: The first fold, with ``stop_at_fold``.
    STOPPED = "stopped"  #: The run's stop rule returned a plain string (kept as ``text``).


@dataclass(frozen=True)
class Stop:
    """A stop rule's verdict (:func:`continuation`): its reason, an enum member, and what the end point keeps."""

    reason: enum.Enum  #: The rule's reason (e.g. :class:`quadgait.gaits.branching.GaitEnd`).
    text: str = ""  #: The reason as shown (:attr:`Branch.end_reason`); the reason's value if empty.
    junction: int | None = None  #: The target the branch ended at, by its index in the rule's list.
    label: str = ""  #: A label the rule names (e.g. the family a branch came back to).


@dataclass(frozen=True)
class SpecialPoint:
    """A special point of a branch, of any kind: fields that do not apply to its kind keep their defaults.

    Frozen: a changed special point is a new one (``dataclasses.replace``, :meth:`shifted`).
    """

    kind: enum.Enum  #: A :class:`Kind`, or a kind of the problem's layer (:class:`quadgait.gaits.problems.GaitKind`).
    index: int  #: Index of the branch point just before it, or of the last point (end).
    u: np.ndarray  #: The point in the problem's coordinates (located to ``bp_tol`` for a branch point).
    z: np.ndarray  #: The same point as stored (:meth:`Problem.embed`).
    test: str = ""  #: For a branch point, the name of the test function that changes sign.
    du: float = float("nan")  #: For a branch point, the final bracket width in ``u``.
    reason: enum.Enum | None = None  #: For an end, an :class:`EndReason` or the stop rule's (:class:`Stop`).
    text: str = ""  #: For an end, the reason as shown (:attr:`Branch.end_reason`).
    corrector: str = ""  #: For an end at :attr:`EndReason.STEP_MIN`, why the last correction failed.
    junction: int | None = None  #: For an end, :attr:`Stop.junction`.
    label: str = ""  #: For an end, :attr:`Stop.label`; for a point of the problem's layer, the label it gives.
    #: For a fold or a point that the problem's layer locates, whether it was located (``None`` if not tried).
    located: bool | None = None
    #: For a kind of the problem's layer, what that layer knows of the point, as its own typed, frozen record (for
    #: gait branches: :class:`quadgait.analysis.stability.StabilityChange`,
    #: :class:`quadgait.gaits.problems.SectionCrossing`); ``None`` for the engine's kinds.
    detail: object = None

    def shifted(self, index: int) -> SpecialPoint:
        """The same special point at another index (when branches are joined)."""
        return replace(self, index=index)

    @property
    def info(self) -> dict:
        """The fields set, as the ``info`` dict of earlier versions (a copy: ``"reason"`` is the text; the
        ``detail``'s own ``info``, if it has one, is merged in)."""
        skip = ("reason", "text", "detail")
        out = {f.name: getattr(self, f.name) for f in fields(self)[4:] if f.name not in skip}
        out = {k: v for k, v in out.items() if v is not None and v != "" and v == v}  # nan != nan: unset
        extra = dict(getattr(self.detail, "info", None) or {})
        return {**out, **extra, **({"reason": self.text} if self.kind == Kind.END else {})}


@dataclass(frozen=True)
class Branch:
    """A continued branch: points in order, with labels and special points.

    Frozen, and never changed once made: its fields cannot be reassigned and ``special_points`` is a tuple. Code
    that adds to a branch (:func:`quadgait.analysis.stability.locate_folds`,
    :func:`quadgait.analysis.stability.mark_changes`) returns a new one (``dataclasses.replace``).
    """

    points: np.ndarray  #: The points as stored, shape (n, dim) (:meth:`Problem.embed`; ``Z`` vectors for gaits).
    coords: np.ndarray  #: The same points in the problem's coordinates, shape (n, k).
    tangents: np.ndarray  #: Unit tangents, shape (n, k), oriented along the branch.
    labels: list  #: A label per point (:meth:`Problem.label`).
    residuals: np.ndarray  #: The ``max |F|`` measured at each stored point, shape (n,).
    tests: np.ndarray  #: The test-function values, shape (n, len(test_names)).
    special_points: tuple  #: The :class:`SpecialPoint` objects, in branch order (a tuple; a list given is copied).
    data: list | None = None  #: :meth:`Problem.point_data` of each point, if the problem keeps any.
    steps: int = 0  #: The predictor-corrector steps tried (the failed ones included) to continue it.

    def __post_init__(self):
        object.__setattr__(self, "special_points", tuple(self.special_points))

    def of_kind(self, kind: str) -> list:
        """Special points of one kind."""
        return [s for s in self.special_points if s.kind == kind]

    @property
    def end(self) -> SpecialPoint:
        """The end point (:attr:`Kind.END`): its ``reason`` says why the branch ended."""
        return self.of_kind(Kind.END)[-1]

    @property
    def end_reason(self) -> str:
        """Why the branch ended, for display (the ``text`` of its end point; read :attr:`end` ``.reason``)."""
        return self.end.text


#: The time (``time.monotonic()``) by which every continuation in this context must be done (:func:`deadline`).
_DEADLINE: contextvars.ContextVar = contextvars.ContextVar("quadgait_deadline", default=None)


@contextlib.contextmanager
def deadline(at: float | None, what: str = "the time limit"):
    """Within this block, a continuation step taken after ``time.monotonic()`` passes ``at`` raises
    :class:`~.errors.BudgetExceeded` (``what = "time"``) whose message starts with ``what``.

    ``None`` sets no limit (an enclosing one still holds: the earlier of two deadlines counts). The default is
    no limit at all: results never depend on the machine's speed unless a caller asks for a time limit. ``at`` is
    an absolute time, so a worker process on the same machine can be handed the caller's deadline.
    """
    outer = _DEADLINE.get()
    here = (at, what) if at is not None and (outer is None or at < outer[0]) else outer
    token = _DEADLINE.set(here)
    try:
        yield
    finally:
        _DEADLINE.reset(token)


def deadline_now():
    """``(at, what)`` of the deadline in force here, or ``None`` (to hand on to a worker process)."""
    return _DEADLINE.get()


def _check_budget(run, opts, steps):
    """Raise :class:`~.errors.BudgetExceeded` if this branch's step budget or the caller's deadline ran out."""
    limit = _DEADLINE.get()
    late = limit is not None and time.monotonic() > limit[0]
    if steps < opts.max_steps and not late:
        return
    n, p = len(run.coords), run.problem.parameter(run.u)
    where = f"after {n} point{'s' * (n != 1)} and {steps} step{'s' * (steps != 1)}, at p = {p:.6g}"
    if steps >= opts.max_steps:
        raise BudgetExceeded(
            f"continuation: the branch's step budget ran out ({where}; ContinuationOptions.max_steps = "
            f"{opts.max_steps} steps tried, accepted or not)",
            run.finish(Stop(EndReason.STOPPED, "step budget"), steps=steps),
            "steps",
        )
    check_deadline(f"on a branch, {where}")


def check_deadline(where: str) -> None:
    """Raise :class:`~.errors.BudgetExceeded` (``what = "time"``) if the :func:`deadline` in force has passed;
    ``where`` says what was being done."""
    limit = _DEADLINE.get()
    if limit is not None and time.monotonic() > limit[0]:
        raise BudgetExceeded(f"{limit[1]} ran out ({where})", None, "time")


def orient(t, reference):
    """``t`` or ``-t``, whichever has a non-negative dot product with ``reference``."""
    return t if t @ reference >= 0 else -t


def _evaluator(problem):  # Problem.evaluation, or evaluate for a problem without it
    return getattr(problem, "evaluation", problem.evaluate)


def _tests(problem, c, t):  # the test functions at the correction c, with its evaluation's context if any
    return problem.test_functions(c.u, c.J, t, *(() if c.context is None else (c.context,)))


def _data(problem, c):  # Problem.point_data at the correction c, with its evaluation's context if any
    return problem.point_data(c.u, *(() if c.context is None else (c.context,)))


def locate_branch_point(problem, u_a, t_a, s_b, which, tau_a, tau_b, opts: ContinuationOptions):
    """Locate a sign change of test function ``which`` between ``u_a`` and the point at step ``s_b``.

    Points between are found by correcting ``u_a + s t_a`` in the hyperplane orthogonal to ``t_a``; ``s`` is
    narrowed by the safeguarded secant search (:func:`.corrector.secant_search`) until the two corrected points
    that bracket the change are at most ``opts.bp_tol`` apart. Returns ``(u, width)``: the located point and the
    final bracket width in ``u``.
    """

    def at(s):
        c = correct(_evaluator(problem), u_a + s * t_a, t_a, opts.tol, opts.max_iterations, problem.project)
        if not c.converged:
            return None
        t = orient(problem.tangent(c.u, c.J), t_a)
        return _tests(problem, c, t)[which], c.u

    def done(b, _value):
        return b.hi_point is not None and np.linalg.norm(b.hi_point - b.lo_point) <= opts.bp_tol

    b = secant_search(at, 0.0, s_b, tau_a, tau_b, done, 0.05, lo_point=u_a, retry_midpoint=True, width=opts.bp_tol)
    width = float(np.linalg.norm(b.hi_point - b.lo_point)) if b.hi_point is not None else float("inf")
    return (0.5 * (b.lo_point + b.hi_point) if b.converged else b.last if b.last is not None else u_a), width


def _land_on_bound(problem, u, u_out, opts):
    """Correct a last point exactly onto the bound of ``p`` crossed between ``u`` and ``u_out`` (``p`` linear, so
    ``p = bound`` is the correction plane): ``(Correction, tangent)``, or ``None`` if it does not converge."""
    s0, s1 = problem.parameter(u), problem.parameter(u_out)
    bound = opts.p_max if s1 > opts.p_max else opts.p_min
    if s1 == s0:
        return None
    u_pred = u + (bound - s0) / (s1 - s0) * (u_out - u)
    grad = problem.parameter_gradient(u_pred)
    c = correct(_evaluator(problem), u_pred, grad, opts.tol, opts.max_iterations, problem.project)
    return (c, orient(problem.tangent(c.u, c.J), c.u - u)) if c.converged else None


class _Run:
    """What one run remembers: the points so far, their data, the special points."""

    def __init__(self, problem, opts, c, t):
        self.problem, self.opts = problem, opts
        self.coords, self.points, self.tangents, self.labels, self.res, self.tests, self.data = ([] for _ in range(7))
        self.special, self.last_dp = [], None
        self.accept(c, t, _tests(problem, c, t))

    @property
    def u(self):
        return self.coords[-1]

    def accept(self, c, t, tau):
        self.coords.append(c.u)
        self.points.append(self.problem.embed(c.u))
        self.tangents.append(t)
        self.labels.append(self.problem.label(c.u))
        self.res.append(c.residual)
        self.tests.append(tau)
        self.data.append(_data(self.problem, c))

    def add(self, kind, index, u, **kw):
        self.special.append(SpecialPoint(kind, index, u, self.problem.embed(u), **kw))

    def watch(self, c, t_new, tau_new, ds, steps):
        """Branch points and folds between the last point and the corrected ``c`` (not yet accepted)."""
        prob, opts, u, i_prev = self.problem, self.opts, self.u, len(self.coords) - 1
        if opts.detect_bp and steps > opts.skip_start:
            for k in np.flatnonzero(np.sign(tau_new) != np.sign(self.tests[-1])):
                u_bp, width = locate_branch_point(
                    prob, u, self.tangents[-1], ds, int(k), self.tests[-1][k], tau_new[k], opts
                )
                self.add(Kind.BP, i_prev, u_bp, test=prob.test_names[k], du=width)
        # folds: p turns back (steps that leave p unchanged, to rounding, do not count)
        dp = prob.parameter(c.u) - prob.parameter(u)
        if abs(dp) > 1e-8 * ds:
            if self.last_dp is not None and np.sign(dp) != np.sign(self.last_dp):
                self.add(Kind.FOLD, i_prev, u.copy())
            self.last_dp = dp

    def finish(self, why: Stop, steps: int = 0, **kw) -> Branch:
        n = len(self.coords)
        text = why.text or str(why.reason.value)
        self.add(
            Kind.END, n - 1, self.u.copy(), reason=why.reason, text=text, junction=why.junction, label=why.label, **kw
        )
        return Branch(
            points=np.array(self.points),
            coords=np.array(self.coords),
            tangents=np.array(self.tangents),
            labels=self.labels,
            residuals=np.array(self.res),
            tests=np.array(self.tests).reshape(n, -1),
            special_points=self.special,
            data=None if all(d is None for d in self.data) else self.data,
            steps=steps,
        )


def continuation(
    problem: Problem, u0, direction, options: ContinuationOptions | None = None, stop=None, progress=None
) -> Branch:
    """Continue the solution curve of ``problem`` from ``u0``.

    Parameters
    ----------
    problem : Problem
    u0, direction : array_like
        A point on (or near: it is corrected first) the curve; the branch is followed in the sense of the tangent
        that has a positive dot product with ``direction``.
    options : ContinuationOptions, optional
    stop : callable, optional
        The run's stop rule, ``stop(points, labels) -> Stop, str or None``, called after each accepted point (not
        the first) with the stored points (:meth:`Problem.embed`) and labels so far; a
        :class:`Stop` ends the branch there with its reason, a string with :attr:`EndReason.STOPPED` and that text.
    progress : callable, optional
        Called as ``progress(branch_length, p)`` after each accepted point.

    Returns
    -------
    Branch

    Raises
    ------
    ContinuationError
        If ``u0`` cannot be corrected onto the curve, or lies outside ``[p_min, p_max]``.
    BudgetExceeded
        If the branch tries ``options.max_steps`` steps, or a :func:`deadline` in force passes (its ``branch`` is
        the part continued so far, for a step budget).
    """
    opts = options or ContinuationOptions()
    c = correct(_evaluator(problem), np.asarray(u0, float), None, opts.tol, opts.max_iterations, problem.project)
    if not c.converged:
        raise ContinuationError(
            f"continuation: the starting point does not converge ({c.reason}, max|R| = {c.residual:.2e} "
            f"after {c.iterations} iterations)"
        )
    p0 = problem.parameter(c.u)
    if not opts.p_min <= p0 <= opts.p_max:  # the branch would store a point outside its bounds
        raise ContinuationError(f"continuation: the start has p = {p0:.6g}, outside [{opts.p_min:g}, {opts.p_max:g}]")
    run = _Run(problem, opts, c, orient(problem.tangent(c.u, c.J), np.asarray(direction, float)))
    ds, steps, tried = opts.step, 0, 0  # steps accepted, steps tried
    while True:
        if len(run.coords) >= opts.max_points:
            return run.finish(Stop(EndReason.MAX_POINTS), tried)
        _check_budget(run, opts, tried)
        u, t = run.u, run.tangents[-1]
        c = correct(_evaluator(problem), u + ds * t, t, opts.tol, opts.max_iterations, problem.project)
        tried += 1
        if not c.converged or (c.u - u) @ t <= 0 or not problem.same_chart(u, c.u):
            ds *= opts.shrink
            if ds < opts.step_min:
                why = Stop(EndReason.STEP_MIN, f"step below step_min ({c.reason})")
                return run.finish(why, tried, corrector=c.reason)
            continue
        t_new = orient(problem.tangent(c.u, c.J), c.u - u)
        tau_new = _tests(problem, c, t_new)
        steps += 1
        run.watch(c, t_new, tau_new, ds, steps)
        if not opts.p_min <= problem.parameter(c.u) <= opts.p_max:
            last = _land_on_bound(problem, u, c.u, opts)
            if last is not None:
                run.accept(last[0], last[1], _tests(problem, last[0], last[1]))
            return run.finish(Stop(EndReason.PARAMETER_BOUND), tried)
        run.accept(c, t_new, tau_new)
        if progress is not None:
            progress(len(run.coords), problem.parameter(c.u))
        for kind, on, why in (
            (Kind.BP, opts.stop_at_bp, EndReason.BRANCH_POINT),
            (Kind.FOLD, opts.stop_at_fold, EndReason.FOLD),
        ):
            if on and any(s.kind is kind for s in run.special):
                return run.finish(Stop(why), tried)
        verdict = stop(run.points, run.labels) if stop is not None else None
        if verdict:
            why = verdict if isinstance(verdict, Stop) else Stop(EndReason.STOPPED, str(verdict))
            return run.finish(why, tried)
        if c.iterations <= opts.fast_iterations:
            ds = min(ds * opts.grow, opts.step_max)


def join_branches(first: Branch, second: Branch | None = None) -> Branch:
    """One branch from ``first`` reversed followed by ``second``; both start at the same point.

    Used for a curve continued both ways from one point. Tangents of the reversed part are flipped so that all point
    along the joined branch; special points keep their places (the end of ``first`` becomes the start, with its
    reason); with ``second = None`` the result is ``first`` reversed.
    """
    n = len(first.points)
    start = first.of_kind(Kind.END)[0]
    rev = [s.shifted(n - 2 - s.index) for s in first.special_points if s.kind is not Kind.END]
    head = [replace(start, index=0, u=first.coords[-1].copy(), z=first.points[-1].copy()), *rev[::-1]]
    parts = [(first, slice(None, None, -1), -1.0)]
    if second is not None:
        parts.append((second, slice(1, None), 1.0))
        tail = [s.shifted(s.index + n - 1) for s in second.special_points]
    else:
        tail = []
    return Branch(
        points=np.vstack([b.points[k] for b, k, _ in parts]),
        coords=np.vstack([b.coords[k] for b, k, _ in parts]),
        tangents=np.vstack([sign * b.tangents[k] for b, k, sign in parts]),
        labels=[lab for b, k, _ in parts for lab in b.labels[k]],
        residuals=np.concatenate([b.residuals[k] for b, k, _ in parts]),
        tests=np.vstack([b.tests[k] for b, k, _ in parts]),
        special_points=head + tail,
        data=None if any(b.data is None for b, _, _ in parts) else [d for b, k, _ in parts for d in b.data[k]],
        steps=sum(b.steps for b, _, _ in parts),
    )


def prepend_point(branch: Branch, problem: Problem, u) -> Branch:
    """``branch`` with the point ``u`` (on the same curve, just before its start) put first."""
    c = correct(_evaluator(problem), np.asarray(u, dtype=float), None, ACCEPT_MAX, 0)  # no step: an evaluation
    F, J = c.F, c.J
    t = orient(problem.tangent(u, J), branch.tangents[0])
    return Branch(
        points=np.vstack([problem.embed(u), branch.points]),
        coords=np.vstack([u, branch.coords]),
        tangents=np.vstack([t, branch.tangents]),
        labels=[problem.label(u), *branch.labels],
        residuals=np.append(np.abs(F).max(), branch.residuals),
        tests=np.vstack([_tests(problem, c, t), branch.tests]),
        special_points=[s.shifted(s.index + 1) for s in branch.special_points],
        data=None if branch.data is None else [_data(problem, c), *branch.data],
        steps=branch.steps,
    )


@dataclass(frozen=True)
class Insertion:
    """A point to store in a branch (:func:`insert_points`): a solution on the branch's curve, in the problem's
    coordinates, which the continuation stepped over (a located branch point, fold or junction)."""

    u: np.ndarray  #: The point in the problem's coordinates, a corrected solution (``max |F| <= ACCEPT_MAX``).
    special: tuple = ()  #: Indices into ``branch.special_points`` of the special points that are this point.
    at: str = ""  #: ``"start"`` or ``"end"`` to store it first or last; ``""`` to place it where it lies.
    label: str = ""  #: Its label (by default the problem's if a neighbour has it, else the neighbour's before it).
    #: Take the tangent from the neighbours (where the curve's own is not unique, at a branch point).
    along: bool = False
    #: The point as stored (``problem.embed(u)`` to round-off), to keep it bit for bit; default ``embed(u)``.
    z: np.ndarray | None = None


def _position(coords, u, at: str) -> float:
    """Where ``u`` lies along the polyline ``coords``, as a fractional index: the segment nearest to it plus the
    parameter of its projection there (before 0 or beyond the last index only off the branch's ends)."""
    n = len(coords)
    if at or n < 2:
        return -np.inf if at == "start" or (not at and n < 2) else np.inf
    a, d = coords[:-1], np.diff(coords, axis=0)
    length2 = np.einsum("ij,ij->i", d, d)
    s = np.einsum("ij,ij->i", u - a, d) / np.where(length2 > 0, length2, 1.0)
    near = a + np.clip(s, 0.0, 1.0)[:, None] * d
    i = int(np.argmin(np.linalg.norm(near - u, axis=1)))
    lo = -np.inf if i == 0 else 0.0
    hi = np.inf if i == n - 2 else 1.0
    return i + float(np.clip(s[i], lo, hi))


def _neighbour_tangent(branch: Branch, pos: float):
    """The unit tangent interpolated at the fractional index ``pos`` (:func:`_position`) from the branch's own."""
    n = len(branch.tangents)
    i = int(np.clip(np.floor(pos), 0, n - 1))
    f = float(np.clip(pos - i, 0.0, 1.0)) if i < n - 1 else 0.0
    t = (1.0 - f) * branch.tangents[i] + f * branch.tangents[min(i + 1, n - 1)]
    return t / np.linalg.norm(t)


def insert_points(branch: Branch, problem: Problem, insertions, same: float = 1e-9):
    """A new branch: ``branch`` with the points of ``insertions`` (:class:`Insertion`) stored in their places.

    Each point is placed where it lies along the branch (its projection onto the polyline of the branch's
    points, in the problem's coordinates), or first or last (``Insertion.at``); one within ``same`` of a point
    stored already is that point. Each gets its residual, a tangent oriented along the branch, its test
    functions and (if the branch keeps any) its point data, from one evaluation. The special points named by
    an insertion move to its index (with its ``u`` and ``z``); every other keeps the point it was at, and the
    end stays at the last point. ``branch`` itself is not changed.

    Returns
    -------
    Branch
    ndarray of int
        The new index of each point of ``branch``.
    list of int
        The index of each insertion's point in the new branch.

    Raises
    ------
    ValueError
        If an insertion's point is not a solution (``max |F| > ACCEPT_MAX``), or ``at`` is not "", "start", "end".
    """
    rows = [(float(i), 0, i, i) for i in range(len(branch.points))]  # (position, order, key, source)
    coords = list(branch.coords)  # key -> point: the branch's points, then each one inserted
    placed = []
    for ins in insertions:
        if ins.at not in ("", "start", "end"):
            raise ValueError(f"Insertion.at must be '', 'start' or 'end', got {ins.at!r}")
        u = np.asarray(ins.u, dtype=float)
        stored = [j for j, c in enumerate(coords) if np.linalg.norm(c - u) <= same]
        if stored:  # the same point as one stored (or inserted) already
            placed.append(stored[0])
            continue
        pos = _position(branch.coords, u, ins.at)
        coords.append(u)
        placed.append(len(coords) - 1)
        rows.append((pos, 1, len(coords) - 1, _new_point(branch, problem, ins, pos)))
    rows.sort(key=lambda r: (r[0], r[1]))
    new_index = {key: j for j, (_, _, key, _) in enumerate(rows)}
    return _assembled(branch, [src for *_, src in rows], new_index, insertions, placed)


def _new_point(branch: Branch, problem: Problem, ins: Insertion, pos: float) -> dict:
    """One inserted point's row: its coordinates, tangent, label, residual, tests and data."""
    u = np.asarray(ins.u, dtype=float)
    c = correct(_evaluator(problem), u, None, ACCEPT_MAX, 0)  # no step: an evaluation
    r = float(np.abs(c.F).max())
    if not r <= ACCEPT_MAX:
        raise ValueError(f"insert_points: the point to insert is not a solution (max|F| = {r:.1e} > {ACCEPT_MAX:g})")
    ref = _neighbour_tangent(branch, pos)
    t = ref if ins.along else orient(problem.tangent(u, c.J), ref)
    i = int(np.clip(np.floor(pos), 0, len(branch.labels) - 1))
    around = {branch.labels[i], branch.labels[min(i + 1, len(branch.labels) - 1)]}
    own = problem.label(u)
    label = ins.label or (own if own in around else branch.labels[i])
    data = None if branch.data is None else _data(problem, c)
    z = problem.embed(u) if ins.z is None else np.asarray(ins.z, dtype=float)
    return {"u": u, "z": z, "t": t, "label": label, "r": r, "tests": _tests(problem, c, t), "data": data}


def _assembled(branch, srcs, new_index, insertions, placed):
    """The branch of :func:`insert_points` from its points in order (an ``int``: a point of ``branch``; a ``dict``:
    one inserted, :func:`_new_point`), with its special points moved."""

    def field(src, key, old):
        return old[src] if isinstance(src, int) else src[key]

    n, n_old = len(srcs), len(branch.points)
    moved = {}
    for k, ins in enumerate(insertions):
        for s in ins.special:
            moved[s] = new_index[placed[k]]
    specials = []
    points = np.array([field(s, "z", branch.points) for s in srcs])
    coords = np.array([field(s, "u", branch.coords) for s in srcs])
    for k, sp in enumerate(branch.special_points):
        if k in moved:
            j = moved[k]
            specials.append(replace(sp, index=j, u=coords[j].copy(), z=points[j].copy()))
        elif sp.kind is Kind.END and sp.index == n_old - 1:
            specials.append(replace(sp, index=n - 1))
        else:  # at the point it was at (an index outside the branch, as a joined branch may give, as far outside)
            i = int(np.clip(sp.index, 0, n_old - 1))
            specials.append(sp.shifted(new_index[i] + sp.index - i))
    specials.sort(key=lambda sp: (sp.index, sp.kind is Kind.END))
    new = Branch(
        points=points,
        coords=coords,
        tangents=np.array([field(s, "t", branch.tangents) for s in srcs]),
        labels=[field(s, "label", branch.labels) for s in srcs],
        residuals=np.array([field(s, "r", branch.residuals) for s in srcs]),
        tests=np.array([field(s, "tests", branch.tests) for s in srcs]).reshape(n, -1),
        special_points=specials,
        data=None if branch.data is None else [field(s, "data", branch.data) for s in srcs],
        steps=branch.steps,
    )
    return new, np.array([new_index[i] for i in range(n_old)], dtype=np.int64), [new_index[p] for p in placed]


__all__ = [
    "Branch",
    "ContinuationOptions",
    "EndReason",
    "Insertion",
    "Kind",
    "Problem",
    "SpecialPoint",
    "Stop",
    "check_deadline",
    "continuation",
    "deadline",
    "deadline_now",
    "insert_points",
    "join_branches",
    "locate_branch_point",
    "orient",
    "prepend_point",
]
