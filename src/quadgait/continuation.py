"""Pseudo-arclength continuation with step control, fold and branch-point detection.

The engine knows nothing of the quadruped: it continues the zero set of any
:class:`Problem` (``m`` equations in ``n`` unknowns whose solutions form a
curve) and is tested on small problems with known answers. The gait problem
is in :mod:`quadgait.branching`.

One step (the paper's Fig. 2, with its fixed secant step made adaptive):

1. **predict** along the unit tangent, ``u_pred = u + ds * t``;
2. **correct** with :func:`quadgait.solve.correct` in the hyperplane through
   ``u_pred`` orthogonal to ``t`` (pseudo-arclength);
3. the new **tangent** is the null vector of the new Jacobian, oriented so
   that it does not turn back: ``t_new . (u_new - u) > 0``, the paper's
   eq. (8c);
4. **step control**: on failure halve ``ds`` and retry (down to
   ``step_min``); after a quick convergence (at most ``fast_iterations``
   Newton steps) grow it by ``grow`` (up to ``step_max``).

Folds (the speed turns back) need no special handling: the arclength
parametrisation passes them, and they are recorded as special points of kind
``"fold"``. Branch points show themselves as sign changes of the problem's
test functions between two consecutive points; they are located by a
safeguarded secant search along the branch to ``|du| <= bp_tol`` and recorded
with kind ``"bp"``. A branch ends (kind ``"end"``) at a speed bound, at the
point budget, when the step falls below ``step_min``, or when the problem
asks it to stop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .solve import ACCEPT_MAX, correct, null_vector


@dataclass(frozen=True)
class ContinuationOptions:
    """Options of :func:`continuation`, all with defaults.

    Parameters
    ----------
    step : float
        First arclength step (default 0.05).
    step_min, step_max : float
        Bounds of the adaptive step (defaults 1e-5 and 0.25).
    grow, shrink : float
        Step factor after a quick convergence (> 1, default 1.5) and after a
        failure (in (0, 1), default 0.5).
    fast_iterations : int
        A correction in at most this many Newton steps counts as quick (default 3).
    max_iterations : int
        Newton steps per correction (default 8).
    tol : float
        Convergence threshold on ``max |R|`` (default 1e-10; at most 1e-9).
    max_points : int
        Point budget of one branch (default 400).
    speed_min, speed_max : float
        The branch ends when the speed leaves this interval (defaults -0.5
        and 10.5: apex speed ``dx`` for the gait problem).
    detect_bp : bool
        Watch the test functions for sign changes (default True).
    stop_at_bp : bool
        End the branch at the first branch point (default False: record it
        and go on).
    bp_tol : float
        Branch points are located to ``|du| <= bp_tol`` (default 1e-6).
    skip_start : int
        Sign changes within the first ``skip_start`` steps are ignored
        (default 1): a branch that starts at a branch point starts where its
        test functions vanish.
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
    speed_min: float = -0.5
    speed_max: float = 10.5
    detect_bp: bool = True
    stop_at_bp: bool = False
    bp_tol: float = 1e-6
    skip_start: int = 1

    def __post_init__(self):
        def need(cond, msg):
            if not cond:
                raise ValueError(f"ContinuationOptions: {msg}")

        for name in ("step", "step_min", "step_max", "grow", "shrink", "tol", "bp_tol"):
            v = getattr(self, name)
            need(isinstance(v, (int, float)) and np.isfinite(v), f"{name} must be a finite number, got {v!r}")
        need(0 < self.step_min <= self.step <= self.step_max, "need 0 < step_min <= step <= step_max")
        need(self.grow > 1, f"grow must be > 1, got {self.grow}")
        need(0 < self.shrink < 1, f"shrink must be in (0, 1), got {self.shrink}")
        need(0 < self.tol <= ACCEPT_MAX, f"tol must be in (0, {ACCEPT_MAX}] (never accept more), got {self.tol}")
        need(self.bp_tol > 0, "bp_tol must be > 0")
        for name in ("fast_iterations", "max_iterations", "max_points", "skip_start"):
            v = getattr(self, name)
            need(isinstance(v, int) and not isinstance(v, bool) and v >= 0, f"{name} must be an integer >= 0")
        need(self.max_iterations >= 1, "max_iterations must be >= 1")
        need(self.max_points >= 2, "max_points must be >= 2")
        need(self.speed_min < self.speed_max, "need speed_min < speed_max")


class Problem:
    """What :func:`continuation` needs from a problem; subclass and override.

    ``evaluate(u) -> (F, J)`` is required; the rest have neutral defaults.
    """

    #: Names of the test functions (one per entry of :meth:`test_functions`).
    test_names: tuple = ()

    def evaluate(self, u):
        """Residual (m,) and Jacobian (m, n) at ``u``."""
        raise NotImplementedError

    def tangent(self, u, J):
        """Unit tangent of the solution curve at ``u`` (any orientation)."""
        return null_vector(J)

    def test_functions(self, u, J, t):
        """Values whose sign changes mark branch points (shape ``(len(test_names),)``)."""
        return np.zeros(0)

    def speed(self, u) -> float:
        """The quantity bounded by ``speed_min``/``speed_max`` and watched for folds."""
        return float(u[0])

    def speed_gradient(self, u):
        """Gradient of :meth:`speed` (unit vector along the first coordinate by default)."""
        g = np.zeros(len(u))
        g[0] = 1.0
        return g

    def project(self, u):
        """Applied to every Newton iterate (identity by default)."""
        return u

    def embed(self, u):
        """The point as stored in :attr:`Branch.points` (identity by default)."""
        return np.asarray(u, dtype=float)

    def label(self, u) -> str:
        """A label per point (empty by default)."""
        return ""

    def stop(self, u, label, branch_labels) -> str | None:
        """Return a reason to end the branch after accepting ``u``, or ``None``."""
        return None

    def reset(self) -> None:
        """Forget what :meth:`stop` remembered of a previous branch (called when a continuation starts)."""


@dataclass
class SpecialPoint:
    """A special point of a branch.

    Attributes
    ----------
    kind : {"bp", "fold", "end", "stability"}
        ``"stability"`` points are added by :func:`quadgait.build_atlas`
        (a Floquet multiplier crossing the unit circle; ``info["change"]``
        is ``"+1"``, ``"-1"`` or ``"complex"``).
    index : int
        Index of the branch point just before it (``"bp"``, ``"fold"``,
        ``"stability"``) or of the last point (``"end"``).
    u : ndarray
        The point in the problem's coordinates (located to ``bp_tol`` for a branch point).
    z : ndarray
        The same point as stored (:meth:`Problem.embed`).
    info : dict
        ``"test"`` (name of the test function) and ``"du"`` (bracket width)
        for a branch point; ``"reason"`` for an end.
    """

    kind: str
    index: int
    u: np.ndarray
    z: np.ndarray
    info: dict = field(default_factory=dict)


@dataclass
class Branch:
    """A continued branch: points in order, with labels and special points.

    Attributes
    ----------
    points : ndarray, shape (n, dim)
        Points as stored (:meth:`Problem.embed`; ``Z`` vectors for gaits).
    coords : ndarray, shape (n, k)
        The same points in the problem's coordinates.
    tangents : ndarray, shape (n, k)
        Unit tangents, oriented along the branch.
    labels : list of str
        Label per point (:meth:`Problem.label`).
    residuals : ndarray, shape (n,)
        ``max |F|`` measured at each stored point.
    tests : ndarray, shape (n, len(test_names))
        Test-function values.
    special_points : list of SpecialPoint
    """

    points: np.ndarray
    coords: np.ndarray
    tangents: np.ndarray
    labels: list
    residuals: np.ndarray
    tests: np.ndarray
    special_points: list

    def of_kind(self, kind: str) -> list:
        """Special points of one kind."""
        return [s for s in self.special_points if s.kind == kind]


def _orient(t, ref_secant):
    return t if t @ ref_secant >= 0 else -t


def locate_branch_point(problem, u_a, t_a, s_b, which, tau_a, tau_b, opts: ContinuationOptions):
    """Locate a sign change of test function ``which`` between ``u_a`` and the point at step ``s_b``.

    Points between are found by correcting ``u_a + s t_a`` in the hyperplane
    orthogonal to ``t_a``; ``s`` is narrowed by a safeguarded secant
    (Illinois) search until the bracket is at most ``opts.bp_tol`` wide.

    Returns
    -------
    (u, width) : the located point and the final bracket width in ``u``.
    """
    lo, hi = 0.0, s_b
    f_lo, f_hi = tau_a, tau_b
    u_lo = u_a
    u_hi = None
    best = None
    side = 0
    for _ in range(60):
        if f_hi != f_lo:
            s = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        else:
            s = 0.5 * (lo + hi)
        if not lo < s < hi or min(s - lo, hi - s) < 0.05 * (hi - lo):
            s = 0.5 * (lo + hi)
        c = correct(problem.evaluate, u_a + s * t_a, t_a, opts.tol, opts.max_iterations, problem.project)
        if not c.converged:
            s = 0.5 * (lo + hi)
            c = correct(problem.evaluate, u_a + s * t_a, t_a, opts.tol, opts.max_iterations, problem.project)
            if not c.converged:
                break
        t = problem.tangent(c.u, c.J)
        t = _orient(t, t_a)
        f = problem.test_functions(c.u, c.J, t)[which]
        best = c.u
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo, u_lo = s, f, c.u
            if side == -1:
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi, u_hi = s, f, c.u
            if side == 1:
                f_lo *= 0.5
            side = 1
        if u_hi is not None and np.linalg.norm(u_hi - u_lo) <= opts.bp_tol:
            return 0.5 * (u_lo + u_hi), float(np.linalg.norm(u_hi - u_lo))
    width = float(np.linalg.norm(u_hi - u_lo)) if u_hi is not None else float("inf")
    return (best if best is not None else u_a), width


def _land_on_bound(problem, u, u_out, opts):
    """Correct a last point exactly onto the speed bound crossed between ``u`` and ``u_out``.

    The speed is assumed linear (a coordinate, as for the gait problem), so
    the hyperplane ``speed = bound`` is the correction plane. Returns
    ``(Correction, tangent)`` or ``None`` if it does not converge.
    """
    s0, s1 = problem.speed(u), problem.speed(u_out)
    bound = opts.speed_max if s1 > opts.speed_max else opts.speed_min
    if s1 == s0:
        return None
    u_pred = u + (bound - s0) / (s1 - s0) * (u_out - u)
    grad = problem.speed_gradient(u_pred)
    c = correct(problem.evaluate, u_pred, grad, opts.tol, opts.max_iterations, problem.project)
    if not c.converged:
        return None
    t = _orient(problem.tangent(c.u, c.J), c.u - u)
    return c, t


def continuation(problem: Problem, u0, direction, options: ContinuationOptions | None = None, progress=None) -> Branch:
    """Continue the solution curve of ``problem`` from ``u0``.

    Parameters
    ----------
    problem : Problem
    u0 : array_like
        A point on (or near: it is corrected first) the curve.
    direction : array_like
        The branch is followed in the sense of the tangent that has a
        positive dot product with ``direction``.
    options : ContinuationOptions, optional
    progress : callable, optional
        Called as ``progress(branch_length, speed)`` after each accepted point.

    Returns
    -------
    Branch

    Raises
    ------
    RuntimeError
        If ``u0`` cannot be corrected onto the curve.
    """
    opts = options or ContinuationOptions()
    problem.reset()
    c = correct(problem.evaluate, np.asarray(u0, float), None, opts.tol, opts.max_iterations, problem.project)
    if not c.converged:
        raise RuntimeError(
            f"continuation: the starting point does not converge ({c.reason}, max|R| = {c.residual:.2e} "
            f"after {c.iterations} iterations)"
        )
    u, J = c.u, c.J
    t = _orient(problem.tangent(u, J), np.asarray(direction, float))
    pts, tans, labels, res, tests = [u], [t], [problem.label(u)], [c.residual], [problem.test_functions(u, J, t)]
    special = []
    ds = opts.step
    steps = 0
    end_reason = None
    last_speed_step = None
    while end_reason is None:
        if len(pts) >= opts.max_points:
            end_reason = "max_points"
            break
        u_pred = u + ds * t
        c = correct(problem.evaluate, u_pred, t, opts.tol, opts.max_iterations, problem.project)
        if not c.converged or (c.u - u) @ t <= 0:
            ds *= opts.shrink
            if ds < opts.step_min:
                end_reason = f"step below step_min ({c.reason})"
            continue
        u_new, J_new = c.u, c.J
        t_new = _orient(problem.tangent(u_new, J_new), u_new - u)
        tau_new = problem.test_functions(u_new, J_new, t_new)
        steps += 1
        i_prev = len(pts) - 1
        # branch points: sign changes of the test functions
        if opts.detect_bp and steps > opts.skip_start:
            for k in np.flatnonzero(np.sign(tau_new) != np.sign(tests[-1])):
                u_bp, width = locate_branch_point(problem, u, t, ds, int(k), tests[-1][k], tau_new[k], opts)
                special.append(
                    SpecialPoint("bp", i_prev, u_bp, problem.embed(u_bp), {"test": problem.test_names[k], "du": width})
                )
        # folds: the speed turns back (steps that leave the speed unchanged, to rounding, do not count)
        dspeed = problem.speed(u_new) - problem.speed(u)
        if abs(dspeed) > 1e-8 * ds:
            if last_speed_step is not None and np.sign(dspeed) != np.sign(last_speed_step):
                special.append(SpecialPoint("fold", i_prev, u.copy(), problem.embed(u), {}))
            last_speed_step = dspeed
        if not opts.speed_min <= problem.speed(u_new) <= opts.speed_max:
            end_reason = "speed bound"
            last = _land_on_bound(problem, u, u_new, opts)
            if last is not None:
                c, t_last = last
                pts.append(c.u)
                tans.append(t_last)
                labels.append(problem.label(c.u))
                res.append(c.residual)
                tests.append(problem.test_functions(c.u, c.J, t_last))
                u = c.u
            break
        u, t, J = u_new, t_new, J_new
        pts.append(u)
        tans.append(t)
        labels.append(problem.label(u))
        res.append(c.residual)
        tests.append(tau_new)
        if progress is not None:
            progress(len(pts), problem.speed(u))
        if opts.stop_at_bp and any(s.kind == "bp" for s in special):
            end_reason = "branch point"
            break
        reason = problem.stop(u, labels[-1], labels)
        if reason:
            end_reason = reason
            break
        if c.iterations <= opts.fast_iterations:
            ds = min(ds * opts.grow, opts.step_max)
    special.append(SpecialPoint("end", len(pts) - 1, u.copy(), problem.embed(u), {"reason": end_reason}))
    return Branch(
        points=np.array([problem.embed(p) for p in pts]),
        coords=np.array(pts),
        tangents=np.array(tans),
        labels=labels,
        residuals=np.array(res),
        tests=np.array(tests).reshape(len(pts), -1),
        special_points=special,
    )


__all__ = ["Branch", "ContinuationOptions", "Problem", "SpecialPoint", "continuation", "locate_branch_point"]
