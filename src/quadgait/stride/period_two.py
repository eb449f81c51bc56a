"""Two strides from the apex: the period-two residual and its exact Jacobian.

A period-two gait repeats after two strides that differ: stride 1 starts at
an apex, ends at the next, where stride 2 starts, and stride 2 ends where
stride 1 began. Each stride is a one-stride vector in the layout of
:ref:`conventions` (its own apex state, event times and period), so the
unknowns are 44 numbers:

``z[0:22]``  stride 1, ``z[22:44]`` stride 2 (each ``[dx, y, dy, phi, dphi, legs, events, T]``).

The 44 equations are two one-stride residuals whose periodicity blocks are
crossed over:

``R[0:13]``   stride 1's state at its end minus stride 2's start (``z[22:35]``), order of ``Z[0:13]``;
``R[13:21]``  stride 1's foot heights at its 8 events; ``R[21]`` its apex condition ``dy(T_1)``;
``R[22:35]``  stride 2's state at its end minus stride 1's start (``z[0:13]``);
``R[35:43]``  stride 2's foot heights at its events; ``R[43]`` its apex condition ``dy(T_2)``.

Each stride is integrated by the one-stride machinery
(:func:`quadgait.stride.orbit.residual_and_jacobian`): its end state is its
periodicity residual plus its start, and the derivatives of both come with
it. A period-one gait ``z`` counted twice, ``[z, z]``, solves these
equations.

Time shift and redundancy
-------------------------
As in the one-stride problem, no extra phase condition is needed: the two
apex conditions put each stride's end at an apex, and the continuity of
``dy`` then puts each start there too. Energy is conserved along each
stride, so the two continuity blocks are tied together by the energy
gradient at the apex: the sum of the energy changes across the two joins is
zero identically. One equation is therefore redundant (take the
``y``-continuity row of either join, :data:`REDUNDANT`), and solutions form
one-parameter families, as period-one gaits do.
"""

from __future__ import annotations

import numpy as np

from ..model.layout import APEX, Y
from ..model.params import as_params
from .orbit import check_stride, residual, residual_and_jacobian

#: Number of unknowns and of equations of the period-two problem (two strides of 22).
N2 = 44
#: Where stride 2 starts in the unknowns and in the equations.
HALF = 22
#: The equation that energy conservation makes redundant, the ``y`` row of the join of stride 1 into stride 2.
REDUNDANT = Y


def check_z2(z, params=None) -> np.ndarray:
    """Validate a period-two unknown vector and return it as a float array of shape (44,).

    Raises
    ------
    ValueError
        If ``z`` is not 44 finite real numbers, or if either half is not a
        valid stride (:func:`quadgait.stride.orbit.check_stride`; the message
        names the stride).
    """
    if np.iscomplexobj(z):
        raise ValueError("a period-two z must be real numbers, got complex ones")
    try:
        arr = np.asarray(z, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"a period-two z must be an array of 44 real numbers (two strides of 22): {exc}") from None
    if arr.shape != (N2,):
        raise ValueError(f"a period-two z must have shape (44,) (two strides of 22 entries each); got {arr.shape}")
    if not np.isfinite(arr).all():
        bad = ", ".join(str(i) for i in np.flatnonzero(~np.isfinite(arr)))
        raise ValueError(f"a period-two z must be finite; NaN or inf at entries {bad}")
    p = as_params(params)
    halves = []
    for k in (0, 1):
        try:
            halves.append(check_stride(arr[k * HALF : (k + 1) * HALF], p))
        except ValueError as exc:
            raise ValueError(f"stride {k + 1} of the period-two z: {exc}") from None
    return np.concatenate(halves)


def period_two_residual(z, params=None) -> np.ndarray:
    """The 44 equations of a period-two gait at ``z`` (module docstring for the layout).

    Parameters
    ----------
    z : array_like, shape (44,)
        Stride 1 (``z[:22]``) and stride 2 (``z[22:]``), each in the layout of
        :data:`quadgait.Z_NAMES`.
    params : Params, optional
        Model parameters (defaults if omitted).

    Returns
    -------
    ndarray, shape (44,)
        For each stride in turn: its end state minus the other stride's start
        (13), its foot heights at its 8 events, and ``dy`` at its end.

    Raises
    ------
    ValueError
        If ``z`` is not a period-two vector (:func:`check_z2`).
    """
    p = as_params(params)
    z = check_z2(z, p)
    out = np.empty(N2)
    for k in (0, 1):
        mine, other = z[k * HALF : (k + 1) * HALF], z[(1 - k) * HALF : (2 - k) * HALF]
        R = residual(mine, p)
        R[APEX] += mine[APEX] - other[APEX]
        out[k * HALF : (k + 1) * HALF] = R
    return out


def period_two_residual_and_jacobian(z, params=None):
    """Residual (44,) and exact Jacobian (44, 44) of :func:`period_two_residual`, one integration per stride.

    Each stride's rows take its one-stride Jacobian
    (:func:`quadgait.stride.orbit.residual_and_jacobian`) in its own columns,
    with the identity added to the periodicity block (its end state, not its
    end minus its start), and minus the identity in the other stride's apex
    columns (the start it must join).
    """
    p = as_params(params)
    z = check_z2(z, p)
    R2 = np.empty(N2)
    J2 = np.zeros((N2, N2))
    eye = np.eye(APEX.stop)
    for k in (0, 1):
        rows, other = slice(k * HALF, (k + 1) * HALF), (1 - k) * HALF
        mine = z[rows]
        R, J = residual_and_jacobian(mine, p)
        R[APEX] += mine[APEX] - z[other : other + APEX.stop]
        J[APEX, APEX] += eye
        R2[rows] = R
        J2[rows, rows] = J
        J2[k * HALF : k * HALF + APEX.stop, other : other + APEX.stop] = -eye
    return R2, J2


def stride_jacobians(J) -> tuple[np.ndarray, np.ndarray]:
    """The one-stride Jacobians (22, 22) of the two strides, from the period-two Jacobian ``J`` (44, 44).

    Each is the diagonal block of its stride with the identity taken off its periodicity block again: the
    Jacobian :func:`quadgait.stride.orbit.residual_and_jacobian` gives at that stride's own ``Z``.
    """
    J = np.asarray(J, dtype=float)
    out = []
    for k in (0, 1):
        block = J[k * HALF : (k + 1) * HALF, k * HALF : (k + 1) * HALF].copy()
        block[APEX, APEX] -= np.eye(APEX.stop)
        out.append(block)
    return out[0], out[1]


def doubled(z) -> np.ndarray:
    """A period-one gait ``z`` (22,) counted twice, ``[z, z]`` (44,): a solution of the period-two equations."""
    z = np.asarray(z, dtype=float)
    return np.concatenate([z, z])


def strides(z) -> tuple[np.ndarray, np.ndarray]:
    """The two strides ``(z[:22], z[22:])`` of a period-two vector (views)."""
    z = np.asarray(z, dtype=float)
    return z[:HALF], z[HALF:]


__all__ = [
    "HALF",
    "N2",
    "REDUNDANT",
    "check_z2",
    "doubled",
    "period_two_residual",
    "period_two_residual_and_jacobian",
    "stride_jacobians",
    "strides",
]
