"""Where the joints and feet are: the model's geometry (:ref:`conventions`, "Coordinates"), in one place.

A joint sits at the signed offset ``d`` along the torso axis
(:meth:`quadgait.Params.joint_offsets`: ``-lb*L`` for the hip, ``(1-lb)*L``
for the shoulder), at ``(x + d cos(phi), y + d sin(phi))``; the foot of a leg
of length ``l`` and angle ``alpha`` is at ``joint + l (sin(theta),
-cos(theta))`` with ``theta = phi + alpha``. The kernels evaluate the same
formulas from :mod:`quadgait.model.derive` (the foot height is the event
condition); this module serves trajectories and figures.
"""

from __future__ import annotations

import numpy as np

from .params import IS_HIND, as_params


def joints(state, params=None) -> np.ndarray:
    """Hip and shoulder positions of a state (layout ``STATE_NAMES``): shape ``(2, 2)``, or ``(n, 2, 2)``."""
    p = as_params(params)
    s = np.asarray(state, dtype=float)
    x, y, phi = s[..., 0], s[..., 1], s[..., 2]
    c, sn = np.cos(phi), np.sin(phi)
    out = np.empty(s.shape[:-1] + (2, 2))
    for k, d in enumerate((-p.lb * p.L, (1.0 - p.lb) * p.L)):
        out[..., k, 0] = x + d * c
        out[..., k, 1] = y + d * sn
    return out


def feet(state, params=None, lengths=None) -> np.ndarray:
    """Foot positions ``(4, 2)`` (or ``(n, 4, 2)`` for ``n`` states), legs in LEGS order.

    Parameters
    ----------
    state : array_like, shape (14,) or (n, 14)
        Layout :data:`quadgait.model.layout.STATE_NAMES`.
    params : Params, optional
    lengths : array_like, shape (4,) or (n, 4), optional
        Leg lengths (rest length ``l0`` if omitted). The foot is put where the
        model puts it, also below the ground for a swinging leg.
    """
    p = as_params(params)
    s = np.asarray(state, dtype=float)
    ln = np.full(s.shape[:-1] + (4,), p.l0) if lengths is None else np.asarray(lengths, dtype=float)
    jt = joints(s, p)
    out = np.empty(s.shape[:-1] + (4, 2))
    for i in range(4):
        j = jt[..., 0 if IS_HIND[i] else 1, :]
        th = s[..., 2] + s[..., 3 + i]
        out[..., i, 0] = j[..., 0] + ln[..., i] * np.sin(th)
        out[..., i, 1] = j[..., 1] - ln[..., i] * np.cos(th)
    return out


__all__ = ["feet", "joints"]
