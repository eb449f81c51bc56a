"""Compiled right-hand sides, touchdown reset and energy of the hybrid dynamics.

The leg formulas come from ``quadgait.model._generated`` (derived in
:mod:`quadgait.model.derive`); this module assembles them for the four legs and
compiles them with numba.

State layout (internal, 14 entries): positions then velocities,

``s = [x, y, phi, a_LH, a_LF, a_RH, a_RF, dx, dy, dphi, da_LH, da_LF, da_RH, da_RF]``

(see :data:`quadgait.model.layout.STATE_NAMES`), and the contact configuration is
a length-4 array of flags in leg order LH, LF, RH, RF (1 = foot on the
ground). The packed parameter array ``P`` is :meth:`quadgait.Params.to_array`.
"""

from __future__ import annotations

import math

import numpy as np

from .._kernel_cache import kernel
from . import _generated as _g
from .layout import P_D, P_J, P_K, P_L0, P_OMEGA2, S_ALPHA, S_DALPHA, S_DPHI, S_DX, S_DY, S_PHI, S_X, S_Y
from .params import Params, as_params, packed

# The packed parameters and the state, as laid out in quadgait.model.layout (numba compiles these ints in as constants).
_K, _D, _OM2, _J, _L0 = P_K, P_D, P_OMEGA2, P_J, P_L0

stance_force = kernel(_g.stance_force)
stance_force_d = kernel(_g.stance_force_d)
swing_acc = kernel(_g.swing_acc)
swing_acc_d = kernel(_g.swing_acc_d)
stance_acc = kernel(_g.stance_acc)
stance_acc_d = kernel(_g.stance_acc_d)
touchdown_rate = kernel(_g.touchdown_rate)
touchdown_rate_d = kernel(_g.touchdown_rate_d)
foot_height = kernel(_g.foot_height)
foot_height_d = kernel(_g.foot_height_d)
torso_energy = kernel(_g.torso_energy)


@kernel
def _leg_trig(s, i):
    """``sin`` and ``cos`` of leg ``i``'s absolute angle ``theta = phi + alpha_i``."""
    th = s[S_PHI] + s[S_ALPHA + i]
    return math.sin(th), math.cos(th)


@kernel
def _legs_trig(s):
    """``sin`` and ``cos`` of all four absolute leg angles, as tuples (no heap allocation)."""
    t0, t1, t2, t3 = (
        s[S_PHI] + s[S_ALPHA],
        s[S_PHI] + s[S_ALPHA + 1],
        s[S_PHI] + s[S_ALPHA + 2],
        s[S_PHI] + s[S_ALPHA + 3],
    )
    return (
        (math.sin(t0), math.sin(t1), math.sin(t2), math.sin(t3)),
        (math.cos(t0), math.cos(t1), math.cos(t2), math.cos(t3)),
    )


@kernel
def flight_swing_acc(a, dphi, d, P):
    """A swinging leg's angular acceleration in flight (no leg on the ground), from its angle ``a``, the pitch
    rate ``dphi`` and its joint offset ``d``.

    The torso is ballistic (``xdd = phidd = 0``, ``ydd = -1``), so the swing
    equation depends on the angles only through ``cos(alpha)``: it is
    ``-omega2*alpha + d*dphi**2*cos(alpha)/l0``. The generated formula is
    evaluated with ``phi = 0`` and ``sin(theta) = 0``, which leaves that
    value unchanged and needs one cosine instead of four trigonometric calls.
    """
    return swing_acc(0.0, 1.0, 0.0, math.cos(a), a, dphi, 0.0, -1.0, 0.0, d, P[_OM2], P[_L0])


@kernel
def flight_swing_acc_d(a, dphi, d, P):
    """The derivatives of :func:`flight_swing_acc` with respect to the leg's angle and the pitch rate, from the
    generated ``swing_acc_d`` (evaluated at ``phi = 0``, where the torso's angle drops out in flight)."""
    r = swing_acc_d(0.0, 1.0, math.sin(a), math.cos(a), a, dphi, 0.0, -1.0, 0.0, d, P[_OM2], P[_L0])
    return r[2], r[3]


@kernel
def accelerations(s, stance, P, out, o=0):
    """Write the 7 accelerations ``(xdd, ydd, phidd, a_LH'', ...)`` into ``out[o:o + 7]``.

    Torso (eq. `torso`): ``xdd = sum fx``, ``ydd = sum fy - 1``,
    ``phidd = sum tau / J`` over the stance legs (``M = g = 1``); then each
    leg's angular acceleration from the stance constraint (eq. `stance`) or
    the massless swing equation (eq. `swing`), both driven by the torso's
    accelerations.

    In flight (no leg on the ground) the torso is ballistic and each leg's
    acceleration is :func:`flight_swing_acc` (four cosines instead of ten
    trigonometric calls).
    """
    if stance[0] + stance[1] + stance[2] + stance[3] == 0:
        out[o + S_X] = 0.0
        out[o + S_Y] = -1.0
        out[o + S_PHI] = 0.0
        for i in range(4):
            out[o + S_ALPHA + i] = flight_swing_acc(s[S_ALPHA + i], s[S_DPHI], P[_D + i], P)
        return
    sphi, cphi = math.sin(s[S_PHI]), math.cos(s[S_PHI])
    sth, cth = _legs_trig(s)
    fx = fy = tau = 0.0
    for i in range(4):
        if stance[i]:
            _, _, a, b, c = stance_force(s[S_Y], sphi, cphi, sth[i], cth[i], P[_D + i], P[_K + i], P[_L0])
            fx += a
            fy += b
            tau += c
    xdd = fx
    ydd = fy - 1.0
    phidd = tau / P[_J]
    out[o + S_X] = xdd
    out[o + S_Y] = ydd
    out[o + S_PHI] = phidd
    for i in range(4):
        if stance[i]:
            out[o + S_ALPHA + i] = stance_acc(
                s[S_DX],
                s[S_Y],
                s[S_DY],
                sphi,
                cphi,
                sth[i],
                cth[i],
                s[S_DPHI],
                s[S_DALPHA + i],
                xdd,
                ydd,
                phidd,
                P[_D + i],
            )
        else:
            out[o + S_ALPHA + i] = swing_acc(
                sphi, cphi, sth[i], cth[i], s[S_ALPHA + i], s[S_DPHI], xdd, ydd, phidd, P[_D + i], P[_OM2], P[_L0]
            )


@kernel
def rhs(s, stance, P, ds):
    """Right-hand side ``ds = f(s)`` of the flow in a fixed contact configuration."""
    for i in range(7):
        ds[i] = s[S_DX + i]
    accelerations(s, stance, P, ds, 7)


@kernel
def accelerations_d(s, stance, P, out, A, o=0):
    """Accelerations (into ``out[o:o + 7]``) and their state Jacobian (into ``A``, shape (7, 14)).

    ``A[r, c] = d out[o + r] / d s[c]``, by the chain rule through the torso's
    accelerations, which depend on the positions of the stance legs only.
    The offset ``o`` lets a caller write into a row of a larger array
    without taking a view of it (a view costs more than this function's
    arithmetic).
    """
    for r in range(7):
        for c in range(14):
            A[r, c] = 0.0
    sphi, cphi = math.sin(s[S_PHI]), math.cos(s[S_PHI])
    sth, cth = _legs_trig(s)
    fx = fy = tau = 0.0
    for i in range(4):
        if stance[i]:
            r = stance_force_d(s[S_Y], sphi, cphi, sth[i], cth[i], P[_D + i], P[_K + i], P[_L0])
            fx += r[2]
            fy += r[3]
            tau += r[4]
            # partials of (fx, fy, tau) w.r.t. (y, phi, alpha_i): r[11:20]
            for k in range(3):
                A[k, S_Y] += r[11 + 3 * k]
                A[k, S_PHI] += r[12 + 3 * k]
                A[k, S_ALPHA + i] += r[13 + 3 * k]
    invJ = 1.0 / P[_J]
    for c in range(14):
        A[2, c] *= invJ
    xdd = fx
    ydd = fy - 1.0
    phidd = tau * invJ
    out[o + S_X] = xdd
    out[o + S_Y] = ydd
    out[o + S_PHI] = phidd
    for i in range(4):
        row = S_ALPHA + i
        if stance[i]:
            r = stance_acc_d(
                s[S_DX],
                s[S_Y],
                s[S_DY],
                sphi,
                cphi,
                sth[i],
                cth[i],
                s[S_DPHI],
                s[S_DALPHA + i],
                xdd,
                ydd,
                phidd,
                P[_D + i],
            )
            out[o + row] = r[0]
            # direct partials w.r.t. dx, y, dy, phi, dphi, alpha, dalpha
            A[row, S_DX] += r[1]
            A[row, S_Y] += r[2]
            A[row, S_DY] += r[3]
            A[row, S_PHI] += r[4]
            A[row, S_DPHI] += r[5]
            A[row, S_ALPHA + i] += r[6]
            A[row, S_DALPHA + i] += r[7]
            g0, g1, g2 = r[8], r[9], r[10]
        else:
            r = swing_acc_d(
                sphi, cphi, sth[i], cth[i], s[S_ALPHA + i], s[S_DPHI], xdd, ydd, phidd, P[_D + i], P[_OM2], P[_L0]
            )
            out[o + row] = r[0]
            A[row, S_PHI] += r[1]
            A[row, S_ALPHA + i] += r[2]
            A[row, S_DPHI] += r[3]
            g0, g1, g2 = r[4], r[5], r[6]
        # chain rule through the torso accelerations (only position columns 1..6 are nonzero)
        for c in range(1, 7):
            A[row, c] += g0 * A[0, c] + g1 * A[1, c] + g2 * A[2, c]


@kernel
def touchdown(s, leg, P):
    """Apply the touchdown reset of ``leg`` to ``s`` in place (eq. `reset`): only its rate jumps."""
    sth, cth = _leg_trig(s, leg)
    s[S_DALPHA + leg] = touchdown_rate(
        s[S_DX], s[S_Y], s[S_DY], math.sin(s[S_PHI]), math.cos(s[S_PHI]), sth, cth, s[S_DPHI], P[_D + leg]
    )


@kernel
def touchdown_d(s, leg, P, G):
    """Touchdown reset in place, with its Jacobian ``G`` (14, 14) w.r.t. the pre-event state."""
    sth, cth = _leg_trig(s, leg)
    r = touchdown_rate_d(
        s[S_DX], s[S_Y], s[S_DY], math.sin(s[S_PHI]), math.cos(s[S_PHI]), sth, cth, s[S_DPHI], P[_D + leg]
    )
    G[:, :] = 0.0
    for i in range(14):
        G[i, i] = 1.0
    row = S_DALPHA + leg
    G[row, row] = 0.0
    G[row, S_DX] = r[1]
    G[row, S_Y] = r[2]
    G[row, S_DY] = r[3]
    G[row, S_PHI] = r[4]
    G[row, S_DPHI] = r[5]
    G[row, S_ALPHA + leg] = r[6]
    s[row] = r[0]


@kernel
def leg_height(s, leg, P):
    """Height of ``leg``'s foot at rest length (the event condition)."""
    sth, cth = _leg_trig(s, leg)
    return foot_height(s[S_Y], math.sin(s[S_PHI]), math.cos(s[S_PHI]), sth, cth, P[_D + leg], P[_L0])


@kernel
def leg_height_d(s, leg, P):
    """:func:`leg_height` and its partials w.r.t. ``(y, phi, alpha_leg)``."""
    sth, cth = _leg_trig(s, leg)
    return foot_height_d(s[S_Y], math.sin(s[S_PHI]), math.cos(s[S_PHI]), sth, cth, P[_D + leg], P[_L0])


@kernel
def leg_length_force(s, leg, P):
    """Length ``l`` and ground reaction force ``(Fx, Fy)`` of a stance leg."""
    sth, cth = _leg_trig(s, leg)
    ln, _, fx, fy, _ = stance_force(
        s[S_Y], math.sin(s[S_PHI]), math.cos(s[S_PHI]), sth, cth, P[_D + leg], P[_K + leg], P[_L0]
    )
    return ln, fx, fy


@kernel
def energy_kernel(s, stance, P):
    """Total energy of one state (eq. `energy`)."""
    e = torso_energy(s[S_DX], s[S_DY], s[S_DPHI], s[S_Y], P[_J])
    for i in range(4):
        if stance[i]:
            ln = leg_length_force(s, i, P)[0]
            e += 0.5 * P[_K + i] * (P[_L0] - ln) ** 2
    return e


def energy(state, params=None, contacts=None):
    """Total energy ``E = (dx^2 + dy^2)/2 + J dphi^2/2 + y + sum k_leg (l0 - l)^2 / 2``.

    Parameters
    ----------
    state : array_like, shape (14,) or (n, 14)
        Full state(s) in the layout of :data:`quadgait.model.layout.STATE_NAMES`.
    params : Params, optional
    contacts : array_like of bool, shape (4,) or (n, 4), optional
        Which legs (LH, LF, RH, RF) are on the ground (default: none); only
        those store elastic energy (a swinging leg stores none in the
        ``m -> 0`` limit).

    Returns
    -------
    float or ndarray, shape (n,)

    Notes
    -----
    The order ``energy(state, contacts, params)`` of version 0.1 is still
    accepted: a second argument that is not a :class:`~quadgait.Params` is
    taken as the contacts.
    """
    if params is not None and not isinstance(params, Params):
        params, contacts = contacts, params  # the 0.1 order (state, contacts, params)
    P = packed(as_params(params))
    s = np.asarray(state, dtype=float)
    if s.shape[-1] != 14:
        raise ValueError(f"state must have 14 entries (layout STATE_NAMES), got shape {s.shape}")
    c = np.zeros(4, dtype=np.int64) if contacts is None else np.asarray(contacts)
    if c.ndim == 0 or c.shape[-1] != 4:
        raise ValueError(f"contacts must have 4 flags (LH, LF, RH, RF), got shape {c.shape}")
    if c.dtype.kind not in "biu" or not np.isin(c, (0, 1)).all():
        raise ValueError(f"contacts must be flags, True/False or 1/0 (LH, LF, RH, RF); got {c.tolist()}")
    if not np.isfinite(s).all():
        raise ValueError("state must be finite (NaN or inf in it)")
    if np.abs(s).max(initial=0.0) > 1e6:
        raise ValueError("state entries must be at most 1e6 in magnitude (far outside any gait's)")
    if s.ndim == 1:
        return float(energy_kernel(s, c.astype(np.int64), P))
    c = np.broadcast_to(c, s.shape[:-1] + (4,)).astype(np.int64)
    return np.array([energy_kernel(si, ci, P) for si, ci in zip(s, c, strict=True)])


__all__ = [
    "accelerations",
    "energy",
    "energy_kernel",
    "flight_swing_acc",
    "flight_swing_acc_d",
    "leg_height",
    "leg_length_force",
    "rhs",
    "touchdown",
]
