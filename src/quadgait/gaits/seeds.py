"""First solutions: hopping in place (closed form) and a pronking gait found from it."""

from __future__ import annotations

import math

import numpy as np

from .._checks import finite_float, positive_int
from ..engine.corrector import correct
from ..engine.errors import ContinuationError
from ..model.layout import DX, LIFTOFF, PERIOD, TOUCHDOWN, Y, check_z
from ..model.params import as_params, is_balanced
from ..stride.orbit import residual_and_jacobian
from .families import classify
from .problems import gait_options


def hopping_period(apex_height: float = 1.2, params=None) -> tuple[float, float, float]:
    """Closed-form timing of hopping in place: ``(t_fall, t_stance, T)``.

    All legs are vertical and land together at ``y = l0``. Flight is a free
    fall from the apex; in stance the four springs (total stiffness ``4k``)
    act as one harmonic oscillator of frequency ``w = sqrt(4k/M)`` about
    ``y_e = l0 - M g/(4k)``. With ``delta = l0 - y_e`` and touchdown speed
    ``v = sqrt(2 g (y0 - l0))``, the stance lasts ``2 (pi - atan2(v/w, delta))/w``.
    Units ``M = g = 1``.
    """
    p = as_params(params)
    h = finite_float("apex_height", apex_height) - p.l0
    if not h > 0:
        raise ValueError(f"apex_height must exceed the leg length l0 = {p.l0}, got {apex_height!r}")
    k_total = sum(p.leg_stiffness())
    w = math.sqrt(k_total)
    delta = 1.0 / k_total
    v = math.sqrt(2.0 * h)
    t_fall = math.sqrt(2.0 * h)
    t_stance = 2.0 * (math.pi - math.atan2(v / w, delta)) / w
    return t_fall, t_stance, 2.0 * t_fall + t_stance


def hopping_in_place(apex_height: float = 1.2, params=None) -> np.ndarray:
    """The hopping-in-place solution ``Z`` (pronking at zero speed) with the given apex height.

    Requires a torso that does not pitch when all legs push equally:
    ``lb * kr == 1 - lb`` (true for the defaults), otherwise hopping in
    place is not a solution and ``ValueError`` is raised.
    """
    p = as_params(params)
    if not is_balanced(p):
        raise ValueError(
            "hopping in place needs balanced pitch torques, lb*k_hind == (1-lb)*k_front "
            f"(lb*kr == 1-lb); got lb={p.lb}, kr={p.kr}"
        )
    t_fall, t_stance, T = hopping_period(apex_height, p)
    z = np.zeros(22)
    z[Y] = apex_height
    z[TOUCHDOWN] = t_fall
    z[LIFTOFF] = t_fall + t_stance
    z[PERIOD] = T
    return z


#: Most times :func:`find_pronking` halves a speed increment whose correction failed.
MAX_HALVINGS = 12


def find_pronking(dx: float = 1.0, params=None, z0=None, steps: int = 4) -> np.ndarray:
    """A pronking solution at apex speed ``dx``, from hopping in place.

    The target speed is stepped from the starting point in ``steps`` equal
    increments; at each the package's corrector
    (:func:`quadgait.engine.corrector.correct`, Gauss-Newton with the
    options of a gait continuation, :func:`quadgait.gaits.problems.gait_options`)
    solves the 22 equations plus ``Z[0] - target = 0`` (the 23rd equation
    fixes where on the one-parameter family to land) with the exact
    Jacobian of :func:`quadgait.jacobian`. An increment whose correction
    fails is halved (at most :data:`MAX_HALVINGS` times in all).
    Continuation proper is in the atlas.

    Raises
    ------
    ValueError
        If ``dx`` is not a finite number or ``steps`` not a positive integer.
    ContinuationError
        If the corrector does not reach ``max |R| <= 1e-10`` within the
        halvings, or lands on a gait that is not pronking (at high speeds
        the corrector can slide onto a bound).
    """
    dx = finite_float("dx", dx)
    steps = positive_int("steps", steps)
    p = as_params(params)
    z = hopping_in_place(params=p) if z0 is None else check_z(z0).copy()
    targets = list(np.linspace(z[DX], dx, steps + 1)[1:])
    halvings = 0
    while targets:
        c = _at_speed(p, z, targets[0])
        if c is not None:
            z = c.u
            targets.pop(0)
            continue
        halvings += 1
        if halvings > MAX_HALVINGS:
            raise ContinuationError(
                f"pronking corrector failed on the way to dx = {dx:g}: no convergence from apex speed "
                f"{z[DX]:.4g} after {MAX_HALVINGS} halvings of the speed step"
            )
        targets.insert(0, 0.5 * (z[DX] + targets[0]))
    label = classify(z, check=False)  # converged: max |R| <= the corrector's tolerance
    if label != "PF":
        raise ContinuationError(
            f"the corrector reached a {label} gait at dx = {dx:g}, not pronking (try more steps, or a z0 nearer dx)"
        )
    return z


def _at_speed(p, z, target):
    """The :class:`~quadgait.engine.corrector.Correction` of ``z`` moved to apex speed ``target``, onto the
    22 equations and ``Z[0] = target``; ``None`` if it does not converge or leaves the strides the model accepts."""
    opts = gait_options()

    def evaluate(u):
        R, J = residual_and_jacobian(u, p)
        row = np.zeros((1, 22))
        row[0, DX] = 1.0
        return np.append(R, u[DX] - target), np.vstack([J, row])

    u = z.copy()
    u[DX] = target
    try:
        c = correct(evaluate, u, None, opts.tol, opts.max_iterations)
    except ValueError:  # a Newton step reached a Z that is not a stride (T <= 0, y <= 0, ...)
        return None
    return c if c.converged else None


__all__ = ["MAX_HALVINGS", "find_pronking", "hopping_in_place", "hopping_period"]
