"""Floquet multipliers of period-two gaits: the two-stride return map.

A period-two gait ``[z1, z2]`` (:mod:`quadgait.stride.period_two`) is a
fixed point of the map that takes an apex state through stride 1 and then
stride 2. Its Jacobian on the section is the product of the two strides'
return-map Jacobians, ``M = M2 M1``, each obtained from that stride's
one-stride Jacobian by eliminating its event times
(:func:`quadgait.analysis.stability.map_jacobian`): the one-stride
Jacobian of stride ``k`` is the diagonal block of the period-two Jacobian
(:func:`quadgait.stride.period_two.stride_jacobians`), since each stride is
integrated from its own start. One multiplier of ``M`` is 1 (the family
direction, energy being conserved); the gait is stable when all the others
lie inside the unit circle (:func:`quadgait.analysis.stability.is_stable`).

:func:`two_stride_return_map` composes the two one-stride return maps with
their events found from the motion (:func:`quadgait.analysis.stability.return_map`),
the map whose central differences check :func:`two_stride_map_jacobian`.
"""

from __future__ import annotations

import numpy as np

from ..gaits.families import check_residual
from ..model.params import as_params
from ..stride.period_two import HALF, check_z2, period_two_residual_and_jacobian, stride_jacobians
from .stability import SECTION, difference_jacobian, map_jacobian, multipliers, return_map


def two_stride_map_jacobian(z, params=None, J=None) -> np.ndarray:
    """Jacobian (12, 12) of the two-stride return map on the section at the period-two gait ``z`` (44,).

    ``J``: the period-two Jacobian (44, 44) at ``z`` if it is known already (a
    continuation keeps it, ``Branch.data``); otherwise it is computed and
    ``z`` is checked to be a period-two gait. Rows and columns in the order
    of :data:`quadgait.analysis.stability.SECTION`.

    Raises
    ------
    ValueError
        If ``z`` is not a period-two vector, or (when ``J`` is computed here)
        does not solve the period-two equations.
    """
    if J is None:
        R, J = period_two_residual_and_jacobian(z, as_params(params))
        check_residual(R, "the period-two z")
    J1, J2 = stride_jacobians(J)
    return map_jacobian(J2) @ map_jacobian(J1)


def period_two_floquet(z, params=None, J=None) -> np.ndarray:
    """Floquet multipliers of the period-two gait ``z`` (complex, (12,), by decreasing modulus).

    The eigenvalues of :func:`two_stride_map_jacobian`; for a period-one gait
    counted twice they are the squares of its own (:func:`quadgait.floquet`).
    """
    return multipliers(two_stride_map_jacobian(z, params, J))


def period_two_floquet_many(points, params=None, jacobians=None) -> np.ndarray:
    """:func:`period_two_floquet` of every row of ``points`` (n, 44), shape (n, 12); ``jacobians`` as in
    :func:`quadgait.analysis.stability.floquet_many`."""
    if jacobians is None:
        return np.array([period_two_floquet(z, params) for z in points]).reshape(-1, 12)
    return np.array([period_two_floquet(z, params, J) for z, J in zip(points, jacobians, strict=True)])


def two_stride_return_map(z, params=None, state=None) -> np.ndarray:
    """The two-stride return map near the period-two gait ``z``: stride 1's return map, then stride 2's.

    ``state`` holds the 12 section coordinates (:data:`quadgait.analysis.stability.SECTION`; default:
    stride 1's own). Each stride's events and its end apex are found by Newton's method from those of its
    half of ``z`` (:func:`quadgait.analysis.stability.return_map`); meant for small perturbations.
    """
    p = as_params(params)
    z = check_z2(z, p)
    mid = return_map(z[:HALF], p, state)
    return return_map(z[HALF:], p, mid)


def two_stride_difference_jacobian(z, params=None, h: float = 1e-5) -> np.ndarray:
    """Central differences of :func:`two_stride_return_map` at ``z`` (a check of :func:`two_stride_map_jacobian`)."""
    z = check_z2(z, params)
    return difference_jacobian(lambda s: two_stride_return_map(z, params, s), z[list(SECTION)], h)


__all__ = [
    "period_two_floquet",
    "period_two_floquet_many",
    "two_stride_difference_jacobian",
    "two_stride_map_jacobian",
    "two_stride_return_map",
]
