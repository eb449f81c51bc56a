"""The period-two families of an atlas: switched onto at a period doubling and followed (``PFx2``).

Where pronking (``PF``) loses stability by a multiplier through -1 (a located
change of kind ``"-1"``, :attr:`quadgait.Atlas.stability`), a family of
period-two gaits branches off: two strides, each a one-stride vector, that
repeat after both (:mod:`quadgait.stride.period_two`). :func:`follow_doublings`
switches onto it and follows it (:func:`quadgait.gaits.period_two.branch_from_doubling`),
and gives what the atlas keeps of it, under the key ``PFx2``
(:data:`PERIOD_TWO`, :attr:`quadgait.Atlas.period_two`):

- its points ``(n, 44)`` in branch order, the first the doubled gait
  ``[z*, z*]`` at the located doubling itself, each checked to solve
  :func:`quadgait.period_two_residual` to ``1e-9`` (:func:`check_period_two`);
- their Floquet multipliers ``(n, 12)``, of the two-stride map
  (:func:`quadgait.analysis.period_two.period_two_floquet`);
- the branch's stability changes, each located on it where a two-stride
  multiplier crosses the unit circle (:func:`period_two_changes`: the search
  of :func:`quadgait.analysis.stability.locate_on`, on the period-two
  problem), and why the branch ends;
- its admissibility (:func:`period_two_admissibility`: both strides of every
  point measured, a point counted as pulling, or not clear, if either stride is).

The classification of each point is both strides' (``"PF|PF"``,
:meth:`quadgait.Atlas.period_two_labels`; fine labels ``"PF|PF"`` too,
:meth:`quadgait.Atlas.fine_labels`).

The parameter and the end
-------------------------
The exchange of the two strides maps the family to itself, so the atlas
stores it with the slower stride first. Along the branch stride 1's apex
speed falls monotonically from the doubling and stride 2's rises, while
their mean (the natural speed of a period-two gait, which the summary
shows) rises to a turn and falls again: the mean speed has a fold where
nothing happens to the gaits (no multiplier is near 1 there), and so does
not suit the continuation. The engine's parameter is therefore stride 1's
apex speed, and the branch ends where it reaches 0 (the bound ``p_min = 0``,
landed on exactly): beyond, stride 1 hops backward, and an atlas holds
forward gaits only (:mod:`quadgait.atlas.builder`, step 4).

A body without a located ``"-1"`` change on ``PF`` (an unbalanced body has
no ``PF``; a body map's atlas locates no changes) has no period-two family.
A period-two branch has its own point budget (:data:`MAX_POINTS`) and the
continuation's step budget; it is not counted in the atlas's
:class:`~quadgait.atlas.builder.AtlasBudget`, but a ``time_limit`` of
:func:`quadgait.build_atlas` holds for it too.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..analysis.admissible import measure, replay_picks, reproduces, summarize
from ..analysis.period_two import period_two_floquet, period_two_floquet_many, two_stride_map_jacobian
from ..analysis.stability import ChangeKind, locate_on, multipliers, stability_changes, unlocated_reason
from ..engine.core import EndReason, Insertion, insert_points
from ..engine.errors import BudgetExceeded, ContinuationError
from ..gaits.families import SPEED_BOUND, classify, fine_label
from ..gaits.period_two import PeriodTwoProblem, branch_from_doubling
from ..gaits.problems import gait_options
from ..model.layout import DX
from ..model.params import as_params
from ..stride.period_two import HALF, period_two_residual

#: The key of pronking's period-two family in an atlas (and in its file).
PERIOD_TWO = "PFx2"
#: The period-one family whose period doubling each period-two family branches off, by the period-two key.
PARENTS = {PERIOD_TWO: "PF"}
#: Points a period-two branch may have (its point budget; the default body's has about 60).
MAX_POINTS = 150
#: The largest step of a period-two branch (in its coordinates), small enough that the multipliers of
#: neighbouring points can be matched one to one where several cross the unit circle close together.
STEP_MAX = 0.1


def period_two_options(p_max: float = SPEED_BOUND):
    """The continuation options of a period-two branch of the atlas: stride 1's apex speed in ``[0, p_max]``."""
    return gait_options(step_max=STEP_MAX, max_points=MAX_POINTS, detect_bp=False, p_min=0.0, p_max=p_max)


def mean_speed(points) -> np.ndarray:
    """The mean of both strides' apex speeds of every period-two point (n,): the speed the summary shows."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2 * HALF)
    return 0.5 * (pts[:, DX] + pts[:, HALF + DX])


def stride_labels(z) -> str:
    """Both strides' family labels, ``"PF|PF"`` (:func:`quadgait.classify` of each)."""
    return f"{classify(z[:HALF], check=False)}|{classify(z[HALF:], check=False)}"


def stride_fine_labels(z) -> str:
    """Both strides' fine labels (:func:`quadgait.gaits.families.fine_label`), ``"PF|PF"``."""
    return f"{fine_label(z[:HALF])}|{fine_label(z[HALF:])}"


def _spectrum(J):
    """The multipliers of the two-stride map from the full period-two Jacobian ``J`` (44, 44)."""
    return multipliers(two_stride_map_jacobian(None, J=J))


def period_two_changes(points, params, mults, label: str = PERIOD_TWO, symmetry: str = "both") -> list:
    """The stability changes of a period-two branch, located on it (:func:`quadgait.analysis.stability.locate_on`).

    ``points`` (n, 44) in branch order and their multipliers ``mults`` (n, 12). Each change is a
    :class:`~quadgait.analysis.stability.StabilityChange` with ``z`` a period-two vector (44,) and, if it is not a
    located one (not corrected onto the branch, not a period-two gait, or its multiplier off the unit circle),
    its ``reason`` (:func:`quadgait.analysis.stability.unlocated_reason`).
    """
    p = as_params(params)
    prob = PeriodTwoProblem(p, symmetry)

    def locate(change, z_a, z_b, mu_a):
        return locate_on(prob, _spectrum, change, z_a, z_b, mu_a)

    found = stability_changes(points, p, mults, labels=[label] * len(points), locate=locate)
    return [replace(c, reason=unlocated_reason(c, p, period_two_residual)) for c in found]


def through_changes(branch, params, mults, changes):
    """The points of a period-two branch with its located stability changes stored among them, in their places
    (:func:`quadgait.engine.core.insert_points`, as :mod:`quadgait.atlas.through` stores a one-stride branch's).

    Returns ``(points, multipliers, changes)``: the new points (m, 44), their multipliers (those given, and
    computed for the changes), and the changes with ``index`` the point each is stored at (a change not located
    keeps the index of the point before it).
    """
    prob = PeriodTwoProblem(params)
    located = [k for k, c in enumerate(changes) if c.located and not c.reason]
    ins = [Insertion(prob.reduce(changes[k].z), z=changes[k].z) for k in located]
    new, kept, placed = insert_points(branch, prob, ins)
    m = np.empty((len(new.points), mults.shape[1]), dtype=complex)
    m[kept] = mults
    for j in sorted(set(range(len(new.points))) - set(kept.tolist())):
        m[j] = period_two_floquet(new.points[j], params)
    at = dict(zip(located, placed, strict=True))
    moved = [replace(c, index=at[k] if k in at else int(kept[c.index])) for k, c in enumerate(changes)]
    return new.points, m, moved


def period_two_admissibility(label: str, points, params=None):
    """:class:`~quadgait.analysis.admissible.Admissibility` of period-two gaits ``points`` (n, 44), point by point.

    Both strides of every point are measured (:func:`quadgait.analysis.admissible.measure`); a point's
    force and length range and its clearance are those of both strides together, and a replayed point is
    reproduced when the one-touchdown replay reproduces each of its strides.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2 * HALF)
    m = []
    for z in pts:
        a, b = measure(z[:HALF], params), measure(z[HALF:], params)
        m.append([min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]), min(a[4], b[4])])
    picks = replay_picks(len(pts))
    ok = sum(reproduces(pts[i, :HALF], params) and reproduces(pts[i, HALF:], params) for i in picks)
    return summarize(label, m, len(picks), ok)


def end_note(branch) -> str:
    """Why a period-two branch of the atlas ends, in words."""
    end = branch.end
    if end.reason is EndReason.PARAMETER_BOUND and abs(branch.points[-1][DX]) < 1e-9:
        return "stride 1's apex speed reaches 0 (beyond it hops backward: an atlas holds forward gaits only)"
    if end.reason is EndReason.PARAMETER_BOUND:
        return "stride 1's apex speed reaches the speed bound"
    return f"the continuation ends: {branch.end_reason}"


def check_period_two(params, period_two: dict, limit: float = 1e-9) -> None:
    """Measure the period-two residual of every point of ``period_two`` (``key -> (n, 44)``); refuse one above
    ``limit`` (as :func:`quadgait.atlas.core.check_points` does for one-stride gaits)."""
    for key, pts in period_two.items():
        for k, z in enumerate(pts):
            r = np.abs(period_two_residual(z, params)).max()
            if not r <= limit:
                raise RuntimeError(f"atlas point {key}[{k}] has max|R| = {r:.2e} > {limit:g}; not stored")


def empty() -> dict:
    """The period-two fields of an atlas without period-two families (:class:`quadgait.Atlas`)."""
    return {
        "period_two": {},
        "period_two_multipliers": {},
        "period_two_stability": (),
        "period_two_ends": {},
        "period_two_admissibility": None,
    }


def follow_doublings(params, changes, p_max: float = SPEED_BOUND, measure_admissibility: bool = True) -> dict:
    """The period-two families branching off at the located period doublings ``changes`` of an atlas.

    Parameters
    ----------
    params : Params
    changes : sequence of StabilityChange
        The atlas's located stability changes (:attr:`quadgait.Atlas.stability`); the first located one of kind
        ``"-1"`` on each family of :data:`PARENTS` is switched at.
    p_max : float
        The largest apex speed of stride 1 (the atlas's).
    measure_admissibility : bool
        Measure each family's admissibility (``period_two_admissibility`` is ``None`` without).

    Returns
    -------
    dict
        The atlas's period-two fields (:func:`empty`'s keys), which :func:`quadgait.atlas.core.assemble` takes
        once every point is checked (:func:`check_period_two`).

    A doubling whose switch finds no branch (:func:`quadgait.gaits.period_two.switch_at_doubling` does not
    converge) gives no family.

    Raises
    ------
    quadgait.engine.errors.BudgetExceeded
        If a branch uses up the continuation's step budget or the time limit runs out.
    """
    p = as_params(params)
    out = empty()
    stability, rows = [], []
    for key, parent in PARENTS.items():
        change = next((c for c in changes if c.label == parent and c.kind is ChangeKind.MINUS and not c.reason), None)
        if change is None or not change.located:
            continue
        try:
            branch = branch_from_doubling(change.z, p, options=period_two_options(p_max))
        except BudgetExceeded:
            raise
        except ContinuationError:  # the switch finds no branch: the atlas has none (it is no failure of the rest)
            continue
        mults = period_two_floquet_many(branch.points, p, branch.data)
        found = period_two_changes(branch.points, p, mults, key)
        points, mults, found = through_changes(branch, p, mults, found)
        out["period_two"][key] = points
        out["period_two_multipliers"][key] = mults
        out["period_two_ends"][key] = end_note(branch)
        stability += found
        if measure_admissibility:
            rows.append(period_two_admissibility(key, points, p))
    out["period_two_stability"] = tuple(stability)
    out["period_two_admissibility"] = tuple(rows) if measure_admissibility else None
    return out


__all__ = [
    "MAX_POINTS",
    "PARENTS",
    "PERIOD_TWO",
    "STEP_MAX",
    "check_period_two",
    "empty",
    "through_changes",
    "end_note",
    "follow_doublings",
    "mean_speed",
    "period_two_admissibility",
    "period_two_changes",
    "period_two_options",
    "stride_fine_labels",
    "stride_labels",
]
