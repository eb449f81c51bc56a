"""Compiled integration steps of the stride in one contact configuration (:mod:`quadgait.stride.orbit`).

One DOP853 step of the flow (:func:`_step`, from :func:`_stage_state` and
:func:`_advance`), the same step with the
state-transition matrix (:func:`_step_var`), one Euler step for an interval
of rounding length (:func:`_euler`), and the product that carries the
sensitivities across an interval (:func:`_left_multiply`). The state and
contact layouts are those of :mod:`quadgait.model.dynamics`.
"""

from __future__ import annotations

import numpy as np

from .._kernel_cache import kernel
from ..model.dynamics import accelerations, accelerations_d, rhs
from . import _dop853

_A = np.ascontiguousarray(_dop853.A)
_B = np.ascontiguousarray(_dop853.B)
_NS = _dop853.N_STAGES


@kernel
def _stage_state(s, K, h, i, tmp):
    """Stage ``i`` of a step of length ``h``: ``tmp = s + h sum_j a_ij K_j``, and its rates into ``K[i, :7]``."""
    for c in range(14):
        tmp[c] = s[c]
    for j in range(i):
        a = h * _A[i, j]
        if a != 0.0:
            for c in range(14):
                tmp[c] += a * K[j, c]
    for c in range(7):
        K[i, c] = tmp[7 + c]


@kernel
def _advance(s, K, h):
    """The end of a step of length ``h``: ``s += h sum_j b_j K_j``."""
    for j in range(_NS):
        b = h * _B[j]
        if b != 0.0:
            for c in range(14):
                s[c] += b * K[j, c]


@kernel
def _step(s, h, stance, P, K, tmp):
    """One DOP853 step of the flow, in place.

    The stages are written into the rows of ``K`` through one flat view and
    offsets (a view per stage would cost about a third of the step).
    """
    Kf = K.reshape(_NS * 14)
    for i in range(_NS):
        _stage_state(s, K, h, i, tmp)
        accelerations(tmp, stance, P, Kf, 14 * i + 7)
    _advance(s, K, h)


@kernel
def _step_var(s, Phi, h, stance, P, K, KP, tmp, tmpP, Aj):
    """One DOP853 step of the flow and of its state-transition matrix ``Phi`` (14, 14), in place.

    The stages of ``Phi`` use the Jacobian at the stages of ``s``, so the
    result is the exact derivative of the discrete step. The matrices are
    handled as flat arrays of 196 entries, whose loops the compiler
    vectorizes (about 20 % faster than nested loops over rows and columns).
    """
    Pf = Phi.reshape(196)
    tPf = tmpP.reshape(196)
    KPf = KP.reshape((_NS, 196))
    Kf = K.reshape(_NS * 14)
    for i in range(_NS):
        _stage_state(s, K, h, i, tmp)
        for rc in range(196):
            tPf[rc] = Pf[rc]
        for j in range(i):
            a = h * _A[i, j]
            if a != 0.0:
                for rc in range(196):
                    tPf[rc] += a * KPf[j, rc]
        accelerations_d(tmp, stance, P, Kf, Aj, 14 * i + 7)
        # d/dt Phi = [[0, I], [A_q, A_v]] Phi
        for rc in range(98):
            KPf[i, rc] = tPf[98 + rc]
        for r in range(7):
            o = 98 + 14 * r
            for c in range(14):
                KPf[i, o + c] = 0.0
            for m in range(1, 14):
                a = Aj[r, m]
                if a != 0.0:
                    for c in range(14):
                        KPf[i, o + c] += a * tPf[14 * m + c]
    _advance(s, K, h)
    for j in range(_NS):
        b = h * _B[j]
        if b != 0.0:
            for rc in range(196):
                Pf[rc] += b * KPf[j, rc]


@kernel
def _left_multiply(M, S, work):
    """``S <- M @ S`` for ``M`` (14, 14) and ``S`` (14, 22), using ``work`` (>= 14 x 14) as scratch.

    Written out so that the kernels need no BLAS."""
    ncol = S.shape[1]
    for c0 in range(0, ncol, 14):
        c1 = min(ncol, c0 + 14)
        for r in range(14):
            for c in range(c0, c1):
                acc = 0.0
                for m in range(14):
                    acc += M[r, m] * S[m, c]
                work[r, c - c0] = acc
        for r in range(14):
            for c in range(c0, c1):
                S[r, c] = work[r, c - c0]


@kernel
def _euler(s, S, dt, stance, P, want_jac, K, Phi, Aj, G):
    """An Euler step ``s + dt f(s)`` (and ``S <- (I + dt A) S``), for ``dt`` under :data:`~quadgait.stride.DT_EULER`."""
    if want_jac:
        accelerations_d(s, stance, P, K[0], Aj, 7)
        Phi[:, :] = 0.0
        for r in range(7):
            Phi[r, r] = 1.0
            Phi[r, 7 + r] = dt
            for c in range(14):
                Phi[7 + r, c] = dt * Aj[r, c]
            Phi[7 + r, 7 + r] += 1.0
        _left_multiply(Phi, S, G)
    else:
        rhs(s, stance, P, K[0])
    for c in range(7):
        K[0, c] = s[7 + c]
    for c in range(14):
        s[c] += dt * K[0, c]
