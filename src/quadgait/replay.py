"""Event-driven replay: simulate from an apex with the events found by the motion, not prescribed.

Events
------
- **lift-off** of a stance leg when its length returns to ``l0`` (its spring
  force falls to zero), lengthening;
- **touchdown** of a swinging leg when its foot reaches the ground,
  descending, under one of two rules:

  ``"one-touchdown"`` (the model's convention, MODEL.md): each leg touches
  down once per stride, after its foot has come back above the ground. A
  swinging foot that passes below the ground while its leg swings forward
  through the vertical is not a touchdown; the foot comes back up and lands
  on its next descent, with the leg swinging back. In the replay this is the
  causal test "a descending ground crossing counts only while the leg's
  absolute angle ``theta = phi + alpha`` is decreasing"; on every gait of
  the atlas the forward swing-through crossings have ``theta' > 0`` and the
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

from .dynamics import ZIDX, leg_height, leg_length_force, rhs, touchdown
from .params import as_params
from .stride import Trajectory, _packed, check_z, trajectory

RULES = ("one-touchdown", "any-crossing")
#: Events closer than this to the start of an integration segment belong to the event that started it.
_START = 1e-9


def _flow(P, stance):
    ds = np.empty(14)

    def f(_t, s):
        rhs(s, stance, P, ds)
        return ds.copy()

    return f


def _at_event(s, leg, stance, P, l0, tol=1e-9) -> bool:
    """Whether ``leg``'s event function is zero at ``s`` and crossing in its event's direction."""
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
        For a bad ``z``, ``strides`` or ``rule``.
    RuntimeError
        If a stride does not end at an apex within ``t_max_factor * T``.
    """
    z = check_z(z)
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if isinstance(strides, bool) or not isinstance(strides, (int, np.integer)) or strides < 1:
        raise ValueError(f"strides must be a positive integer, got {strides!r}")
    p = as_params(params)
    P = _packed(p)
    T = z[21]
    tau = np.mod(z[13:21], T)
    stance = np.array([1 if tau[2 * i] > tau[2 * i + 1] else 0 for i in range(4)], dtype=np.int64)
    stance0 = stance.copy()
    s = np.zeros(14)
    s[ZIDX] = z[:13]
    ts, ss, cs = [0.0], [s.copy()], [stance.copy()]
    ev_times = np.full(8, np.nan)
    ev_states = np.full((8, 14), np.nan)
    t = 0.0
    for stride in range(int(strides)):
        touched = [False] * 4
        t_stride = t
        while True:
            events = []
            for i in range(4):
                if stance[i]:

                    def g(_t, u, i=i):
                        return leg_length_force(u, i, P)[0] - p.l0

                    g.direction = 1.0
                else:

                    def g(_t, u, i=i):
                        return leg_height(u, i, P)

                    g.direction = -1.0
                g.terminal = True
                events.append(g)

            def apex(_t, u):
                return u[8]

            apex.direction = -1.0
            apex.terminal = True
            events.append(apex)
            horizon = t_stride + t_max_factor * T
            if t_end is not None:
                if t >= t_end:
                    break
                horizon = min(horizon, t_end)
            if t >= horizon:
                raise RuntimeError(f"replay: stride {stride + 1} found no apex within {t_max_factor:g} T")
            sol = solve_ivp(
                _flow(P, stance.copy()), (t, horizon), s, method="DOP853", rtol=1e-12, atol=1e-12, events=events
            )
            # the first event that is not the one that started this segment
            first = None
            for k, te in enumerate(sol.t_events):
                for j, tk in enumerate(te):
                    if tk - t > _START and (first is None or tk < first[0]):
                        first = (tk, k, sol.y_events[k][j])
                        break
            # keep the integrator's samples up to the event
            stop = first[0] if first is not None else sol.t[-1]
            keep = (sol.t > t) & (sol.t < stop)
            ts.extend(sol.t[keep])
            ss.extend(sol.y[:, keep].T)
            cs.extend([stance.copy()] * int(keep.sum()))
            if first is None and t_end is not None and sol.status == 0 and sol.t[-1] >= t_end:
                t, s = sol.t[-1], sol.y[:, -1].copy()
                ts.append(t)
                ss.append(s.copy())
                cs.append(stance.copy())
                break
            if first is None:
                if sol.status == 1:
                    # only the event that started the segment fired: step past it without events
                    nudge = solve_ivp(
                        _flow(P, stance.copy()), (t, t + 1e3 * _START), s, method="DOP853", rtol=1e-12, atol=1e-12
                    )
                    t, s = nudge.t[-1], nudge.y[:, -1].copy()
                    ts.append(t)
                    ss.append(s.copy())
                    cs.append(stance.copy())
                    continue
                if sol.status == 0:
                    raise RuntimeError(f"replay: stride {stride + 1} found no apex within {t_max_factor:g} T")
                raise RuntimeError(f"replay: integration failed at t = {sol.t[-1]:.4f} ({sol.message})")
            t, k, s = first[0], first[1], first[2].copy()
            ts.append(t)
            ss.append(s.copy())
            cs.append(stance.copy())
            if k == 4:  # apex: the stride ends here once every leg has landed and the contacts are back
                if all(touched) and np.array_equal(stance, stance0):
                    break
                continue
            # the event that stopped the integration, and any other leg's event at the same instant
            # (pronking lands all four legs together, bounding a pair)
            pre = s.copy()
            changed = False
            for leg in [k] + [i for i in range(4) if i != k]:
                if leg != k and not _at_event(pre, leg, stance, P, p.l0):
                    continue
                if stance[leg]:
                    stance[leg] = 0
                    e = 2 * leg + 1
                else:
                    theta_dot = pre[9] + pre[10 + leg]
                    if rule == "one-touchdown" and (touched[leg] or theta_dot > 0):
                        continue  # swinging through below the ground, or landed already this stride
                    touchdown(s, leg, P)
                    stance[leg] = 1
                    touched[leg] = True
                    e = 2 * leg
                changed = True
                if stride == 0 and math.isnan(ev_times[e]):
                    ev_times[e] = t
                    ev_states[e] = pre
            if changed:
                ts.append(t)
                ss.append(s.copy())
                cs.append(stance.copy())
    t_arr = np.array(ts)
    return trajectory(t_arr, np.array(ss), np.array(cs, dtype=bool), ev_times, ev_states, t_arr[-1], p)


__all__ = ["RULES", "replay"]
