"""First solutions: hopping in place (closed form) and a pronking gait found from it."""

from __future__ import annotations

import math

import numpy as np

from .._checks import finite_float, positive_int
from ..engine.errors import ContinuationError
from ..model.layout import DX, LIFTOFF, PERIOD, TOUCHDOWN, Y, check_z
from ..model.params import as_params, is_balanced
from ..stride.orbit import jacobian, residual
from .families import classify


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


def find_pronking(dx: float = 1.0, params=None, z0=None, steps: int = 4) -> np.ndarray:
    """A pronking solution at apex speed ``dx``, from hopping in place.

    A plain corrector: ``scipy.optimize.least_squares`` on the 22 equations
    plus ``Z[0] - target = 0`` (the 23rd equation fixes where on the
    one-parameter family to land), stepping the target speed from the
    starting point in ``steps`` equal increments. The Jacobian is the exact
    one of :func:`quadgait.jacobian`. Continuation proper is in the atlas.

    This is the one place that does not use the package's corrector
    (:func:`quadgait.engine.corrector.correct`): hopping in place is not on
    the pronking family, and each step jumps onto it. Pronking at a given
    speed is not unique, and where the jump lands depends on the method:
    from the same start, Gauss-Newton lands at ``k = 5`` on a pronking gait
    at apex height 1.002 (a foot grazing the ground at touchdown), from
    which the first junction of chapter 10 is not found, where
    Levenberg-Marquardt lands at 1.045.

    Raises
    ------
    ValueError
        If ``dx`` is not a finite number or ``steps`` not a positive integer.
    ContinuationError
        If the corrector does not reach ``max |R| <= 1e-10``, leaves the
        strides the model accepts on the way, or lands on a gait that is not
        pronking (at high speeds the corrector can slide onto a bound).
    """
    from scipy.optimize import least_squares  # imported here: SciPy's optimizers cost start-up time

    dx = finite_float("dx", dx)
    steps = positive_int("steps", steps)
    p = as_params(params)
    z = hopping_in_place(params=p) if z0 is None else check_z(z0).copy()
    try:
        for target in np.linspace(z[DX], dx, steps + 1)[1:]:
            z[DX] = target
            fun, jac = _speed_equations(p, target)
            z = least_squares(fun, z, jac=jac, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        r = np.abs(residual(z, p)).max()
    except ValueError as exc:  # a Newton step reached a Z that is not a stride (T <= 0, y <= 0, ...)
        raise ContinuationError(f"pronking corrector failed on the way to dx = {dx:g}: {exc}") from None
    if not r <= 1e-10:
        raise ContinuationError(f"pronking corrector did not converge at dx = {dx:g}: max|R| = {r:.2e}")
    label = classify(z, check=False)  # its residual was just measured
    if label != "PF":
        raise ContinuationError(
            f"the corrector reached a {label} gait at dx = {dx:g}, not pronking (try more steps, or a z0 nearer dx)"
        )
    return z


def _speed_equations(p, target):
    """``(fun, jac=...)`` for least_squares: the 22 equations and ``Z[0] = target``."""

    def fun(u):
        return np.append(residual(u, p), u[DX] - target)

    def jac(u):
        J = np.zeros((23, 22))
        J[:22] = jacobian(u, p)
        J[22, DX] = 1.0
        return J

    return fun, jac


__all__ = ["find_pronking", "hopping_in_place", "hopping_period"]
