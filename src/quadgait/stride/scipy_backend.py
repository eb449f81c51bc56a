"""The readable reference: one stride with ``scipy.integrate.solve_ivp``.

This is the same model as the compiled kernels, written plainly: a NumPy
right-hand side built from the generated leg formulas (called as ordinary
Python functions, not compiled), one ``solve_ivp`` call (DOP853,
``rtol = atol = 1e-12``) per interval between events, and the touchdown reset
in between. It is the baseline of the benchmark and the independent check of
the compiled integrator in the tests.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..model import _generated as g
from ..model.layout import APEX, EVENTS, PERIOD, ZIDX, apex_state
from ..model.params import Params
from .orbit import intervals

RTOL = 1e-12
ATOL = 1e-12


def flow(s, stance, p: Params):
    """Time derivative of the state (layout :data:`quadgait.model.layout.STATE_NAMES`) in a contact configuration."""
    k, d = p.leg_stiffness(), p.joint_offsets()
    y, phi, alpha = s[1], s[2], s[3:7]
    dx, dy, dphi, dalpha = s[7], s[8], s[9], s[10:14]
    sc = (np.sin(phi), np.cos(phi))
    trig = [(*sc, np.sin(phi + a), np.cos(phi + a)) for a in alpha]  # generated kernels' trig arguments
    fx = fy = tau = 0.0
    for i in range(4):
        if stance[i]:
            _, _, a, b, c = g.stance_force(y, *trig[i], d[i], k[i], p.l0)
            fx, fy, tau = fx + a, fy + b, tau + c
    ddx, ddy, ddphi = fx, fy - 1.0, tau / p.J  # M = g = 1
    dd_alpha = [
        g.stance_acc(dx, y, dy, *trig[i], dphi, dalpha[i], ddx, ddy, ddphi, d[i])
        if stance[i]
        else g.swing_acc(*trig[i], alpha[i], dphi, ddx, ddy, ddphi, d[i], p.omega2, p.l0)
        for i in range(4)
    ]
    return np.concatenate([s[7:14], [ddx, ddy, ddphi], dd_alpha])


def residual_scipy(z: np.ndarray, p: Params) -> np.ndarray:
    """The 22 equations (:ref:`conventions`), integrating with SciPy (``z`` already validated).

    The stride is cut at its events as the compiled residual cuts it (:func:`quadgait.stride.orbit.intervals`).
    """
    bounds, contacts, events, _, _ = intervals(z)
    d = p.joint_offsets()
    s = apex_state(z)
    R = np.zeros(22)
    for q in range(9):
        stance = contacts[q]
        if bounds[q + 1] > bounds[q]:
            sol = solve_ivp(
                lambda _t, u, on=stance: flow(u, on, p),
                (bounds[q], bounds[q + 1]),
                s,
                method="DOP853",
                rtol=RTOL,
                atol=ATOL,
            )
            if not sol.success:
                raise RuntimeError(f"solve_ivp failed on [{bounds[q]}, {bounds[q + 1]}]: {sol.message}")
            s = sol.y[:, -1].copy()
        if q == 8:
            break
        e = events[q]
        leg = e // 2
        trig = (np.sin(s[2]), np.cos(s[2]), np.sin(s[2] + s[3 + leg]), np.cos(s[2] + s[3 + leg]))
        R[EVENTS.start + e] = g.foot_height(s[1], *trig, d[leg], p.l0)
        if e % 2 == 0:  # touchdown: the foot stops, the leg rate jumps
            s[10 + leg] = g.touchdown_rate(s[7], s[1], s[8], *trig, s[9], d[leg])
    R[APEX] = s[ZIDX] - z[APEX]
    R[PERIOD] = s[8]  # dy(T): the apex condition
    return R
