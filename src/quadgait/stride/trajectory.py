"""One stride sampled for looking at it: :func:`simulate` and the :class:`Trajectory` it returns.

The integration is the scheme of :mod:`quadgait.stride.orbit` (same steps, same
events), with every step node recorded, both sides of every event, and at
least ``samples`` points over the stride.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import positive_int
from .._interrupt import check as check_interrupt
from .._kernel_cache import kernel
from ..model.dynamics import energy_kernel, leg_length_force
from ..model.kinematics import feet
from ..model.layout import PERIOD, ZIDX
from ..model.params import as_params, packed
from .orbit import _NS, STEP_RULE, _nsteps, _step, apply_event, check_stride, intervals

#: Most samples :func:`simulate` records over one stride.
MAX_SAMPLES = 1_000_000


@kernel(contract=False)
def _record(z, P, min_steps, cstep):
    """States at every step node of a stride (both sides of each event), contacts and times."""
    bounds, contacts, events, tau, _ = intervals(z)
    T = bounds[9]
    counts = np.zeros(9, dtype=np.int64)
    for q in range(9):
        dt = bounds[q + 1] - bounds[q]
        n = _nsteps(dt, contacts[q], z, P, cstep)
        nmin = int(math.ceil(min_steps * dt / T)) if dt > 0.0 else 0
        counts[q] = max(n, nmin)
    npts = 1 + counts.sum() + 8
    ts = np.empty(npts)
    ss = np.empty((npts, 14))
    cs = np.empty((npts, 4), dtype=np.int64)
    ev = np.empty((8, 14))
    s = np.zeros(14)
    for i in range(13):
        s[ZIDX[i]] = z[i]
    K = np.empty((_NS, 14))
    tmp = np.empty(14)
    k = 0
    ts[k] = 0.0
    ss[k] = s
    cs[k] = contacts[0]
    k += 1
    for q in range(9):
        t, t_next = bounds[q], bounds[q + 1]
        n = counts[q]
        if n > 0:
            h = (t_next - t) / n
            for j in range(n):
                _step(s, h, contacts[q], P, K, tmp)
                ts[k] = t_next if j == n - 1 else t + (j + 1) * h
                ss[k] = s
                cs[k] = contacts[q]
                k += 1
        if q == 8:
            break
        e = events[q]
        ev[e] = s
        apply_event(s, e, P)
        ts[k] = t_next
        ss[k] = s
        cs[k] = contacts[q + 1]
        k += 1
    return ts[:k], ss[:k], cs[:k], ev, tau


@dataclass(frozen=True)
class Trajectory:
    """One simulated stride.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times; each event appears twice (just before and just after).
    state : ndarray, shape (n, 14)
        Full state, layout :data:`quadgait.model.layout.STATE_NAMES`.
    contacts : ndarray of bool, shape (n, 4)
        Legs on the ground (LH, LF, RH, RF) after each sample.
    event_times : ndarray, shape (8,)
        Event times wrapped into ``[0, T)``, order of ``Z[13:21]``.
    event_states : ndarray, shape (8, 14)
        State at each event, before any reset.
    leg_lengths : ndarray, shape (n, 4)
        Leg lengths (``l0`` in the air, joint height over ``cos(phi+alpha)`` on the ground).
    grf : ndarray, shape (n, 4, 2)
        Ground reaction force ``(Fx, Fy)`` on each foot (zero in the air).
    foot : ndarray, shape (n, 4, 2)
        Foot positions ``(x, y)``, where the model puts them (a swinging foot may be below ground).
    energy : ndarray, shape (n,)
        Total energy (eq. `energy`).
    T : float
        Stride period.
    """

    t: np.ndarray
    state: np.ndarray
    contacts: np.ndarray
    event_times: np.ndarray
    event_states: np.ndarray
    leg_lengths: np.ndarray
    grf: np.ndarray
    foot: np.ndarray
    energy: np.ndarray
    T: float

    def keyframe_samples(self, times=None):
        """The samples to draw as keyframes, and the legs on the ground in each.

        ``times`` defaults to the apex and every event, in time order. Returns
        ``(indices, contacts)``: one sample index per time (the last sample
        at or before it) and a ``(len(times), 4)`` bool array. At an event
        the sample appears twice; a foot on the ground on either side of it
        counts as standing, so a touchdown keyframe shows the foot down.
        """
        if times is None:
            times = np.unique(np.r_[0.0, np.sort(self.event_times)])
        idx = np.searchsorted(self.t, np.asarray(times, dtype=float), side="right") - 1
        idx = np.clip(idx, 0, len(self.t) - 1)
        on = self.contacts[idx].copy()
        for k, i in enumerate(idx):
            if i > 0 and self.t[i - 1] == self.t[i]:
                on[k] |= self.contacts[i - 1]
        return idx, on


def simulate(z, params=None, samples: int = 400) -> Trajectory:
    """Simulate one stride from the apex state in ``Z`` with the event times in ``Z``.

    Parameters
    ----------
    z : array_like, shape (22,)
    params : Params, optional
    samples : int
        Minimum number of points over the stride (more where the step rule
        asks for more); the integration is the same scheme as :func:`quadgait.stride.orbit.residual`.
    """
    p = as_params(params)
    z = check_stride(z, p)
    samples = positive_int("samples", samples)
    if samples > MAX_SAMPLES:
        raise ValueError(f"samples must be at most {MAX_SAMPLES}, got {samples}")
    P = packed(p)
    check_interrupt()
    t, s, c, ev, tau = _record(z, P, samples, STEP_RULE)
    return assemble(t, s, c, tau, ev, float(z[PERIOD]), p)


def assemble(t, state, contacts, event_times, event_states, T, params) -> Trajectory:
    """Assemble a :class:`Trajectory` from sampled states: leg lengths, ground forces, feet and energy."""
    p = as_params(params)
    P = packed(p)
    c = np.asarray(contacts).astype(np.int64)
    n = len(t)
    lengths = np.full((n, 4), p.l0)
    grf = np.zeros((n, 4, 2))
    en = np.empty(n)
    for k in range(n):
        sk = state[k]
        for i in range(4):
            if c[k, i]:
                ln, fx, fy = leg_length_force(sk, i, P)
                lengths[k, i] = ln
                grf[k, i] = (fx, fy)
        en[k] = energy_kernel(sk, c[k], P)
    foot = feet(state, p, lengths)
    return Trajectory(t, state, c.astype(bool), event_times, event_states, lengths, grf, foot, en, float(T))


__all__ = ["MAX_SAMPLES", "Trajectory", "assemble", "simulate"]
