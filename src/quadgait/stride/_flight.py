"""Flight intervals of a stride, integrated for the legs alone (:mod:`quadgait.stride.orbit` calls these kernels).

With no foot on the ground the torso flies a parabola (``xdd = phidd = 0``,
``ydd = -1``), which DOP853 reproduces exactly up to rounding, and each
swinging leg obeys ``alpha'' = -omega2*alpha + d*dphi**2*cos(alpha)/l0``
with the pitch rate constant. A flight interval is therefore integrated
with the stride's DOP853 steps for the four legs alone, and the torso is
moved along its parabola. The sensitivities of a leg are a 2 x 3 block: its
angle and rate against its own start and the pitch rate. This is about a
sixth of the work of the general step with the 14 x 14 variational
equations, and it gives the same stride to rounding.
"""

from __future__ import annotations

import numpy as np

from .._kernel_cache import kernel
from ..model.dynamics import flight_swing_acc, flight_swing_acc_d
from ..model.layout import P_D, S_ALPHA, S_DALPHA, S_DPHI, S_DX, S_DY, S_PHI, S_X, S_Y
from . import _dop853

_A = np.ascontiguousarray(_dop853.A)
_B = np.ascontiguousarray(_dop853.B)
_NS = _dop853.N_STAGES
_D = P_D  # the joint offsets in the packed parameters (quadgait.model.layout)


@kernel
def _parabola(s, dt):
    """The torso's flight over ``dt``: ``x``, ``y``, ``phi`` along a parabola, ``dy`` down by ``dt`` (in place)."""
    s[S_X] += s[S_DX] * dt
    s[S_Y] += s[S_DY] * dt - 0.5 * dt * dt
    s[S_DY] -= dt
    s[S_PHI] += s[S_DPHI] * dt


@kernel
def _advance_legs(s, KL, h):
    """The end of one step of length ``h`` for the legs: their angles and rates plus the weighted stages ``KL``."""
    for j in range(_NS):
        b = h * _B[j]
        if b != 0.0:
            for leg in range(4):
                s[S_ALPHA + leg] += b * KL[j, leg]
                s[S_DALPHA + leg] += b * KL[j, 4 + leg]


@kernel
def flight(s, dt, n, P, KL):
    """``n`` DOP853 steps over a flight of length ``dt``, in place (module docstring).

    Only the legs are integrated: the torso's flight is a parabola, which
    the same steps would reproduce to rounding.
    """
    h = dt / n
    dphi = s[S_DPHI]
    for _ in range(n):
        for i in range(_NS):
            for leg in range(4):
                a, da = s[S_ALPHA + leg], s[S_DALPHA + leg]
                for j in range(i):
                    c = h * _A[i, j]
                    if c != 0.0:
                        a += c * KL[j, leg]
                        da += c * KL[j, 4 + leg]
                KL[i, leg] = da
                KL[i, 4 + leg] = flight_swing_acc(a, dphi, P[_D + leg], P)
        _advance_legs(s, KL, h)
    _parabola(s, dt)


@kernel
def flight_var(s, S, dt, n, P, KL, KM, M, TM):
    """:func:`flight` and the sensitivities ``S`` (14, 22) carried through it, in place.

    Each leg's angle and rate depend on their own start and on the pitch
    rate only; ``M[leg]`` (2, 3) holds that derivative of the discrete
    steps, with respect to ``(alpha, dalpha, dphi)`` at the start of the flight. The derivatives of the
    leg's acceleration come from the generated code (:func:`_flight_acc_d`).
    """
    h = dt / n
    dphi = s[S_DPHI]
    for leg in range(4):
        for r in range(2):
            for c in range(3):
                M[leg, r, c] = 1.0 if r == c else 0.0
    for _ in range(n):
        for i in range(_NS):
            for leg in range(4):
                d = P[_D + leg]
                a, da = s[S_ALPHA + leg], s[S_DALPHA + leg]
                for r in range(2):
                    for c in range(3):
                        TM[r, c] = M[leg, r, c]
                for j in range(i):
                    co = h * _A[i, j]
                    if co != 0.0:
                        a += co * KL[j, leg]
                        da += co * KL[j, 4 + leg]
                        for c in range(3):
                            TM[0, c] += co * KM[j, leg, 0, c]
                            TM[1, c] += co * KM[j, leg, 1, c]
                KL[i, leg] = da
                KL[i, 4 + leg] = flight_swing_acc(a, dphi, d, P)
                f_a, f_w = flight_swing_acc_d(a, dphi, d, P)
                for c in range(3):
                    KM[i, leg, 0, c] = TM[1, c]
                    KM[i, leg, 1, c] = f_a * TM[0, c]
                KM[i, leg, 1, 2] += f_w
        _advance_legs(s, KL, h)
        for j in range(_NS):
            b = h * _B[j]
            if b != 0.0:
                for leg in range(4):
                    for c in range(3):
                        M[leg, 0, c] += b * KM[j, leg, 0, c]
                        M[leg, 1, c] += b * KM[j, leg, 1, c]
    _parabola(s, dt)
    ncol = S.shape[1]
    for c in range(ncol):
        for leg in range(4):
            sa, sd, sw = S[S_ALPHA + leg, c], S[S_DALPHA + leg, c], S[S_DPHI, c]
            S[S_ALPHA + leg, c] = M[leg, 0, 0] * sa + M[leg, 0, 1] * sd + M[leg, 0, 2] * sw
            S[S_DALPHA + leg, c] = M[leg, 1, 0] * sa + M[leg, 1, 1] * sd + M[leg, 1, 2] * sw
        S[S_X, c] += dt * S[S_DX, c]
        S[S_Y, c] += dt * S[S_DY, c]
        S[S_PHI, c] += dt * S[S_DPHI, c]


__all__ = ["flight", "flight_var"]
