"""Corrector: Newton's method with the pseudo-arclength condition.

A family of gaits is a curve: the 22 equations have rank 21 on solutions
(energy conservation makes one of them redundant). A predicted point
``u_pred`` is corrected onto the curve in the hyperplane through it that is
orthogonal to the tangent ``t`` (the pseudo-arclength condition, the
linearisation of the paper's eq. (8b)):

    F(u) = 0,        t . (u - u_pred) = 0.

Each Newton step solves the bordered system ``[J; t^T] du = -[F; t.(u - u_pred)]``
by least squares. With ``m`` equations of rank ``m - 1`` (the redundant one)
and ``m`` unknowns, the bordered matrix has ``m + 1`` rows and full column
rank near a regular point, so the least-squares solution is the exact
Newton step of the consistent system and the redundant row costs nothing.
The same code handles ``m = n - 1`` equations without redundancy (the small
test problems).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Converged means ``max |F| <= TOL``.
TOL = 1e-10
#: A point is never accepted above this residual, whatever the options say.
ACCEPT_MAX = 1e-9


@dataclass(frozen=True)
class Correction:
    """Result of :func:`correct`.

    Attributes
    ----------
    u : ndarray
        Last iterate.
    converged : bool
        ``max |F(u)| <= tol``.
    iterations : int
        Newton steps taken.
    residual : float
        ``max |F(u)|`` at ``u``.
    reason : str
        ``"converged"`` or why it stopped (``"diverged"``, ``"max_iter"``,
        ``"not finite"``).
    F, J : ndarray
        Residual and Jacobian at ``u`` (reused by the continuation).
    context : object
        The third item ``evaluate`` returned at ``u``, if it returns three
        (:meth:`~quadgait.engine.core.Problem.evaluation`), else ``None``.
    """

    u: np.ndarray
    converged: bool
    iterations: int
    residual: float
    reason: str
    F: np.ndarray
    J: np.ndarray
    context: object = None


def _evaluated(value):
    """``(F, J, context)`` from what an ``evaluate`` returned: ``(F, J)`` or ``(F, J, context)``."""
    return (value[0], value[1], value[2] if len(value) > 2 else None)


def correct(
    evaluate,
    u_pred: np.ndarray,
    tangent: np.ndarray | None,
    tol: float = TOL,
    max_iter: int = 8,
    project=None,
) -> Correction:
    """Newton corrector with the pseudo-arclength condition.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(u) -> (F, J)``: residual (m,) and Jacobian (m, n); or
        ``(F, J, context)``, the context kept in the result
        (:attr:`Correction.context`).
    u_pred : ndarray, shape (n,)
        Predicted point.
    tangent : ndarray, shape (n,) or None
        Unit tangent defining the correction hyperplane; ``None`` means a
        plain least-squares (Gauss-Newton) correction, as for a first point.
    tol : float
        Convergence threshold on ``max |F|`` (at most :data:`ACCEPT_MAX`).
    max_iter : int
        Newton steps allowed.
    project : callable, optional
        Applied to each iterate (e.g. onto a symmetry subspace).

    Returns
    -------
    Correction
    """
    if not 0 < tol <= ACCEPT_MAX:
        raise ValueError(f"tol must be in (0, {ACCEPT_MAX}], got {tol!r}")
    u = np.array(u_pred, dtype=float)
    F, J, ctx = _evaluated(evaluate(u))
    r = float(np.abs(F).max())
    r0 = r
    for it in range(max_iter + 1):
        if not np.isfinite(r):
            return Correction(u, False, it, r, "not finite", F, J, ctx)
        if r <= tol:
            return Correction(u, True, it, r, "converged", F, J, ctx)
        if it == max_iter:
            break
        if tangent is None:
            A, b = J, -F
        else:
            A = np.vstack([J, tangent])
            b = -np.append(F, tangent @ (u - u_pred))
        du = np.linalg.lstsq(A, b, rcond=None)[0]
        u = u + du
        if project is not None:
            u = project(u)
        F, J, ctx = _evaluated(evaluate(u))
        r = float(np.abs(F).max())
        if not np.isfinite(r) or r > 1e3 * max(r0, 1e-3):
            return Correction(u, False, it + 1, r, "diverged", F, J, ctx)
    return Correction(u, False, max_iter, r, "max_iter", F, J, ctx)


def null_vector(J: np.ndarray) -> np.ndarray:
    """Unit vector spanning the (numerical) null space of ``J`` (m, n) along the curve.

    For ``m = n`` with one redundant row, or ``m = n - 1``, it is the right
    singular vector of the smallest singular value.
    """
    _, _, vt = np.linalg.svd(J)
    return vt[-1].copy()


@dataclass
class Bracket:
    """State and result of :func:`secant_search`.

    Attributes
    ----------
    lo, hi : float
        The bracket of the sign change.
    lo_point, hi_point : object
        What the evaluation returned at ``lo`` and ``hi`` (``None`` if that
        end was never evaluated).
    last : object
        What the last successful evaluation returned.
    converged : bool
        The stopping rule was met.
    failed : bool
        An evaluation failed (the search stopped there).
    """

    lo: float
    hi: float
    lo_point: object = None
    hi_point: object = None
    last: object = None
    converged: bool = False
    failed: bool = False


def secant_search(f, lo, hi, f_lo, f_hi, done, guard=0.05, lo_point=None, retry_midpoint=False, max_iter=60, width=0.0):
    """Safeguarded secant (Illinois) search for the sign change of a scalar function on ``[lo, hi]``.

    The next point is the secant root of the bracket; it falls back to the
    midpoint when that root is outside the bracket or closer than ``guard``
    times its width to one end. After two steps on the same side, the value
    kept at the other end is halved (the Illinois rule), so the bracket
    shrinks from both sides. With ``width > 0`` (the bracket width the
    caller's ``done`` asks for), a secant root within ``4 * width`` of an end
    is moved by ``0.45 * width`` away from that end instead: the secant root
    is then accurate, so the step lands just across the root and the next
    one closes the bracket (the guard alone would bisect, one halving per
    evaluation). After such a step the next one follows the guard rule, so
    a poor secant root cannot creep.

    Parameters
    ----------
    f : callable
        ``f(s) -> (value, point)``, or ``None`` where it cannot be
        evaluated; ``point`` is whatever the caller wants back (a corrected
        gait, for example).
    lo, hi : float
        The bracket.
    f_lo, f_hi : float
        Values at its ends, of opposite signs.
    done : callable
        ``done(bracket, value) -> bool``, checked after each evaluation.
    guard : float
        Safeguard fraction (see above).
    lo_point : object, optional
        The point already known at ``lo``.
    retry_midpoint : bool
        After a failed evaluation, try the midpoint once before giving up.
    max_iter : int
        Evaluations allowed.
    width : float
        Bracket width wanted, for the step across a root near an end (see above; 0 turns it off).

    Returns
    -------
    Bracket
    """
    b = Bracket(lo, hi, lo_point=lo_point)
    side, across = 0, False
    for _ in range(max_iter):
        s = b.hi - f_hi * (b.hi - b.lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (b.lo + b.hi)
        inside = b.lo < s < b.hi
        gap = min(s - b.lo, b.hi - s) if inside else 0.0
        near = inside and b.hi - b.lo > width > 0 and gap < 4.0 * width
        across = near and not across
        if across:  # a step of 0.45 * width from the secant root, away from the end it is near
            s += 0.45 * width if s - b.lo < b.hi - s else -0.45 * width
        elif not inside or gap < guard * (b.hi - b.lo):
            s = 0.5 * (b.lo + b.hi)
        r = f(s)
        if r is None and retry_midpoint:
            s = 0.5 * (b.lo + b.hi)
            r = f(s)
        if r is None:
            b.failed = True
            return b
        value, point = r
        b.last = point
        if np.sign(value) == np.sign(f_lo):
            b.lo, f_lo, b.lo_point = s, value, point
            if side == -1:
                f_hi *= 0.5
            side = -1
        else:
            b.hi, f_hi, b.hi_point = s, value, point
            if side == 1:
                f_lo *= 0.5
            side = 1
        if done(b, value):
            b.converged = True
            return b
    return b


__all__ = ["ACCEPT_MAX", "TOL", "Bracket", "Correction", "correct", "null_vector", "secant_search"]
