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
from ..model.layout import APEX, EVENTS, PERIOD, ZIDX, apex_state, event_times, stance_at_start
from ..model.params import Params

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
    """The 22 equations (:ref:`conventions`), integrating with SciPy (``z`` already validated)."""
    T = z[PERIOD]
    tau = event_times(z)
    d = p.joint_offsets()
    stance = [bool(v) for v in stance_at_start(tau)]
    s = apex_state(z)
    R = np.zeros(22)
    t = 0.0
    for e in list(np.argsort(tau, kind="stable")) + [None]:
        t_next = T if e is None else tau[e]
        if t_next > t:
            sol = solve_ivp(
                lambda _t, u: flow(u, stance, p),
                (t, t_next),
                s,
                method="DOP853",
                rtol=RTOL,
                atol=ATOL,
            )
            if not sol.success:
                raise RuntimeError(f"solve_ivp failed on [{t}, {t_next}]: {sol.message}")
            s = sol.y[:, -1].copy()
            t = t_next
        if e is None:
            break
        leg = e // 2
        trig = (np.sin(s[2]), np.cos(s[2]), np.sin(s[2] + s[3 + leg]), np.cos(s[2] + s[3 + leg]))
        R[EVENTS.start + e] = g.foot_height(s[1], *trig, d[leg], p.l0)
        if e % 2 == 0:  # touchdown: the foot stops, the leg rate jumps
            s[10 + leg] = g.touchdown_rate(s[7], s[1], s[8], *trig, s[9], d[leg])
            stance[leg] = True
        else:
            stance[leg] = False
    R[APEX] = s[ZIDX] - z[APEX]
    R[PERIOD] = s[8]  # dy(T): the apex condition
    return R
