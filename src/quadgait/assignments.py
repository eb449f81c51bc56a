"""Checkers for the course assignments of the book's chapter 11.

Each ``check_*`` function takes a student's named result, computes the
reference with the package, and returns a short confirmation, or raises
``AssertionError`` with a message that says what is wrong (and, where it
helps, in which direction). Teachers can also run the checks from
``tests/assignments/``.

>>> import quadgait.assignments as qa
>>> qa.check_hopping_period(1.839110, apex_height=1.2)
'correct: T = 1.839110 for apex height 1.2'
"""

from __future__ import annotations

import numpy as np

from ._checks import finite_float, positive_float
from .atlasfile import cached_atlas
from .branching import first_pronking_branch_point
from .errors import ContinuationError
from .gaits import classify, footfall
from .ground import clearance
from .layout import DPHI, DX, DY, PERIOD, TOUCHDOWN, Y
from .params import Params, balanced_kr
from .problems import GaitProblem
from .seeds import find_pronking, hopping_in_place, hopping_period
from .solve import correct


def _close(name, got, want, rtol, hint=""):
    try:
        got = float(got)
    except (TypeError, ValueError):
        raise AssertionError(f"{name}: expected a number, got {got!r}") from None
    if not np.isfinite(got):
        raise AssertionError(f"{name}: expected a finite number, got {got!r}")
    if abs(got - want) > rtol * max(1.0, abs(want)):
        side = "too large" if got > want else "too small"
        raise AssertionError(f"{name}: {got:.6g} is {side} (off by more than {rtol:g} relative). {hint}".strip())


def check_hopping_period(T, apex_height: float = 1.3) -> str:
    """Assignment 1: the period of hopping in place from the closed form (free fall plus a half spring oscillation)."""
    t_fall, t_stance, want = hopping_period(apex_height)
    _close(
        "T",
        T,
        want,
        1e-6,
        f"Hint: the flight takes 2*sqrt(2(h - l0)/g) = {2 * t_fall:.4f}; is your stance time right? "
        "The four legs act together with stiffness 4k, about the equilibrium l0 - Mg/4k.",
    )
    return f"correct: T = {float(T):.6f} for apex height {apex_height:g}"


def check_stance_time(t_stance, apex_height: float = 1.3) -> str:
    """Assignment 1b: the stance time of hopping in place."""
    want = hopping_period(apex_height)[1]
    _close("t_stance", t_stance, want, 1e-6, "Hint: the stance is more than half an oscillation, because of gravity.")
    return f"correct: t_stance = {float(t_stance):.6f}"


def check_pronking_energy(E, dx: float = 2.0) -> str:
    """Assignment 2: the total energy of the pronking gait at apex speed ``dx``."""
    z = find_pronking(dx)
    want = 0.5 * (z[DX] ** 2 + z[DY] ** 2) + 0.5 * Params().J * z[DPHI] ** 2 + z[Y]
    _close("E", E, want, 1e-8, "Hint: at the apex all legs are in the air, so no spring stores energy.")
    return f"correct: E = {float(E):.8f}"


def check_classifier(classify_fn) -> str:
    """Assignment 3: a student's gait classifier, tested on hand-built footfall patterns for every label."""
    base = hopping_in_place(1.2)
    cases = []
    for shift_lf, shift_rf, shift_rh, dphi in (
        (0, 0, 0, 0.0),
        (0.1, 0.1, 0, 0.2),
        (0.1, 0.1, 0, -0.2),
        (0.1, 0.15, 0, 0.2),
        (0.1, 0.15, 0, -0.2),
        (0.1, 0.1, 0.05, 0.2),
        (0.1, 0.1, 0.05, -0.2),
        (0.1, 0.15, 0.03, 0.1),
        (0.1, 0.15, 0.03, -0.1),
    ):
        z = base.copy()
        z[TOUCHDOWN[1]] += shift_lf
        z[TOUCHDOWN[3]] += shift_rf
        z[TOUCHDOWN[2]] += shift_rh
        z[DPHI] = dphi
        cases.append(z)
    # touchdowns equal modulo T count as simultaneous
    wrapped = base.copy()
    wrapped[TOUCHDOWN[2]] += base[PERIOD]
    cases.append(wrapped)
    for z in cases:
        want = classify(z, check=False)  # footfall patterns, not gaits
        got = classify_fn(z)
        if got != want:
            td = np.round(np.mod(z[TOUCHDOWN], z[PERIOD]), 4)
            raise AssertionError(
                f"touchdowns (LH, LF, RH, RF) = {td}, dphi = {z[DPHI]:+.2f}: expected {want!r}, got {got!r}"
            )
    return f"correct on all {len(cases)} footfall patterns"


def check_duty_factor(duty, label: str = "BG", dx: float = 6.0, atlas=None) -> str:
    """Assignment 4: the duty factor of the hind legs of a family's gait closest to apex speed ``dx``."""
    z = (atlas or cached_atlas()).point(label, dx)
    want = footfall(z)["duty"][0]
    _close("duty", duty, want, 1e-6, "Hint: (lift-off - touchdown) modulo T, divided by T.")
    return f"correct: duty factor {float(duty):.6f} for {label} at dx = {z[DX]:.4f}"


def check_fold_speed(speed, atlas=None) -> str:
    """Assignment 5: the apex speed of the fold of the HG family (where it turns back in speed)."""
    hg = (atlas or cached_atlas()).families["HG"]
    want = hg[:, DX].min()
    _close("fold speed", speed, want, 2e-2, "Hint: the fold is where the apex speed along the family is smallest.")
    return f"correct: the HG fold is near dx = {want:.3f}"


def check_junction_a(speed, J: float = 2.0) -> str:
    """Assignment 6: the apex speed of the first junction on pronking for torso inertia ``J``."""
    want = first_pronking_branch_point(Params(J=J), start=3.0, p_max=8.0)
    _close("junction A", speed, want, 1e-5, "Hint: locate the first sign change of a test function along pronking.")
    return f"correct: junction A at dx = {want:.5f} for J = {J:g}"


def check_balanced_kr(kr, lb: float = 0.45) -> str:
    """Assignment 9: the stiffness ratio for which hopping in place exists with the COM at ``lb``."""
    want = balanced_kr(lb)
    _close(
        "kr",
        kr,
        want,
        1e-9,
        "Hint: in place, the hind and front torques about the COM must cancel: lb*k_hind = (1-lb)*k_front.",
    )
    return f"correct: kr = {want:.6f} balances the pitch torques for lb = {lb:g}"


def check_clearance(height, dx: float = 8.0) -> str:
    """Assignment 7: the lowest height of a swinging foot on pronking at apex speed ``dx``."""
    want = clearance(find_pronking(dx))
    _close(
        "clearance", height, want, 2e-3, "Hint: exclude the feet on the ground; a negative value is below the ground."
    )
    return f"correct: lowest swinging foot at {want:+.4f} l0"


def check_secant_points(n_points, d: float = 0.1, start: float = 1.0, stop: float = 10.0) -> str:
    """Assignment 8: points the paper's fixed secant step ``d`` needs along pronking from ``start`` to ``stop``."""
    want = reference_secant_points(d, start, stop)
    if not isinstance(n_points, (int, np.integer)) or isinstance(n_points, bool):
        raise AssertionError(f"n_points: expected an integer, got {n_points!r}")
    if abs(int(n_points) - want) > 2:
        side = "too many" if n_points > want else "too few"
        raise AssertionError(f"n_points: {n_points} is {side}; the reference needs {want} (+-2 allowed)")
    return f"correct: {int(n_points)} points (reference {want})"


#: The fixed secant step of assignment 8 gives up after this many points.
MAX_SECANT_POINTS = 5000


def reference_secant_points(d: float = 0.1, start: float = 1.0, stop: float = 10.0) -> int:
    """Points of the fixed-step secant continuation of pronking (the reference for assignment 8).

    ``d`` must be a positive step and ``start < stop`` finite apex speeds; the
    continuation gives up (``ContinuationError``) after
    :data:`MAX_SECANT_POINTS` points.
    """
    d = positive_float("d", d)
    start, stop = finite_float("start", start), finite_float("stop", stop)
    if not start < stop:
        raise ValueError(f"start must be below stop, got start = {start:g}, stop = {stop:g}")
    prob = GaitProblem(symmetry="both")
    u0 = prob.reduce(find_pronking(start))
    t = prob.forward_tangent(u0)
    u_prev, u = u0, correct(prob.evaluate, u0 + d * t, t).u
    count = 2
    while prob.parameter(u) < stop:
        if count >= MAX_SECANT_POINTS:
            raise ContinuationError(f"the fixed secant step d = {d:g} did not reach dx = {stop:g} in {count} points")
        secant = (u - u_prev) / np.linalg.norm(u - u_prev)
        c = correct(prob.evaluate, u + d * secant, secant)
        if not c.converged:
            raise ContinuationError("the fixed secant step failed")
        u_prev, u = u, c.u
        count += 1
    return count


__all__ = [
    "MAX_SECANT_POINTS",
    "check_balanced_kr",
    "check_classifier",
    "check_clearance",
    "check_duty_factor",
    "check_fold_speed",
    "check_hopping_period",
    "check_junction_a",
    "check_pronking_energy",
    "check_secant_points",
    "check_stance_time",
    "reference_secant_points",
]
