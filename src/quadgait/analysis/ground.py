"""Where the swinging feet go: ground clearance, and where a plain event detector would land them.

A swinging leg keeps its rest length and, by the model's convention
(:ref:`conventions`), touches down only at the time the gait prescribes. On most gaits
a foot swinging through the vertical passes below the ground; these
functions measure that.
"""

from __future__ import annotations

import numpy as np

from ..stride.trajectory import simulate


def clearance(z, params=None, samples: int = 800) -> float:
    """Lowest height of any swinging foot over the stride of ``Z`` (negative: below the ground).

    Stance feet are excluded; the touchdown and lift-off instants, where a
    foot is at height 0 by the event conditions, are included.
    """
    tr = simulate(z, params, samples=samples)
    heights = np.where(tr.contacts, np.inf, tr.foot[..., 1])
    return float(np.min(heights))


def early_crossings(z, params=None, samples: int = 800) -> np.ndarray:
    """For each leg, when its swinging foot first crosses the ground downwards before the prescribed touchdown.

    This is where a simulation that lands a foot at any ground crossing
    would put the touchdown instead. The search starts after the foot has
    been above the ground; a leg whose foot never dips below the ground
    before its touchdown gets ``nan``. Times are in ``[0, T)`` from the apex.

    Returns
    -------
    ndarray (4,), leg order LH, LF, RH, RF
    """
    tr = simulate(z, params, samples=samples)
    out = np.full(4, np.nan)
    for i in range(4):
        td = tr.event_times[2 * i]
        h = tr.foot[:, i, 1]
        swing = ~tr.contacts[:, i] & (tr.t < td)
        above = False
        for k in range(1, len(tr.t)):
            if not (swing[k] and swing[k - 1]):
                above = False
                continue
            if h[k - 1] > 1e-9:
                above = True
            if above and h[k - 1] > 0 >= h[k] and tr.t[k] < td - 1e-9:
                # linear interpolation between the two samples
                out[i] = tr.t[k - 1] + (tr.t[k] - tr.t[k - 1]) * h[k - 1] / (h[k - 1] - h[k])
                break
    return out


__all__ = ["clearance", "early_crossings"]
