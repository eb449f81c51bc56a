"""Event-driven replay: simulate from an apex with the events found by the motion, not prescribed.

Events
------
- **lift-off** of a stance leg when its length returns to ``l0`` (its spring
  force falls to zero), lengthening;
- **touchdown** of a swinging leg when its foot reaches the ground,
  descending, under one of two rules:

  ``"one-touchdown"`` (the model's convention, :ref:`conventions`): each leg touches
  down once per stride, after its foot has come back above the ground. A
  swinging foot that passes below the ground while its leg swings forward
  through the vertical is not a touchdown; the foot comes back up and lands
  on its next descent, with the leg swinging back. In the replay this is the
  causal test "a descending ground crossing counts only while the leg's
  absolute angle ``theta = phi + alpha`` is not increasing" (``theta'`` at
  most :data:`SWING_RATE`, so that legs at rest, as in hopping in place,
  where ``theta'`` is zero up to rounding, land); on every gait of the
  atlas the forward swing-through crossings have ``theta' > 0`` and the
  prescribed touchdowns ``theta' <= 0`` (tested).

  ``"any-crossing"``: touchdown at any descending ground crossing of a
  swinging foot, as a plain event-detecting simulation would do.

- the stride ends at the next **apex** (``dy`` through 0 from above) after
  every leg has touched down once and the contacts are those of the start
  (an apex of the torso during an overlap of stance phases does not count).

Integration: ``scipy.integrate.solve_ivp`` (DOP853, ``rtol = atol = 1e-12``)
with the compiled right-hand side, restarted at every event.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from .._checks import positive_float, positive_int
from .._interrupt import check as check_interrupt
from ..engine.errors import ContinuationError
from ..model.dynamics import leg_height, leg_length_force, rhs, touchdown
from ..model.layout import PERIOD, S_DY, apex_state, event_times, stance_at_start
from ..model.params import as_params, packed
from .orbit import check_stride
from .trajectory import Trajectory, assemble

RULES = ("one-touchdown", "any-crossing")
#: Most strides one call of :func:`replay` simulates.
MAX_STRIDES = 1000
#: Events closer than this to the start of an integration segment belong to the event that started it.
_START = 1e-9
#: Tolerances of ``solve_ivp`` (DOP853) between events.
_RTOL = _ATOL = 1e-12
#: Index of the apex event in the list passed to ``solve_ivp`` (after one event per leg).
_APEX = 4


def _flow(P, stance):
    ds = np.empty(14)

    def f(_t, s):
        check_interrupt()
        rhs(s, stance, P, ds)
        return ds.copy()

    return f


def _at_event(s, leg, stance, P, l0, tol=1e-8) -> bool:
    """Whether ``leg``'s event function is zero at ``s`` (within ``tol``) and crossing in its event's direction.

    ``tol`` is where another leg's event counts as the same instant: the gaits stored at junction A, within 1e-9
    of pronking, land their pairs 2e-9 apart in foot height, and a leg found at 1e-9 below the ground after the
    other's touchdown would never land (its event function starts past its root)."""
    ds = np.empty(14)
    rhs(s, stance, P, ds)
    h = 1e-7
    if stance[leg]:
        g0 = leg_length_force(s, leg, P)[0] - l0
        g1 = leg_length_force(s + h * ds, leg, P)[0] - l0
        return abs(g0) < tol and g1 > g0
    g0 = leg_height(s, leg, P)
    g1 = leg_height(s + h * ds, leg, P)
    return abs(g0) < tol and g1 < g0


#: A descending foot whose leg's absolute angle grows faster than this (rad per unit time) swings through below
#: the ground (rule ``"one-touchdown"``); at or below it, it lands. Zero but for rounding at hopping in place.
SWING_RATE = 1e-8


class _Events:
    """The event functions of the replay, built once: lift-off and touchdown per leg, and the apex."""

    def __init__(self, P, l0):
        self.liftoff, self.touchdown = [], []
        for i in range(4):

            def lift(_t, u, i=i):
                return leg_length_force(u, i, P)[0] - l0  # the leg is back at rest length

            def land(_t, u, i=i):
                return leg_height(u, i, P)  # the foot reaches the ground

            lift.direction, lift.terminal = 1.0, True
            land.direction, land.terminal = -1.0, True
            self.liftoff.append(lift)
            self.touchdown.append(land)

        def apex(_t, u):
            return u[S_DY]

        apex.direction, apex.terminal = -1.0, True
        self.apex = apex

    def watched(self, stance) -> list:
        """The events to watch in a contact configuration: one per leg (index = leg), then the apex."""
        return [self.liftoff[i] if stance[i] else self.touchdown[i] for i in range(4)] + [self.apex]


class _Recorder:
    """Samples of the replay, and the first stride's first event of each kind per leg."""

    def __init__(self, s, stance):
        self.t, self.s, self.c = [0.0], [s.copy()], [stance.copy()]
        self.ev_times = np.full(8, np.nan)
        self.ev_states = np.full((8, 14), np.nan)

    def add(self, t, s, stance):
        self.t.append(t)
        self.s.append(s.copy())
        self.c.append(stance.copy())

    def add_many(self, ts, ss, stance):
        self.t.extend(ts)
        self.s.extend(ss)
        self.c.extend([stance.copy()] * len(ts))


def _first_event(sol, t):
    """``(time, event index, state)`` of the first event after the one that started the segment, or ``None``."""
    first = None
    for k, te in enumerate(sol.t_events):
        for j, tk in enumerate(te):
            if tk - t > _START and (first is None or tk < first[0]):
                first = (tk, k, sol.y_events[k][j])
                break
    return first


def _apply_events(s, k, stance, touched, rule, P, l0):
    """Apply the event of leg ``k`` at ``s`` and any other leg's event at the same instant, in place.

    Pronking lands all four legs together, bounding a pair. Returns the
    event indices (``2 leg`` touchdown, ``2 leg + 1`` lift-off) applied,
    with the state before them.
    """
    pre = s.copy()
    applied = []
    for leg in [k] + [i for i in range(4) if i != k]:
        if leg != k and not _at_event(pre, leg, stance, P, l0):
            continue
        if stance[leg]:
            stance[leg] = 0
            applied.append(2 * leg + 1)
            continue
        theta_dot = pre[9] + pre[10 + leg]
        if rule == "one-touchdown" and (touched[leg] or theta_dot > SWING_RATE):
            continue  # swinging through below the ground, or landed already this stride
        touchdown(s, leg, P)
        stance[leg] = 1
        touched[leg] = True
        applied.append(2 * leg)
    return applied, pre


def _segment(rec, events, P, stance, s, t, horizon):
    """Integrate from ``(t, s)`` to the next event (or ``horizon``); record the samples before it."""
    sol = solve_ivp(
        _flow(P, stance.copy()), (t, horizon), s, method="DOP853", rtol=_RTOL, atol=_ATOL, events=events.watched(stance)
    )
    first = _first_event(sol, t)
    stop = first[0] if first is not None else sol.t[-1]
    keep = (sol.t > t) & (sol.t < stop)
    rec.add_many(list(sol.t[keep]), list(sol.y[:, keep].T), stance)
    return sol, first


def _stride(rec, events, P, p, stance, stance0, s, t, T, rule, stride, t_max_factor, t_end):
    """Replay one apex-to-apex stride from ``(t, s)``; returns the time and state where it ends."""
    touched = [False] * 4
    horizon = t + t_max_factor * T
    if t_end is not None:
        horizon = min(horizon, t_end)
    no_apex = f"replay: stride {stride + 1} found no apex within {t_max_factor:g} T"
    while True:
        if t_end is not None and t >= t_end:
            return t, s
        if t >= horizon:
            raise ContinuationError(no_apex)
        sol, first = _segment(rec, events, P, stance, s, t, horizon)
        if first is None:
            if t_end is not None and sol.status == 0 and sol.t[-1] >= t_end:
                t, s = sol.t[-1], sol.y[:, -1].copy()
                rec.add(t, s, stance)
                return t, s
            if sol.status == 1:
                # only the event that started the segment fired: step past it without events
                nudge = solve_ivp(
                    _flow(P, stance.copy()), (t, t + 1e3 * _START), s, method="DOP853", rtol=_RTOL, atol=_ATOL
                )
                t, s = nudge.t[-1], nudge.y[:, -1].copy()
                rec.add(t, s, stance)
                continue
            if sol.status == 0:
                raise ContinuationError(no_apex)
            raise ContinuationError(f"replay: integration failed at t = {sol.t[-1]:.4f} ({sol.message})")
        t, k, s = first[0], first[1], first[2].copy()
        rec.add(t, s, stance)
        if k == _APEX:  # the stride ends here once every leg has landed and the contacts are back
            if all(touched) and np.array_equal(stance, stance0):
                return t, s
            continue
        applied, pre = _apply_events(s, k, stance, touched, rule, P, p.l0)
        for e in applied:
            if stride == 0 and math.isnan(rec.ev_times[e]):
                rec.ev_times[e] = t
                rec.ev_states[e] = pre
        if applied:
            rec.add(t, s, stance)


def replay(
    z, params=None, strides: int = 1, rule: str = "one-touchdown", t_max_factor: float = 3.0, t_end: float | None = None
) -> Trajectory:
    """Replay ``strides`` strides from the apex state in ``z`` with events found by root finding.

    Only the apex state (``Z[0:13]``) and, for legs on the ground at the
    apex, which legs are in stance (from ``Z``'s event times) are taken from
    ``z``; everything else is found from the motion (module docstring).

    Parameters
    ----------
    z : array_like, shape (22,)
    params : Params, optional
    strides : int
        Number of apex-to-apex strides to simulate.
    rule : {"one-touchdown", "any-crossing"}
    t_max_factor : float
        Give up on a stride after ``t_max_factor * Z[21]`` without an apex.
    t_end : float, optional
        Stop at this time even if the strides are not complete (to look at
        the beginning of a replay that goes wrong).

    Returns
    -------
    Trajectory
        Samples at the integrator's steps and both sides of every event;
        ``event_times`` and ``event_states`` hold the first stride's first
        touchdown and lift-off of each leg (``nan`` if missing), ``T`` the
        duration of the replay.

    Raises
    ------
    ValueError
        For a bad ``z`` (:func:`quadgait.stride.orbit.check_stride`), ``strides``
        (a positive integer, at most :data:`MAX_STRIDES`), ``rule``,
        ``t_max_factor`` or ``t_end`` (positive numbers).
    ContinuationError
        If a stride does not end at an apex within ``t_max_factor * T``.
    """
    p = as_params(params)
    z = check_stride(z, p)
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    strides = positive_int("strides", strides)
    if strides > MAX_STRIDES:
        raise ValueError(f"strides must be at most {MAX_STRIDES}, got {strides}")
    t_max_factor = positive_float("t_max_factor", t_max_factor)
    if t_end is not None:
        t_end = positive_float("t_end", t_end)
    P = packed(p)
    T = z[PERIOD]
    stance = stance_at_start(event_times(z))
    stance0 = stance.copy()
    s = apex_state(z)
    rec = _Recorder(s, stance)
    events = _Events(P, p.l0)
    t = 0.0
    for stride in range(strides):
        t, s = _stride(rec, events, P, p, stance, stance0, s, t, T, rule, stride, t_max_factor, t_end)
        if t_end is not None and t >= t_end:
            break
    t_arr = np.array(rec.t)
    return assemble(t_arr, np.array(rec.s), np.array(rec.c, dtype=bool), rec.ev_times, rec.ev_states, t_arr[-1], p)


__all__ = ["MAX_STRIDES", "RULES", "SWING_RATE", "replay"]
