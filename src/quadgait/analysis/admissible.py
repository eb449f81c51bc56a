"""How physical each family's gaits are: stance forces, leg lengths, swing-foot clearance, and the replay.

The periodic-orbit problem asks only for periodicity and the event
conditions (:ref:`conventions`). A solution may still

- have a stance leg that **pulls** on the ground (spring force
  ``k_leg (l0 - l) < 0``, a leg longer than its rest length: the model does
  not forbid it);
- compress its legs far (the **stance leg length** range);
- swing a foot **below the ground** (the clearance is the lowest height of
  a swinging foot; the model's swing leg keeps its rest length and passes
  through the ground without touching it);
- not be what a simulation with real touchdown detection produces: the
  **one-touchdown replay** (:func:`quadgait.replay`) lands each leg once per
  stride, after its foot has come back above the ground.

:func:`admissibility` measures all four on every point of every family (the
replay on a sample of :data:`REPLAYS` points per family, ends included).
Mirror images (:attr:`quadgait.Atlas.mirrors`) have the same values: the
pair exchanges only rename legs.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields

import numpy as np

from ..engine.errors import ContinuationError
from ..model.layout import EVENTS, PERIOD
from ..model.params import as_params
from ..stride.eventdriven import replay
from ..stride.trajectory import simulate

#: Points per family replayed with the one-touchdown rule (evenly spaced, both ends included).
REPLAYS = 8
#: A replay reproduces a gait when its period and event times agree with the gait's to this.
REPRODUCED = 1e-6
#: Samples of a stride for forces, lengths and clearance.
SAMPLES = 200


@dataclass
class Admissibility:
    """The measures of :func:`admissibility` for one family (forces in ``M g``, lengths and heights in ``l0``).

    Attributes
    ----------
    label : str
    points : int
        Points measured.
    force_min : float
        Smallest spring force of a stance leg over all points (negative: a leg pulls on the ground).
    force_max : float
        Largest spring force of a stance leg.
    pulling : int
        Points on which some stance leg pulls (force below ``-1e-9``).
    length_min, length_max : float
        Range of the stance leg lengths.
    clearance_min, clearance_max : float
        Lowest swing-foot height of the worst and of the best point (negative: below the ground).
    clear : int
        Points whose swinging feet stay above the ground (clearance ``>= -1e-9``).
    replayed, reproduced : int
        Points replayed with the one-touchdown rule, and how many of them the replay reproduces.
    """

    label: str
    points: int
    force_min: float
    force_max: float
    pulling: int
    length_min: float
    length_max: float
    clearance_min: float
    clearance_max: float
    clear: int
    replayed: int
    reproduced: int

    def values(self) -> np.ndarray:
        """The numbers, in field order after ``label`` (as stored in atlas files)."""
        return np.array(astuple(self)[1:], dtype=float)

    @classmethod
    def from_values(cls, label: str, values) -> Admissibility:
        names = [f.name for f in fields(cls)][1:]
        ints = {"points", "pulling", "clear", "replayed", "reproduced"}
        return cls(label, **{n: int(v) if n in ints else float(v) for n, v in zip(names, values, strict=True)})


#: Number of numbers per family in :meth:`Admissibility.values`.
N_VALUES = len(fields(Admissibility)) - 1


def measure(z, params=None) -> tuple:
    """``(force_min, force_max, length_min, length_max, clearance)`` of one gait (module docstring)."""
    p = as_params(params)
    tr = simulate(z, p, samples=SAMPLES)
    k = np.array(p.leg_stiffness())
    stance = tr.contacts
    force = k * (p.l0 - tr.leg_lengths)
    lengths = tr.leg_lengths[stance]
    heights = np.where(stance, np.inf, tr.foot[..., 1])
    return float(force[stance].min()), float(force[stance].max()), lengths.min(), lengths.max(), float(heights.min())


def reproduces(z, params=None, tol: float = REPRODUCED) -> bool:
    """Whether the one-touchdown replay of one stride from ``z``'s apex state lands every leg at ``z``'s times."""
    z = np.asarray(z, dtype=float)
    try:
        tr = replay(z, params)
    except (ContinuationError, ValueError):
        return False
    T = z[PERIOD]
    d = np.abs(np.mod(tr.event_times - z[EVENTS] + 0.5 * T, T) - 0.5 * T)
    return bool(abs(tr.T - T) <= tol and np.all(d <= tol))


def family_admissibility(label: str, points, params=None, replays: int = REPLAYS) -> Admissibility:
    """:class:`Admissibility` of the gaits ``points`` (n, 22) of family ``label``."""
    pts = np.asarray(points, dtype=float)
    m = np.array([measure(z, params) for z in pts])
    picks = replay_picks(len(pts), replays)
    return summarize(label, m, len(picks), sum(reproduces(pts[i], params) for i in picks))


def replay_picks(n: int, replays: int = REPLAYS) -> list:
    """The rows of a family of ``n`` points that :func:`family_admissibility` replays (evenly spaced, ends included)."""
    return sorted({int(round(i)) for i in np.linspace(0, n - 1, min(replays, n))})


def summarize(label: str, m, replayed: int, reproduced: int) -> Admissibility:
    """The :class:`Admissibility` of a family from the :func:`measure` of each of its points (rows of ``m``) and
    how many of the ``replayed`` points the replay ``reproduced``."""
    m = np.asarray(m, dtype=float).reshape(-1, 5)
    f_min = float(m[:, 0].min())
    return Admissibility(
        label,
        len(m),
        0.0 if -1e-9 < f_min < 0 else f_min,  # at touchdown and lift-off the force is zero, up to rounding
        float(m[:, 1].max()),
        int(np.sum(m[:, 0] < -1e-9)),
        float(m[:, 2].min()),
        float(m[:, 3].max()),
        float(m[:, 4].min()),
        float(m[:, 4].max()),
        int(np.sum(m[:, 4] >= -1e-9)),
        int(replayed),
        int(reproduced),
    )


def admissibility(families: dict, params=None, replays: int = REPLAYS) -> list:
    """:class:`Admissibility` of every family of ``families`` (``label -> points``), in their order."""
    return [family_admissibility(lab, pts, params, replays) for lab, pts in families.items()]


def table(rows) -> str:
    """The admissibility rows as a printable table (as in :meth:`quadgait.Atlas.summary`)."""
    head = f"{'family':<7}{'force min':>10}{'max':>7}{'pulls':>7}{'stance l':>15}{'clearance':>17}{'clear':>7}"
    lines = [head + f"{'replay':>9}"]
    for a in rows:
        lines.append(
            f"{a.label:<7}{a.force_min:>10.3f}{a.force_max:>7.2f}{a.pulling:>4}/{a.points:<3}"
            f"{a.length_min:>8.3f}-{a.length_max:.3f}{a.clearance_min:>9.3f} to {a.clearance_max:.3f}"
            f"{a.clear:>4}/{a.points:<3}{a.reproduced:>5}/{a.replayed}"
        )
    return "\n".join(lines)


__all__ = [
    "N_VALUES",
    "REPLAYS",
    "REPRODUCED",
    "SAMPLES",
    "Admissibility",
    "admissibility",
    "family_admissibility",
    "measure",
    "replay_picks",
    "reproduces",
    "summarize",
    "table",
]
