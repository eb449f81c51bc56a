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
    mult = np.linalg.eigvals(return_map_jacobian(z, params))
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


def stability_changes(points, multipliers, tol: float = 1e-9) -> list:
    """Where multipliers cross the unit circle between consecutive points of a branch.

    Parameters
    ----------
    points : ndarray (n, 22)
        Gaits in branch order.
    multipliers : ndarray (n, 12)
        Their multipliers (:func:`floquet`).

    Returns
    -------
    list of dict
        One entry per crossing: ``"kind"`` (``"+1"``: a real multiplier
        through +1, ``"-1"``: through -1, period doubling; ``"complex"``: a
        complex pair, torus), ``"index"`` (the point before the crossing),
        ``"dx"`` (apex speed, linearly interpolated where the crossing
        multiplier's modulus is 1) and ``"z"`` (the interpolated gait, a
        first estimate to correct).
    """
    out = []
    for k in range(len(points) - 1):
        a, b = nontrivial(multipliers[k]), nontrivial(multipliers[k + 1])
        outside_a = np.abs(a) > 1 + tol
        outside_b = np.abs(b) > 1 + tol
        if outside_a.sum() == outside_b.sum():
            continue
        # the multiplier of b closest to the unit circle, matched to its counterpart in a
        j = int(np.argmin(np.abs(np.abs(b) - 1)))
        mb = b[j]
        ma = a[int(np.argmin(np.abs(a - mb)))]
        if abs(mb.imag) > 1e-8:
            kind = "complex"
        else:
            kind = "+1" if mb.real > 0 else "-1"
        fa, fb = abs(ma) - 1, abs(mb) - 1
        s = fa / (fa - fb) if fa != fb else 0.5
        s = float(np.clip(s, 0.0, 1.0))
        z = (1 - s) * points[k] + s * points[k + 1]
        out.append({"kind": kind, "index": k, "dx": float(z[0]), "z": z})
    return out


__all__ = [
    "SECTION",
    "floquet",
    "is_stable",
    "nontrivial",
    "return_map",
    "return_map_jacobian",
    "stability_changes",
]
