"""Where everything sits in ``Z`` and in the state: one definition, used everywhere.

The unknown vector ``Z`` of the periodic-orbit problem (22 entries, :ref:`conventions`):

==========  ==============================================================
entries     meaning
==========  ==============================================================
0 to 4      torso at the apex: ``dx, y, dy, phi, dphi`` (:data:`TORSO`)
5 to 12     legs at the apex: angle and rate of LH, LF, RH, RF
13 to 20    touchdown and lift-off time of LH, LF, RH, RF (:data:`EVENTS`)
21          stride period ``T`` (:data:`PERIOD`)
==========  ==============================================================

The first 13 entries (:data:`APEX`) are the apex state without ``x``. The
residual ``R`` uses the same order: periodicity of the apex state, the foot
height at each event, and ``dy(T)``.

The internal state of the kernels (14 entries) is positions, then
velocities: ``s = [x, y, phi, a_LH, a_LF, a_RH, a_RF, dx, dy, dphi, da_LH,
da_LF, da_RH, da_RF]`` (:data:`STATE_NAMES`); ``s[ZIDX] = Z[APEX]``.
"""

from __future__ import annotations

import numpy as np


def _fixed(values) -> np.ndarray:
    a = np.array(values, dtype=np.int64)
    a.setflags(write=False)
    return a


#: Names of the 22 entries of ``Z``.
Z_NAMES = (
    "dx", "y", "dy", "phi", "dphi",
    "a_LH", "da_LH", "a_LF", "da_LF", "a_RH", "da_RH", "a_RF", "da_RF",
    "td_LH", "lo_LH", "td_LF", "lo_LF", "td_RH", "lo_RH", "td_RF", "lo_RF", "T",
)  # fmt: skip
#: Names of the 14 entries of the internal state.
STATE_NAMES = (
    "x", "y", "phi", "a_LH", "a_LF", "a_RH", "a_RF",
    "dx", "dy", "dphi", "da_LH", "da_LF", "da_RH", "da_RF",
)  # fmt: skip

#: Entries of ``Z`` (apex forward speed, height, vertical speed, pitch, pitch rate, period).
DX, Y, DY, PHI, DPHI, PERIOD = 0, 1, 2, 3, 4, 21
#: The torso's apex state ``dx, y, dy, phi, dphi``.
TORSO = slice(0, 5)
#: The apex state (torso and legs), the entries that periodicity constrains.
APEX = slice(0, 13)
#: The eight event times, touchdown then lift-off of each leg in LEGS order.
EVENTS = slice(13, 21)
#: Per leg (LH, LF, RH, RF), its angle, rate, touchdown and lift-off entry of ``Z``.
ANGLE = _fixed([5, 7, 9, 11])
RATE = _fixed([6, 8, 10, 12])
TOUCHDOWN = _fixed([13, 15, 17, 19])
LIFTOFF = _fixed([14, 16, 18, 20])
#: Where ``Z[APEX]`` sits in the internal state, ``s[ZIDX[i]] = Z[i]``.
ZIDX = _fixed([7, 1, 8, 2, 9, 3, 10, 4, 11, 5, 12, 6, 13])
#: Entries of the internal state, the torso's positions and velocities, and where the legs' angles
#: (``S_ALPHA + leg``) and rates (``S_DALPHA + leg``) begin. Velocities follow positions in the same order.
S_X, S_Y, S_PHI, S_ALPHA, S_DX, S_DY, S_DPHI, S_DALPHA = 0, 1, 2, 3, 7, 8, 9, 10
#: Entries of the packed parameters (:meth:`quadgait.Params.to_array`), where the four leg stiffnesses
#: (``P_K + leg``) and joint offsets (``P_D + leg``) begin, the swing frequency squared, the pitch inertia
#: and the rest length. ``P_SIZE`` entries in all.
P_K, P_D, P_OMEGA2, P_J, P_L0, P_SIZE = 0, 4, 8, 9, 10, 11


def leg_entries(leg: int) -> tuple[int, int, int, int]:
    """Entries of ``Z`` (and ``R``) of one leg (0 to 3, LEGS order): angle, rate, touchdown, lift-off."""
    return (int(ANGLE[leg]), int(RATE[leg]), int(TOUCHDOWN[leg]), int(LIFTOFF[leg]))


def check_z(z) -> np.ndarray:
    """Validate an unknown vector and return it as a float array of shape (22,).

    Raises
    ------
    ValueError
        If ``z`` does not have 22 entries, contains NaN or inf, or its period
        ``T = Z[21]`` is not positive.
    """
    if np.iscomplexobj(z):
        raise ValueError("Z must be real numbers, got complex ones (their imaginary parts would be lost)")
    try:
        arr = np.asarray(z, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"Z must be an array of 22 real numbers (entries as in quadgait.Z_NAMES): {exc}") from None
    if arr.shape != (22,):
        raise ValueError(
            f"Z must have shape (22,) (dx, y, dy, phi, dphi, 4 legs x (a, da), 8 event times, T); got shape {arr.shape}"
        )
    bad = ~np.isfinite(arr)
    if bad.any():
        names = ", ".join(Z_NAMES[i] for i in np.flatnonzero(bad))
        raise ValueError(f"Z must be finite; NaN or inf in: {names}")
    if arr[PERIOD] <= 0.0:
        raise ValueError(f"the stride period T = Z[21] must be > 0, got {arr[PERIOD]!r}")
    arr = np.ascontiguousarray(arr)
    # numba compiles read-only arrays as another type (seconds of compiling): the kernels get a writable copy
    return arr if arr.flags.writeable else arr.copy()


def event_times(z) -> np.ndarray:
    """The eight event times of ``Z`` wrapped into ``[0, T)`` (order of ``Z[EVENTS]``)."""
    return np.mod(z[EVENTS], z[PERIOD])


def apex_offsets(z, events=TOUCHDOWN) -> tuple:
    """Each event's signed distance from the nearest apex (``t = 0`` modulo ``T``), and that apex's index.

    ``events`` are indices into ``Z`` (default the touchdowns, ``TOUCHDOWN``; ``LIFTOFF`` for the
    lift-offs). Returns ``(d, n)`` in the order of ``events``: ``Z[events] = n*T + d`` with ``|d| <= T/2``.
    """
    n = np.round(z[events] / z[PERIOD])
    return z[events] - n * z[PERIOD], n


def canonical(z) -> np.ndarray:
    """``z`` (or each row of an ``(n, 22)`` array) with its event times wrapped into ``[0, T)``.

    Event times only count modulo ``T``, so continuation can carry a gait's
    touchdowns and lift-offs to other representatives; comparisons of gaits
    use this form.
    """
    w = np.array(z, dtype=float)
    w[..., EVENTS] = np.mod(w[..., EVENTS], w[..., PERIOD : PERIOD + 1])
    return w


def stance_at_start(tau) -> np.ndarray:
    """Which legs (LH, LF, RH, RF) are on the ground at ``t = 0``, from the wrapped event times ``tau`` (8,).

    A leg is in stance from its touchdown to its lift-off; when its
    touchdown comes after its lift-off within ``[0, T)`` the stance wraps
    across ``t = 0``. Returns int flags (1 = on the ground). Written so that
    numba can compile it for the stride kernels (:mod:`quadgait.stride.orbit`).
    """
    out = np.zeros(4, dtype=np.int64)
    for i in range(4):
        if tau[2 * i] > tau[2 * i + 1]:
            out[i] = 1
    return out


def apex_state(z) -> np.ndarray:
    """The internal state (14,) at the apex of ``Z`` (``x = 0``)."""
    s = np.zeros(14)
    s[ZIDX] = z[APEX]
    return s


__all__ = [
    "ANGLE",
    "apex_offsets",
    "APEX",
    "DPHI",
    "DX",
    "DY",
    "EVENTS",
    "LIFTOFF",
    "PERIOD",
    "PHI",
    "RATE",
    "STATE_NAMES",
    "TORSO",
    "TOUCHDOWN",
    "Y",
    "P_D",
    "P_J",
    "P_K",
    "P_L0",
    "P_OMEGA2",
    "P_SIZE",
    "S_ALPHA",
    "S_DALPHA",
    "S_DPHI",
    "S_DX",
    "S_DY",
    "S_PHI",
    "S_X",
    "S_Y",
    "ZIDX",
    "Z_NAMES",
    "apex_state",
    "canonical",
    "check_z",
    "event_times",
    "leg_entries",
    "stance_at_start",
]
