"""One stride from the apex: the periodic-orbit residual and its exact Jacobian.

The unknown vector ``Z`` (22 entries) and the 22 equations follow :ref:`conventions`:

``Z = [dx, y, dy, phi, dphi, a_LH, da_LH, a_LF, da_LF, a_RH, da_RH, a_RF, da_RF,
td_LH, lo_LH, td_LF, lo_LF, td_RH, lo_RH, td_RF, lo_RF, T]`` at ``x(0) = 0``;

``R[0:13]``  periodicity: state at ``T`` minus state at 0, in the order of ``Z[0:13]``;
``R[13:21]`` foot height of each leg at its touchdown and lift-off, in the order of ``Z[13:21]``;
``R[21]``    apex condition ``dy(T)``.

(The book's eq. `residual`.)

Integration scheme
------------------
The stride is cut at the event times (taken modulo ``T``) into intervals of
fixed contact configuration, and each interval is integrated with the
explicit 8th-order Dormand-Prince method (DOP853 tableau) with ``n`` equal
steps that land exactly on the interval's ends. The step rule is

``n = ceil(duration * rate / C_STEP)`` with :data:`C_STEP` = 0.35 and

- in flight: ``rate = omega + |dphi0| + 1 + 0.4*|dx0|``;
- with legs in stance: ``rate = omega + |dphi0| + 1 + 4*|dx0|/min(y0, l0)
  + sqrt(sum_stance k_leg * (1 + d_max**2/J))``,

where ``omega = sqrt(omega2)``, ``dx0, y0, dphi0 = Z[0], Z[1], Z[4]`` and
``d_max`` is the larger joint offset. Each step resolves a fraction of the
fastest time scale of the interval: the swing oscillation (whose amplitude
grows with speed), the leg's sweep under a torso moving at ``dx0``, the
stance springs and pitch. On pronking and perturbed bounding states from
apex speed 1 to 10.5 this rule is within 3e-12 of a run with ten times
smaller steps (``benchmarks/bench_stride.py`` prints the difference from
the SciPy backend). The step count depends on ``Z`` only through these quantities, so the
discrete stride map is smooth between changes of ``n``; the exact Jacobian is
the derivative of this discrete map (the variational equations are
integrated with the same steps), including the event times and ``T``.

Flight
------
Intervals with no foot on the ground are integrated for the legs alone,
with the same steps (``quadgait.stride._flight``).

Coinciding events
-----------------
Legs paired by a gait's symmetry touch down and lift off together, so their
event times agree up to rounding and the intervals between them last a few
1e-16. Such an interval (shorter than :data:`DT_EULER`) takes one Euler step
instead of a DOP853 step: the same result to rounding, at the cost of one
right-hand side instead of twelve.
"""

from __future__ import annotations

import math

import numpy as np

from .._interrupt import check as check_interrupt
from .._kernel_cache import kernel
from ..model import layout
from ..model.dynamics import leg_height, leg_height_d, rhs, touchdown, touchdown_d
from ..model.layout import DPHI, DX, EVENTS, P_D, P_J, P_K, P_L0, P_OMEGA2, PERIOD, S_DY, Z_NAMES, ZIDX, Y, check_z
from ..model.params import as_params, packed
from ._flight import flight, flight_var
from ._steps import _NS, _euler, _left_multiply, _step, _step_var

#: Fraction of the fastest time scale resolved by one step (see module docstring).
C_STEP = 0.35
#: Most integration steps one stride may take. Gaits of the documented parameter ranges need a few hundred
#: (at most a few thousand); a ``Z`` that would need more is refused before integrating (:func:`check_stride`).
MAX_STEPS = 200_000
#: Event times must lie within this many periods of ``t = 0`` (beyond, wrapping them loses digits).
MAX_WRAPS = 1e4
#: Largest magnitude of an apex-state entry of ``Z`` (speeds, height, angles, rates; model units).
MAX_ENTRY = 1e6
#: Intervals shorter than this (in model time) take one Euler step instead of a DOP853 step. Legs paired by a
#: gait's symmetry share their event times up to rounding (a few 1e-16 apart), where a full step is wasted work.
#: The Euler step's error, about ``dt**2 |f'| |f|``, is below 1e-20 for a gait's rates (``|f'| |f|`` below 1e4).
DT_EULER = 1e-12
#: Step rule ``(C_STEP, weight of |dx0|/min(y0, l0) in stance, weight of |dx0| in flight)``.
STEP_RULE = np.array([C_STEP, 4.0, 0.4])
#: First event entry of ``Z`` and ``R`` (a plain int, so that numba compiles it as a constant).
_E0 = EVENTS.start
#: :func:`quadgait.model.layout.stance_at_start`, compiled for the kernels.
_stance_at_start = kernel(layout.stance_at_start)


# --------------------------------------------------------------------------- planning


@kernel
def _plan(z):
    """Wrapped event times, their wrap counts, processing order and the contacts at t = 0.

    Event ``e`` (0..7) is leg ``e // 2``'s touchdown (even ``e``) or lift-off (odd).
    """
    T = z[PERIOD]
    tau = np.empty(8)
    nwrap = np.empty(8)
    for e in range(8):
        raw = z[_E0 + e]
        w = math.floor(raw / T)
        te = raw - w * T
        if te >= T:  # rounding: raw just below a multiple of T
            te -= T
            w += 1.0
        if te < 0.0:
            te = 0.0
        tau[e] = te
        nwrap[e] = w
    order = np.argsort(tau, kind="mergesort")
    return tau, nwrap, order, _stance_at_start(tau)


@kernel
def intervals(z):
    """The stride of ``Z`` cut at its events: the one plan the residual, the trajectory and the SciPy reference follow.

    Returns ``(bounds, contacts, events, tau, nwrap)``:

    - ``bounds`` (10,): interval ``q`` (0..8) runs from ``bounds[q]`` to ``bounds[q + 1]``; ``bounds[0] = 0``,
      ``bounds[9] = T``;
    - ``contacts`` (9, 4) int: the legs on the ground (LH, LF, RH, RF) during interval ``q``;
    - ``events`` (8,) int: the event that ends interval ``q`` (``e`` is leg ``e // 2``'s touchdown for even
      ``e``, its lift-off for odd ``e``), so ``contacts[q + 1]`` is ``contacts[q]`` with that leg changed;
    - ``tau`` (8,): the event times wrapped into ``[0, T)``, in the order of ``Z[13:21]``;
    - ``nwrap`` (8,): how many periods each raw event time was wrapped by (``Z[13 + e] = tau[e] + nwrap[e] T``).

    Events that coincide keep the order of ``Z`` (a stable sort); the interval between them has length 0.
    """
    tau, nwrap, order, stance = _plan(z)
    bounds = np.empty(10)
    contacts = np.empty((9, 4), dtype=np.int64)
    events = np.empty(8, dtype=np.int64)
    bounds[0] = 0.0
    contacts[0] = stance
    for q in range(8):
        e = order[q]
        events[q] = e
        bounds[q + 1] = tau[e]
        contacts[q + 1] = contacts[q]
        contacts[q + 1, e // 2] = 1 if e % 2 == 0 else 0
    bounds[9] = z[PERIOD]
    return bounds, contacts, events, tau, nwrap


@kernel
def apply_event(s, e, P):
    """Event ``e`` of :func:`intervals` applied to the state ``s`` in place: a touchdown resets its leg's rate
    (:func:`quadgait.model.dynamics.touchdown`); at a lift-off nothing jumps."""
    if e % 2 == 0:
        touchdown(s, e // 2, P)


@kernel
def _nsteps(dt, stance, z, P, rule):
    """Number of equal DOP853 steps for an interval of length ``dt`` (module docstring).

    ``rule = (c, beta, gamma)``: see :data:`STEP_RULE`.
    """
    if dt <= 0.0:
        return 0
    rate = math.sqrt(P[P_OMEGA2]) + abs(z[DPHI]) + 1.0
    ks = 0.0
    dmax = max(abs(P[P_D]), abs(P[P_D + 1]))
    for i in range(4):
        if stance[i]:
            ks += P[P_K + i]
    if ks == 0.0:
        rate += rule[2] * abs(z[DX])
    else:
        rate += rule[1] * abs(z[DX]) / min(abs(z[Y]), P[P_L0]) + math.sqrt(ks * (1.0 + dmax * dmax / P[P_J]))
    return max(1, int(math.ceil(dt * rate / rule[0])))


# --------------------------------------------------------------------------- stride


@kernel
def _stride(z, P, want_jac, cstep):
    """Residual (22,) and, if ``want_jac``, its Jacobian (22, 22) of one stride."""
    bounds, contacts, events, _, nwrap = intervals(z)
    s = np.zeros(14)
    for i in range(13):
        s[ZIDX[i]] = z[i]
    R = np.zeros(22)
    Jac = np.zeros((22, 22))
    K = np.empty((_NS, 14))
    tmp = np.empty(14)
    if want_jac:
        S = np.zeros((14, 22))  # d s / d Z
        for i in range(13):
            S[ZIDX[i], i] = 1.0
        Phi = np.empty((14, 14))
        KP = np.empty((_NS, 14, 14))
        tmpP = np.empty((14, 14))
        Aj = np.empty((7, 14))
        G = np.empty((14, 14))
        fm = np.empty(14)
        fp = np.empty(14)
        col = np.empty(14)
        KM = np.empty((_NS, 4, 2, 3))
        M = np.empty((4, 2, 3))
        TM = np.empty((2, 3))
    else:
        S = np.zeros((1, 1))
        Phi = S
        KP = np.zeros((1, 1, 1))
        tmpP = S
        Aj = S
        G = S
        fm = tmp
        fp = tmp
        col = tmp
        KM = np.zeros((1, 1, 1, 1))
        M = KP
        TM = S
    KL = np.empty((_NS, 8))
    for q in range(9):
        stance = contacts[q]
        dt = bounds[q + 1] - bounds[q]
        n = _nsteps(dt, stance, z, P, cstep)
        if 0.0 < dt < DT_EULER:
            _euler(s, S, dt, stance, P, want_jac, K, Phi, Aj, G)
        elif n > 0 and stance[0] + stance[1] + stance[2] + stance[3] == 0:
            if want_jac:
                flight_var(s, S, dt, n, P, KL, KM, M, TM)
            else:
                flight(s, dt, n, P, KL)
        elif n > 0:
            h = dt / n
            if want_jac:
                Phi[:, :] = 0.0
                for i in range(14):
                    Phi[i, i] = 1.0
                for _ in range(n):
                    _step_var(s, Phi, h, stance, P, K, KP, tmp, tmpP, Aj)
                _left_multiply(Phi, S, G)
            else:
                for _ in range(n):
                    _step(s, h, stance, P, K, tmp)
        if q == 8:
            break
        e = events[q]
        leg = e // 2
        R[_E0 + e] = leg_height(s, leg, P)
        if not want_jac:
            apply_event(s, e, P)
            continue
        gh = leg_height_d(s, leg, P)
        rhs(s, stance, P, fm)
        for c in range(22):
            Jac[_E0 + e, c] = gh[1] * S[1, c] + gh[2] * S[2, c] + gh[3] * S[3 + leg, c]
        # moving the event time moves the evaluation point along the pre-event flow
        Jac[_E0 + e, _E0 + e] += gh[1] * fm[1] + gh[2] * fm[2] + gh[3] * fm[3 + leg]
        if e % 2 == 0:  # touchdown: the reset's Jacobian G, and d s+ / d tau = G f- - f+
            touchdown_d(s, leg, P, G)
            rhs(s, contacts[q + 1], P, fp)
            _left_multiply(G, S, Phi)
            for r in range(14):
                acc = -fp[r]
                for c in range(14):
                    acc += G[r, c] * fm[c]
                col[r] = acc
            for r in range(14):
                S[r, _E0 + e] += col[r]
        else:  # lift-off: nothing jumps, the vector field changes
            rhs(s, contacts[q + 1], P, fp)
            for r in range(14):
                S[r, _E0 + e] += fm[r] - fp[r]
    for i in range(13):
        R[i] = s[ZIDX[i]] - z[i]
    R[PERIOD] = s[S_DY]
    if want_jac:
        rhs(s, contacts[8], P, fp)
        for r in range(14):
            S[r, PERIOD] += fp[r]
        for i in range(13):
            for c in range(22):
                Jac[i, c] = S[ZIDX[i], c]
            Jac[i, i] -= 1.0
        for c in range(22):
            Jac[PERIOD, c] = S[S_DY, c]
        # wrapped event times: tau = raw - nwrap*T, so d tau / d T = -nwrap
        for e in range(8):
            if nwrap[e] != 0.0:
                for r in range(22):
                    Jac[r, PERIOD] -= nwrap[e] * Jac[r, _E0 + e]
    return R, Jac


# --------------------------------------------------------------------------- public API


@kernel
def _step_bound(z, P, rule):
    """:func:`step_bound` for the packed parameters ``P``."""
    dmax = max(abs(P[P_D]), abs(P[P_D + 1]))
    springs = math.sqrt((P[P_K] + P[P_K + 1] + P[P_K + 2] + P[P_K + 3]) * (1.0 + dmax * dmax / P[P_J]))
    base = math.sqrt(P[P_OMEGA2]) + abs(z[DPHI]) + 1.0
    flight = base + rule[2] * abs(z[DX])
    stance = base + rule[1] * abs(z[DX]) / min(abs(z[Y]), P[P_L0]) + springs
    return z[PERIOD] * max(flight, stance) / rule[0] + 9.0


@kernel
def _limits(z, P, rule):
    """The first limit of :func:`check_stride` that ``z`` breaks, as ``(code, index, steps)``; code 0: none.

    Codes: 1 the height ``z[1]`` is not positive, 2 entry ``index`` of the
    apex state is beyond :data:`MAX_ENTRY`, 3 event ``index`` lies beyond
    :data:`MAX_WRAPS` periods, 4 more than :data:`MAX_STEPS` steps.
    """
    if not z[Y] > 0:
        return 1, Y, 0.0
    for i in range(_E0):
        if abs(z[i]) > MAX_ENTRY:
            return 2, i, 0.0
    for i in range(_E0, PERIOD):
        if abs(z[i]) > MAX_WRAPS * z[PERIOD]:
            return 3, i, 0.0
    n = _step_bound(z, P, rule)
    if not n <= MAX_STEPS:
        return 4, 0, n
    return 0, 0, n


def step_bound(z, params) -> float:
    """An upper bound of the integration steps of the stride of ``Z`` (the step rule with all legs in stance)."""
    return float(_step_bound(np.asarray(z, dtype=float), packed(as_params(params)), STEP_RULE))


def check_stride(z, params=None) -> np.ndarray:
    """Validate ``Z`` for a stride (:func:`quadgait.model.layout.check_z`) and bound the work it asks for.

    Raises
    ------
    ValueError
        If ``Z`` is not 22 finite real numbers with ``T > 0``; if the apex
        height ``y = Z[1]`` is not positive (the torso at or below the
        ground); if an entry of the apex state is beyond :data:`MAX_ENTRY`;
        if an event time lies more than :data:`MAX_WRAPS` periods from
        ``t = 0``; or if the stride would need more than
        :data:`MAX_STEPS` integration steps (a period, speed or pitch rate
        far outside any gait's).
    """
    z = check_z(z)
    code, i, n = _limits(z, packed(as_params(params)), STEP_RULE)
    if code == 0:
        return z
    if code == 1:
        raise ValueError(f"the apex height y = Z[1] must be > 0 (the torso above the ground), got {z[Y]!r}")
    if code == 2:
        raise ValueError(f"Z[{i}] ({Z_NAMES[i]}) = {z[i]!r} is beyond {MAX_ENTRY:g}, far outside any gait's")
    if code == 3:
        raise ValueError(
            f"event times must lie within {MAX_WRAPS:g} periods of t = 0; Z[{i}] = {z[i]!r} with T = {z[PERIOD]!r}"
        )
    raise ValueError(  # code 4
        f"this Z would take about {n:.3g} integration steps per stride (at most {MAX_STEPS} are allowed): "
        f"T = {z[PERIOD]:.4g}, apex speed {z[DX]:.4g}, pitch rate {z[DPHI]:.4g}, height {z[Y]:.4g} are far "
        "outside any gait's"
    )


def residual(z, params=None, backend: str = "numba") -> np.ndarray:
    """The 22 periodic-orbit equations at ``Z`` (:ref:`conventions`).

    Parameters
    ----------
    z : array_like, shape (22,)
        Unknowns in the book's layout (:data:`quadgait.model.layout.Z_NAMES`); event times outside
        ``[0, T)`` are wrapped modulo ``T``.
    params : Params, optional
        Model parameters (defaults if omitted).
    backend : {"numba", "scipy"}
        ``"numba"``: the compiled fixed-step DOP853 integrator (module
        docstring). ``"scipy"``: ``scipy.integrate.solve_ivp`` with DOP853 at
        ``rtol = atol = 1e-12``, the readable reference.

    Returns
    -------
    ndarray, shape (22,)
        Periodicity (13, in the order of ``Z[0:13]``), foot heights at the 8
        events (in the order of ``Z[13:21]``), and ``dy(T)``.

    Examples
    --------
    >>> import quadgait
    >>> z = quadgait.hopping_in_place(apex_height=1.2)
    >>> bool(abs(quadgait.residual(z)).max() < 1e-9)
    True

    Raises
    ------
    ValueError
        For a ``Z`` that is not a stride (:func:`check_stride`), bad ``params`` or ``backend``.
    """
    p = as_params(params)
    z = check_stride(z, p)
    if backend == "numba":
        check_interrupt()
        return _stride(z, packed(p), False, STEP_RULE)[0]
    if backend == "scipy":
        from .scipy_backend import residual_scipy  # imported here: SciPy's solve_ivp costs start-up time

        return residual_scipy(z, p)
    raise ValueError(f"backend must be 'numba' or 'scipy', got {backend!r}")


def residual_and_jacobian(z, params=None):
    """Residual (22,) and exact Jacobian (22, 22) from one integration; see :func:`jacobian`."""
    p = as_params(params)
    check_interrupt()
    R, J = _stride(check_stride(z, p), packed(p), True, STEP_RULE)
    return R, J


def jacobian(z, params=None) -> np.ndarray:
    """Exact Jacobian ``dR/dZ`` of :func:`residual`, shape (22, 22).

    Computed from the variational equations integrated with the stride by
    the same DOP853 steps (so it is the derivative of the discrete residual),
    with the jumps of the sensitivities at touchdowns, the derivatives with
    respect to every event time (``G f- - f+`` at an event) and to ``T``
    (the flow at the end, and ``-floor(raw/T)`` for wrapped event times).
    """
    return residual_and_jacobian(z, params)[1]


__all__ = [
    "C_STEP",
    "DT_EULER",
    "MAX_ENTRY",
    "MAX_STEPS",
    "MAX_WRAPS",
    "STEP_RULE",
    "apply_event",
    "check_stride",
    "intervals",
    "jacobian",
    "residual",
    "residual_and_jacobian",
    "step_bound",
]
