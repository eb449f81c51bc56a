"""Every special point of an atlas's branches, with what causes it (:func:`explain`).

The continuation marks four kinds of special point on a branch
(:class:`quadgait.engine.core.SpecialPoint`): folds (the apex speed turns back),
branch points (a test function of :mod:`quadgait.gaits.problems` changes sign),
stability changes (a Floquet multiplier crosses the unit circle,
:mod:`quadgait.analysis.stability`) and the branch's ends. :func:`explain` gives
each one a category and a sentence:

=====================  ==========================================================
category               meaning
=====================  ==========================================================
``fold``               the family turns back in apex speed
``multiple point``     junction A, where every family through it is started
                       (:mod:`quadgait.gaits.multiple`)
``junction``           a branch point or end at a junction of the atlas (switched
                       there, or where a switched branch ends)
``crossing``           a symmetric test (``"sym"``) changes sign where another
                       followed branch of the same symmetry passes: two families
                       cross, both are in the atlas
``echo``               a poorly located repeat of a nearby junction or multiple
                       point (the test functions of a branch that ends there)
``not followed``       a branch point the builder did not switch at, or whose
                       new branch it did not keep, with its reason
``at a fold``          a multiplier through +1 at a fold of the same branch
                       (within 2e-3 in apex speed, or between the same two points),
                       or where the family's energy turns back: in a
                       conservative system a multiplier passes +1 at a fold in
                       energy, which need not be a fold in apex speed
``at a branch pt``     a multiplier through +1 at a branch point or junction
                       (the same), or where the branch ends on a junction
``at its end``         a multiplier through +1 within 2e-3 in speed of the end
                       of a branch that ends because the corrector failed (see
                       ``non-smooth``)
``not located``        the number of multipliers outside the unit circle changes
                       between two points, but the location finds no gait between
                       them with a multiplier on the circle (two multipliers meet
                       off it; :func:`quadgait.analysis.stability.unlocated_reason`)
``period doubling``    a multiplier through -1 (no branch point in this
                       problem: period-two orbits branch off; the atlas follows
                       pronking's, :mod:`quadgait.atlas.period_two`, and says so)
``torus``              a complex pair through the unit circle (a torus
                       bifurcation; not followed)
``bound``              the branch reaches the speed bound
``end``                the branch ends on a known junction, back on a more
                       symmetric family, or closes a loop
``budget``             the branch used up its point budget, or its budget of
                       crossings of the apex
``through the apex``   touchdowns cross the apex, the start of the stride: the
                       branch is continued through
                       (:func:`quadgait.gaits.branching.across_apex`)
``non-smooth``         the corrector failed (step below ``step_min``) where two
                       events of the stride meet, or an event meets the apex
                       (:func:`diagnose` names them): the order of events, and
                       with it the form of the equations, changes there
``failed``             the corrector failed and no such cause is in sight
``unexplained``        none of the above: listed so that it is not hidden
=====================  ==========================================================
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from ..engine.core import EndReason, Kind
from ..gaits.branching import GaitEnd, JunctionKind
from ..gaits.problems import GaitKind, point_kind
from ..gaits.symmetry import images, is_near, near_polyline
from ..model.dynamics import energy
from ..model.layout import DX, EVENTS, PERIOD, Z_NAMES, apex_state, event_times, stance_at_start
from .stability import ON_CIRCLE, ChangeKind

#: Two special points closer than this in apex speed are at the same place (a located change and its cause).
SAME_SPEED = 2e-3
#: Branch points bracketed wider than this are not cleanly located, and the builder does not switch at them.
LOCATED = 1e-5


class Category(enum.StrEnum):
    """What explains a special point (:func:`explain`, module docstring); equal to its string
    (``Category.AT_FOLD == "at a fold"``)."""

    FOLD = "fold"
    MULTIPLE_POINT = "multiple point"
    JUNCTION = "junction"
    CROSSING = "crossing"
    ECHO = "echo"
    NOT_FOLLOWED = "not followed"
    AT_FOLD = "at a fold"
    AT_BRANCH_POINT = "at a branch pt"
    AT_END = "at its end"
    NOT_LOCATED = "not located"
    PERIOD_DOUBLING = "period doubling"
    TORUS = "torus"
    BOUND = "bound"
    END = "end"
    BUDGET = "budget"
    THROUGH_APEX = "through the apex"
    NON_SMOOTH = "non-smooth"
    FAILED = "failed"
    UNEXPLAINED = "unexplained"


#: The categories of :func:`explain`, in the order of :class:`Category`.
CATEGORIES = tuple(Category)


@dataclass(frozen=True)
class Skipped:
    """A branch point the atlas builder did not switch at, or a switch whose new branch it did not keep."""

    z: np.ndarray  #: The branch point (22,).
    reason: str  #: Why it was not followed, in the words :func:`explain` shows.


@dataclass(frozen=True)
class Special:
    """One special point of an atlas branch and its explanation (frozen, its ``z`` read-only).

    Attributes
    ----------
    label : str
        The family at the point.
    kind : Kind or GaitKind
        The kind of the branch's :class:`~quadgait.engine.core.SpecialPoint` (``Kind.FOLD``, ``Kind.BP``,
        ``Kind.END``, ``GaitKind.STABILITY``, ``GaitKind.SECTION``; equal to their strings, which it may be
        given as: :func:`quadgait.gaits.problems.point_kind`).
    test : str
        What the point says of itself, as shown: the test function of a branch point (``"sym"``,
        ``"hind"``, ``"front"``), the change of a stability point (``"+1"``, ``"-1"``, ``"complex"``), the
        touchdowns of a section crossing, the reason of an end; empty for a fold.
    z : ndarray (22,)
    category : Category
        What explains it (may be given as its string).
    note : str
        The explanation, one sentence.
    """

    label: str
    kind: enum.Enum
    test: str
    z: np.ndarray
    category: Category
    note: str

    def __post_init__(self):
        object.__setattr__(self, "kind", point_kind(self.kind))
        object.__setattr__(self, "category", Category(self.category))
        z = np.array(self.z, dtype=float)
        z.flags.writeable = False
        object.__setattr__(self, "z", z)

    @property
    def dx(self) -> float:
        return float(self.z[DX])


def _junction_at(z, junctions, tol=1e-3):
    return next((j for j in junctions if is_near(z, [j.z], tol)), None)


def _name(j) -> str:
    return f"junction {j.name or '-'} ({j.parent}-{j.child})"


def _bp(s, label, branch, others, junctions, multiple, skipped):
    test, du = s.test, s.du
    at_a = multiple is not None and is_near(s.z, [multiple], 1e-3)
    starts = [o for o in others if np.linalg.norm(o.points[0] - s.z) < 1e-6]
    if starts and not at_a:
        j = _junction_at(s.z, junctions, 1e-6)
        return Category.JUNCTION, f"where {starts[0].labels[0]} branches off" + (f" ({_name(j)})" if j else "")
    if at_a:
        return (
            Category.MULTIPLE_POINT,
            "junction A: the null space is four-dimensional; every family through it starts there",
        )
    j = _junction_at(s.z, junctions)
    if j is not None and du <= LOCATED:
        return (
            Category.JUNCTION,
            f"{_name(j)}, {'switched here' if j.kind is JunctionKind.SWITCH else 'where a branch ends'}",
        )
    j = _junction_at(s.z, junctions, max(1e-3, 3 * du))
    if j is not None and test == "sym":  # a half-bound meeting bounding: a pitchfork at its own fold
        return Category.JUNCTION, f"{_name(j)}: this family meets the more symmetric one (located to |du| = {du:.1e})"
    if j is not None or (multiple is not None and is_near(s.z, [multiple], 1e-2)):
        return (
            Category.ECHO,
            f"{test} test, located to |du| = {du:.1e}: a repeat of the junction or multiple point nearby",
        )
    crossing = [o for o in others if near_polyline(s.z, o.points, 0.02)] if test == "sym" else []
    if crossing:
        labels = sorted({lab for o in crossing for lab in o.labels})
        return Category.CROSSING, f"sym test: the branch crosses the followed branch of {'/'.join(labels)}"
    why = next((k.reason for k in skipped if np.linalg.norm(np.asarray(k.z) - s.z) < 1e-9), "")
    if why:
        return Category.NOT_FOLLOWED, f"{test} test: {why}"
    return Category.UNEXPLAINED, f"{test} test (|du| = {du:.1e}) with no junction or crossing branch here; not followed"


def _energy_turns(branch, index, params) -> bool:
    """Whether the energy of the family turns back at the point ``index`` or next to it (a fold in energy)."""
    pts = branch.points[max(0, index - 1) : index + 3]
    if params is None or len(pts) < 3:
        return False
    e = [float(energy(apex_state(z), params, stance_at_start(event_times(z)).astype(bool))) for z in pts]
    return bool(np.any(np.diff(np.sign(np.diff(e))) != 0))


def _stability(s, label, branch, params=None):
    change = s.detail.kind
    if change == ChangeKind.MINUS:
        return Category.PERIOD_DOUBLING, "a multiplier through -1: period-two gaits branch off (not followed)"
    if change == ChangeKind.COMPLEX:
        return Category.TORUS, "a complex pair crosses the unit circle (torus bifurcation, not followed)"
    # a fold or branch point within SAME_SPEED, or between the same two points of the branch (a change whose
    # location stopped short of its cause is still between the points that bracket it)
    near = [
        o
        for o in branch.special_points
        if o.kind in (Kind.FOLD, Kind.BP) and (abs(o.z[DX] - s.z[DX]) < SAME_SPEED or o.index == s.index)
    ]
    if any(o.kind is Kind.FOLD for o in near):
        return Category.AT_FOLD, "a real multiplier through +1 at the fold of the branch"
    if _energy_turns(branch, s.index, params):
        return Category.AT_FOLD, "a real multiplier through +1 where the family's energy turns back (a fold in energy)"
    if any(o.kind is GaitKind.SECTION and abs(o.index - s.index) <= 1 for o in branch.special_points):
        return (
            Category.THROUGH_APEX,
            "a real multiplier through +1 where touchdowns cross the apex (the start of the stride)",
        )
    if abs(s.z[DX] - branch.points[0, DX]) < SAME_SPEED and s.index == 0:
        return (
            Category.AT_BRANCH_POINT,
            "a real multiplier through +1 where the branch leaves the family it branches off",
        )
    end = branch.end.reason
    if abs(s.z[DX] - branch.points[-1, DX]) < SAME_SPEED and end is EndReason.STEP_MIN:
        return (
            Category.AT_END,
            "a real multiplier through +1 next to where the branch ends (the corrector failed there)",
        )
    if abs(s.z[DX] - branch.points[-1, DX]) < SAME_SPEED and end in (GaitEnd.JUNCTION, GaitEnd.REJOINED):
        return (
            Category.AT_BRANCH_POINT,
            "a real multiplier through +1 where the branch ends on a junction (a branch point)",
        )
    if near:
        return (
            Category.AT_BRANCH_POINT,
            f"a real multiplier through +1 at the branch point ({near[0].test or None} test)",
        )
    mu = complex(s.detail.mu)
    if not s.located or abs(abs(mu) - 1.0) > ON_CIRCLE:
        return Category.NOT_LOCATED, (
            f"the count of multipliers outside the unit circle changes between two points, but no gait between them "
            f"has one on it (|mu| = {abs(mu):.1e} where the location ends): not a single crossing of +1"
        )
    return Category.UNEXPLAINED, "a real multiplier through +1 with no fold or branch point within 2e-3 in apex speed"


#: Two events closer than this fraction of the stride count as meeting (:func:`diagnose`).
MEET = 0.01
#: Events closer than this (a fraction of the stride) are the same event, paired by the gait's symmetry.
SAME_EVENT = 1e-9


def diagnose(z, meet: float = MEET) -> str:
    """The events of the stride ``z`` that meet (closer than ``meet`` of the period), or ``""``.

    The eight touchdown and lift-off times and the apex (``t = 0``, the
    section) are compared on the circle of the stride; a leg whose stance
    shrinks to nothing or fills the stride shows as its own touchdown and
    lift-off meeting. Events closer than :data:`SAME_EVENT` are the same
    event (legs that a symmetry pairs). The closest pair is named, e.g. ``"td_LH meets the
    apex (gap 2.1e-04 of the stride)"``.
    """
    z = np.asarray(z, dtype=float)
    T = z[PERIOD]
    names = [*Z_NAMES[EVENTS], "the apex"]
    times = np.append(np.mod(z[EVENTS], T), 0.0)
    best = (np.inf, "")
    for i in range(len(times)):
        for j in range(i + 1, len(times)):
            d = abs(times[i] - times[j]) % T
            gap = min(d, T - d) / T
            if gap < best[0] and gap > SAME_EVENT:  # events the gait's symmetry pairs are one event
                what = f"{names[i]} meets {names[j]} (gap {gap:.1e} of the stride)"
                if j == i + 1 and i % 2 == 0:  # a leg's own touchdown and lift-off
                    leg = names[i][3:]
                    short = (times[j] - times[i]) % T < T / 2
                    what += (
                        f": the stance of {leg} shrinks to nothing (a grazing touchdown)"
                        if short
                        else (f": the flight of {leg} shrinks to nothing (the leg stays on the ground)")
                    )
                best = (gap, what)
    return best[1] if best[0] < meet else ""


def _end(s, junctions):
    why, reason = s.reason, s.text
    if why is EndReason.PARAMETER_BOUND:
        return Category.BOUND, "the branch reaches the bound of apex speed"
    if why is EndReason.MAX_POINTS:
        return Category.BUDGET, "the branch used up its point budget"
    if why is GaitEnd.CROSSING_BUDGET:
        return Category.BUDGET, f"the branch used up its {reason} ({diagnose(s.z) or 'touchdowns on the apex'})"
    if why in (GaitEnd.JUNCTION, GaitEnd.REJOINED, GaitEnd.CLOSED_LOOP, GaitEnd.LOOP_FROM_BP):
        ws = images(s.z)
        dist = {id(j): min(np.linalg.norm(w - j.z) for w in ws) for j in junctions}
        j = min(junctions, key=lambda j: dist[id(j)], default=None)
        j = j if j is not None and dist[id(j)] < 0.3 else None
        where = f" ({_name(j)})" if j is not None and why is GaitEnd.JUNCTION else ""
        return Category.END, f"{reason}{where}"
    if why is EndReason.STEP_MIN:
        cause = diagnose(s.z)
        if cause:
            return Category.NON_SMOOTH, f"the corrector failed ({reason}) where {cause}"
        return Category.FAILED, f"the corrector failed: {reason}; no two events meet there"
    return Category.UNEXPLAINED, reason or "no reason recorded"


def explain(branches, junctions, multiple=None, hopping=(), skipped=(), params=None) -> list:
    """Every special point of ``branches`` with its category and explanation (module docstring).

    ``junctions`` are the atlas's; ``multiple`` the gait at the multiple
    point (junction A), if there is one; ``hopping`` the hopping-in-place
    branch, explained too (its points are labelled ``PF``); ``skipped`` the
    builder's :class:`Skipped` points, those it did not follow; ``params`` the body, for the
    energy along a branch (a multiplier through +1 where the energy turns back is at a fold in energy). Starts of
    branches (where they leave their junction) are not listed: the junction
    is.
    """
    out = []
    everything = [*branches, *hopping]
    for b, br in enumerate(everything):
        others = [o for k, o in enumerate(everything) if k != b]
        for s in br.special_points:
            label = br.labels[min(s.index, len(br.labels) - 1)]
            kind = s.kind
            if kind is Kind.END and s.index == 0:
                continue  # the start of a branch joined from two halves: its other end is listed
            if kind is Kind.FOLD:
                cat, note, test = Category.FOLD, "the family turns back in apex speed", ""
            elif kind is Kind.BP:
                cat, note = _bp(s, label, br, others, junctions, multiple, skipped)
                test = s.test
            elif kind is GaitKind.SECTION:
                cat, test = Category.THROUGH_APEX, s.detail.events
                note = f"{test} cross the apex: the legs are in {s.detail.into} at t = 0 beyond; continued"
            elif kind is GaitKind.STABILITY:
                cat, note = _stability(s, label, br, params)
                test = str(s.detail.kind)
            else:
                cat, note = _end(s, junctions)
                test = s.text
            out.append(Special(label, kind, test, s.z, cat, note))
    return out


__all__ = [
    "CATEGORIES",
    "LOCATED",
    "Category",
    "MEET",
    "SAME_EVENT",
    "SAME_SPEED",
    "Skipped",
    "Special",
    "diagnose",
    "explain",
]
