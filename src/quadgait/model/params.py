"""Model parameters of the planar quadruped (the book's page :ref:`conventions`).

Everything is dimensionless: total mass ``M = 1``, gravity ``g = 1`` and the
rest leg length ``l0`` set the units (time in ``sqrt(l0/g)``, speed in
``sqrt(g*l0)``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields

import numpy as np

from .layout import P_D, P_J, P_K, P_L0, P_OMEGA2, P_SIZE

#: Leg order used everywhere in the package (left hind, left front, right hind, right front).
LEGS = ("LH", "LF", "RH", "RF")
#: ``True`` for the hind legs (joint at the hip), in :data:`quadgait.model.params.LEGS` order.
IS_HIND = (True, False, True, False)


#: Body parameters that continuation may change (fields of :class:`Params`), with the range allowed for each.
BODY_PARAMETERS = {
    "lb": (0.05, 0.95),
    "kr": (0.05, 20.0),
    "J": (0.05, 50.0),
    "k": (1.0, 200.0),
    "omega2": (1.0, 400.0),
}
#: The range (both ends included) of every field of :class:`Params`, refused when a :class:`Params` is made,
#: before any work: those of :data:`BODY_PARAMETERS`, the torso's length ``L``, and ``l0``, the unit of length.
#: At either end of each range (the other fields at their defaults) :func:`quadgait.build_atlas` returns an atlas
#: or raises ``ContinuationError`` saying why, within half a minute.
RANGES = {**BODY_PARAMETERS, "L": (0.5, 2.0), "l0": (1.0, 1.0)}


@dataclass(frozen=True)
class Params:
    """Parameters of the quadruped model.

    Parameters
    ----------
    k : float
        Stiffness of ONE leg, in ``M*g/l0`` (default 10). With ``kr = 1`` every
        leg has stiffness ``k``; in general the hind legs have
        ``2*k*kr/(1+kr)`` and the front legs ``2*k/(1+kr)``.
    omega2 : float
        Squared natural frequency of a swinging leg, ``k_swing/(m*l0**2)``,
        in ``g/l0`` (default 20). The seed paper calls it ``omega_swing``.
    J : float
        Pitch inertia of the torso, in ``M*l0**2`` (default 2).
    lb : float
        COM position along the torso: the hip is ``lb*L`` behind the COM and
        the shoulder ``(1-lb)*L`` ahead of it; ``0 < lb < 1`` (default 0.5).
    kr : float
        Hind/front stiffness ratio at constant total stiffness (default 1).
    L : float
        Torso length between hip and shoulder, in ``l0`` (default 1).
    l0 : float
        Rest leg length: 1, the unit of length.

    Every field has a range (:data:`RANGES`), within which an atlas can be
    built.

    Raises
    ------
    ValueError
        If a field is not a finite number in its range; the message names
        the field and the range.

    Examples
    --------
    >>> Params().leg_stiffness()
    (10.0, 10.0, 10.0, 10.0)
    >>> Params(lb=1.5)
    Traceback (most recent call last):
    ...
    ValueError: Params.lb must satisfy 0 < lb < 1, got 1.5
    """

    k: float = 10.0
    omega2: float = 20.0
    J: float = 2.0
    lb: float = 0.5
    kr: float = 1.0
    L: float = 1.0
    l0: float = 1.0

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise ValueError(f"Params.{f.name} must be a real number, got {v!r}")
            try:
                finite = math.isfinite(float(v))
            except OverflowError:  # an int too large for a float
                finite = False
            if not finite:
                raise ValueError(f"Params.{f.name} must be finite, got {v!r}")
            object.__setattr__(self, f.name, float(v))
        for name, (lo, hi) in RANGES.items():  # a value outside the physical limits is told so first
            v = getattr(self, name)
            if name == "lb" and not 0.0 < v < 1.0:
                raise ValueError(f"Params.lb must satisfy 0 < lb < 1, got {v!r}")
            if v <= 0:
                raise ValueError(f"Params.{name} must be > 0, got {v!r}")
            if not lo <= v <= hi:
                allowed = "1, the unit of length" if lo == hi else f"from {lo:g} to {hi:g}"
                raise ValueError(f"Params.{name} = {v!r} is outside its range: {allowed} (RANGES)")

    def leg_stiffness(self) -> tuple[float, float, float, float]:
        """Stiffness of each leg in :data:`~quadgait.LEGS` order (hind ``2k kr/(1+kr)``, front ``2k/(1+kr)``)."""
        kh = 2.0 * self.k * self.kr / (1.0 + self.kr)
        kf = 2.0 * self.k / (1.0 + self.kr)
        return tuple(kh if h else kf for h in IS_HIND)

    def joint_offsets(self) -> tuple[float, float, float, float]:
        """Signed joint position along the torso axis, from the COM, per leg.

        ``-lb*L`` for the hind legs (hip) and ``(1-lb)*L`` for the front legs
        (shoulder), in :data:`quadgait.model.params.LEGS` order.
        """
        return tuple(-self.lb * self.L if h else (1.0 - self.lb) * self.L for h in IS_HIND)

    def to_array(self) -> np.ndarray:
        """Pack the parameters for the compiled kernels.

        Layout (:data:`quadgait.model.layout.P_K` and the others):
        ``[k_LH, k_LF, k_RH, k_RF, d_LH, d_LF, d_RH, d_RF, omega2, J, l0]``
        with leg stiffnesses from :meth:`leg_stiffness` and joint offsets from
        :meth:`joint_offsets`.
        """
        out = np.empty(P_SIZE, dtype=np.float64)
        out[P_K : P_K + 4] = self.leg_stiffness()
        out[P_D : P_D + 4] = self.joint_offsets()
        out[P_OMEGA2], out[P_J], out[P_L0] = self.omega2, self.J, self.l0
        return out


#: The default body (a frozen dataclass, so one instance serves every ``None``).
_DEFAULT = Params()


def as_params(params) -> Params:
    """Return ``params`` as :class:`Params` (``None`` means the defaults)."""
    if params is None:
        return _DEFAULT
    if isinstance(params, Params):
        return params
    raise ValueError(f"params must be a quadgait.Params or None, got {type(params).__name__}")


@functools.lru_cache(maxsize=64)
def packed(params: Params) -> np.ndarray:
    """:meth:`Params.to_array` of ``params``, computed once per body and read-only (for the kernels)."""
    arr = params.to_array()
    arr.setflags(write=False)
    return arr


def balanced_kr(lb: float) -> float:
    """The stiffness ratio that balances a body with COM position ``lb``: ``kr = (1 - lb) / lb``.

    >>> balanced_kr(0.5)
    1.0
    """
    if not 0.0 < lb < 1.0:
        raise ValueError(f"lb must satisfy 0 < lb < 1, got {lb!r}")
    return (1.0 - lb) / lb


def is_balanced(params=None, tol: float = 1e-12) -> bool:
    """Whether equal compressions of all four legs give the torso no pitch torque.

    The hind legs push ``lb*L`` behind the COM with stiffness ``2k kr/(1+kr)``,
    the front legs ``(1-lb)*L`` ahead with ``2k/(1+kr)``; the torques cancel
    when ``lb * kr = 1 - lb`` (to ``tol``). Only a balanced body can hop in
    place without pitching, and only there does the pronking family exist.

    >>> is_balanced(Params()), is_balanced(Params(kr=0.75))
    (True, False)
    """
    p = as_params(params)
    return abs(p.lb * p.kr - (1.0 - p.lb)) <= tol
