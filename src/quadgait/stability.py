"""Floquet multipliers of a gait: the linearised apex-to-apex return map.

The return map takes the state at one apex (the Poincare section ``dy = 0``,
crossed from above) to the state at the next, with the touchdowns and
lift-offs found from the motion: a touchdown when a swinging foot reaches
the ground, a lift-off when a stance leg is back at rest length (its foot at
ground height, spring force zero), the next apex when ``dy`` returns to 0.
Those are exactly the event conditions ``R[13:22]`` of the periodic-orbit
problem, so at a gait the map's Jacobian follows from the exact Jacobian of
:func:`quadgait.jacobian`:

with ``Z = (s0, tau)`` (13 apex states, 9 event times and ``T``) and

``J = [[A - I, B], [C, D]]``, ``A = ds(T)/ds0``, ``B = ds(T)/dtau``,
``C = dE/ds0``, ``D = dE/dtau`` (``E`` the 9 event conditions),

the implicit-function theorem gives ``dtau/ds0 = -D^{-1} C`` and the map's
Jacobian ``M = A - B D^{-1} C``. The Jacobian already contains the
variational equations, the jump of the sensitivities at every touchdown and
the derivatives with respect to the event times, so eliminating the event
times is the saltation-matrix construction written in one step. Restricted
to the section (the ``dy`` row and column removed), ``M`` is 12 x 12 and its
eigenvalues are the multipliers. One of them is 1: the direction along the
family (energy is conserved, so a perturbation of energy neither grows nor
decays).
"""

from __future__ import annotations

import numpy as np

from .params import as_params
from .stride import check_z, residual, residual_and_jacobian

#: Apex-state entries of ``Z`` on the section (``dy``, entry 2, is fixed at 0 there).
SECTION = (0, 1, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12)
_S0 = list(range(13))
_TAU = list(range(13, 22))


def return_map_jacobian(z, params=None) -> np.ndarray:
    """Jacobian (12, 12) of the apex-to-apex return map on the section, at the gait ``z``.

    Rows and columns in the order of :data:`SECTION` (``dx, y, phi, dphi``
    and the four legs' angles and rates).
    """
    z = check_z(z)
    _, J = residual_and_jacobian(z, as_params(params))
    return _map_jacobian(J)


def _map_jacobian(J) -> np.ndarray:
    """The return-map Jacobian on the section from the full Jacobian (22, 22) of the gait equations."""
    A = J[:13][:, _S0] + np.eye(13)
    B = J[:13][:, _TAU]
    C = J[13:][:, _S0]
    D = J[13:][:, _TAU]
    M = A - B @ np.linalg.solve(D, C)
    idx = list(SECTION)
    return M[np.ix_(idx, idx)]


def floquet(z, params=None) -> np.ndarray:
    """Floquet multipliers of the gait ``z`` (complex, shape (12,), sorted by decreasing modulus).

    One multiplier is 1 up to rounding (the family direction); the gait is
    stable if all others lie inside the unit circle (:func:`is_stable`).
    """
    return _multipliers(return_map_jacobian(z, params))


def _multipliers(M) -> np.ndarray:
    mult = np.linalg.eigvals(M)
    return mult[np.argsort(-np.abs(mult), kind="stable")]


def nontrivial(multipliers) -> np.ndarray:
    """The multipliers without the one closest to 1 (the family direction)."""
    m = np.asarray(multipliers)
    return np.delete(m, int(np.argmin(np.abs(m - 1.0))))


def is_stable(multipliers, tol: float = 1e-9) -> bool:
    """Whether all non-trivial multipliers lie strictly inside the unit circle (by ``tol``)."""
    return bool(np.all(np.abs(nontrivial(multipliers)) < 1.0 - tol))


def return_map(state, z_ref, params=None, tol: float = 1e-12, max_iter: int = 20):
    """The apex-to-apex return map near the gait ``z_ref``, with the events found from the motion.

    ``state`` holds the 12 section coordinates (:data:`SECTION`). The event
    times and the time of the next apex are found by Newton's method on the
    event conditions ``R[13:22]`` (foot at the ground at each touchdown and
    lift-off, ``dy = 0`` at the end), starting from those of ``z_ref``; the
    returned state is the apex state at that time. Meant for small
    perturbations of a gait (it keeps the gait's order of events), for
    example to check :func:`return_map_jacobian` by differences.
    """
    p = as_params(params)
    z = check_z(z_ref).copy()
    z[list(SECTION)] = state
    z[2] = 0.0
    for _ in range(max_iter):
        R, J = residual_and_jacobian(z, p)
        E = R[13:]
        if np.abs(E).max() <= tol:
            break
        z[_TAU] -= np.linalg.solve(J[13:][:, _TAU], E)
    else:
        raise RuntimeError(f"return_map: event conditions not met (max |E| = {np.abs(E).max():.1e})")
    R = residual(z, p)
    end = R[:13] + z[:13]  # the state at the next apex
    return end[list(SECTION)]


def replay_map(state, z_ref, params=None) -> np.ndarray:
    """The apex-to-apex return map computed by the event-driven replay (:func:`quadgait.replay`).

    ``state`` holds the 12 section coordinates (:data:`SECTION`); ``z_ref``
    supplies which legs are on the ground at the apex. One stride is
    replayed with the ``"one-touchdown"`` rule, every event found by root
    finding; the result is the section state at the next apex. This is the
    map whose linearisation :func:`floquet` computes; the tests compare the
    two by central differences.
    """
    from .dynamics import ZIDX
    from .replay import replay

    z = check_z(z_ref).copy()
    z[list(SECTION)] = state
    z[2] = 0.0
    traj = replay(z, params, strides=1, rule="one-touchdown")
    end = traj.state[-1][list(ZIDX)]
    return end[list(SECTION)]


def difference_jacobian(f, s0, h: float = 1e-5) -> np.ndarray:
    """Central differences ``(f(s0 + h e_j) - f(s0 - h e_j)) / 2h`` of a map of the section, column by column."""
    s0 = np.asarray(s0, dtype=float)
    cols = []
    for j in range(len(s0)):
        e = np.zeros(len(s0))
        e[j] = h
        cols.append((np.asarray(f(s0 + e)) - np.asarray(f(s0 - e))) / (2 * h))
    return np.array(cols).T


def replay_map_jacobian(z, params=None, h: float = 1e-5) -> np.ndarray:
    """The return-map Jacobian by central differences of :func:`replay_map` (slow: a check of :func:`floquet`)."""
    z = check_z(z)
    return difference_jacobian(lambda s: replay_map(s, z, params), z[list(SECTION)], h)


def stability_changes(points, multipliers, tol: float = 1e-9, params=None, symmetry: str | None = None) -> list:
    """Where multipliers cross the unit circle between consecutive points of a branch.

    Parameters
    ----------
    points : ndarray (n, 22)
        Gaits in branch order.
    multipliers : ndarray (n, 12)
        Their multipliers (:func:`floquet`).
    tol : float
        A multiplier counts as outside the unit circle when ``|mu| > 1 + tol``.
    params : Params, optional
        The body (needed to locate the changes).
    symmetry : str, optional
        The branch's symmetry group (:data:`quadgait.branching.SYMMETRIES`).
        When given, every change is located on the branch
        (:func:`locate_change`); otherwise it is interpolated linearly.

    Returns
    -------
    list of dict
        One entry per crossing: ``"kind"`` (``"+1"``: a real multiplier
        through +1, ``"-1"``: through -1, period doubling; ``"complex"``: a
        complex pair, torus), ``"index"`` (the point before the crossing),
        ``"dx"`` (apex speed where the crossing multiplier's modulus is 1),
        ``"z"`` (the gait there), ``"mu"`` (that multiplier) and
        ``"located"`` (``True`` if corrected onto the branch, with
        ``"width"`` the final bracket in arclength).
    """
    out = []
    for k in range(len(points) - 1):
        a, b = nontrivial(multipliers[k]), nontrivial(multipliers[k + 1])
        outside_a = np.abs(a) > 1 + tol
        outside_b = np.abs(b) > 1 + tol
        if outside_a.sum() == outside_b.sum():
            continue
        # match each multiplier of b to the nearest unmatched one of a; the crossing one changes sides
        free = list(range(len(a)))
        flips = []
        for j in np.argsort(np.abs(np.abs(b) - 1)):
            i = min(free, key=lambda i: abs(a[i] - b[j]))
            free.remove(i)
            if outside_a[i] != outside_b[j]:
                flips.append((abs(abs(b[j]) - 1), i, j))
        if not flips:
            continue
        _, i, j = min(flips)
        ma, mb = a[i], b[j]
        if abs(mb.imag) > 1e-8 or abs(ma.imag) > 1e-8:
            kind = "complex"
        else:
            kind = "+1" if mb.real > 0 else "-1"
        fa, fb = abs(ma) - 1, abs(mb) - 1
        s = fa / (fa - fb) if fa != fb else 0.5
        s = float(np.clip(s, 0.0, 1.0))
        z = (1 - s) * points[k] + s * points[k + 1]
        change = {"kind": kind, "index": k, "dx": float(z[0]), "z": z, "mu": complex(mb), "located": False}
        if symmetry is not None:
            change = locate_change(change, points[k], points[k + 1], ma, params, symmetry)
        out.append(change)
    return out


def locate_change(change: dict, z_a, z_b, mu_a, params=None, symmetry: str = "both", tol: float = 1e-6) -> dict:
    """Locate a stability change between the gaits ``z_a`` and ``z_b`` of one branch.

    Points between them are ``(1 - s) z_a + s z_b`` corrected onto the
    branch (inside ``Fix(G)`` of ``symmetry``) in the hyperplane orthogonal
    to the chord. The multiplier that crosses is followed from ``mu_a`` (the
    nearest one at each new point) and ``s`` is narrowed by a safeguarded
    secant (Illinois) search on ``|mu| - 1`` until the bracket is below
    ``tol`` in ``s``. Returns ``change`` updated with the located ``"z"``,
    ``"dx"``, ``"mu"``, ``"located": True`` and ``"width"``; if a point cannot
    be corrected, ``change`` is returned as it was.
    """
    from .branching import GaitProblem
    from .solve import correct

    p = as_params(params)
    prob = GaitProblem(p, symmetry)
    ua, ub = prob.reduce(z_a), prob.reduce(z_b)
    chord = ub - ua
    length = float(np.linalg.norm(chord))
    t = chord / length

    def at(s, prev):
        c = correct(prob.evaluate, ua + s * chord, t, 1e-10, 8, prob.project)
        if not c.converged:
            return None
        z = prob.embed(c.u)
        _, J = prob.full(c.u)  # evaluated (and kept) by the corrector's last step
        m = nontrivial(_multipliers(_map_jacobian(J)))
        mu = m[int(np.argmin(np.abs(m - prev)))]
        return z, mu, abs(mu) - 1.0

    lo, hi = 0.0, 1.0
    f_lo = abs(mu_a) - 1.0
    first = at(1.0, change["mu"])
    if first is None:
        return change
    f_hi = first[2]
    if np.sign(f_lo) == np.sign(f_hi):
        return change
    best, prev, side = first, change["mu"], 0
    for _ in range(60):
        s = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
        if not lo < s < hi or min(s - lo, hi - s) < 0.02 * (hi - lo):
            s = 0.5 * (lo + hi)
        r = at(s, prev)
        if r is None:
            return change
        best, prev = r, r[1]
        if np.sign(r[2]) == np.sign(f_lo):
            lo, f_lo = s, r[2]
            if side == -1:
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi = s, r[2]
            if side == 1:
                f_lo *= 0.5
            side = 1
        if hi - lo <= tol or abs(r[2]) < 1e-9:
            break
    z, mu, _ = best
    return {**change, "z": z, "dx": float(z[0]), "mu": complex(mu), "located": True, "width": (hi - lo) * length}


__all__ = [
    "SECTION",
    "floquet",
    "is_stable",
    "locate_change",
    "nontrivial",
    "return_map",
    "return_map_jacobian",
    "replay_map",
    "replay_map_jacobian",
    "difference_jacobian",
    "stability_changes",
]
