"""Branch switching: from a branch point of one gait family onto the family that crosses it.

At a simple branch point found by the gait problem's test functions
(:class:`quadgait.gaits.problems.GaitProblem`) the new branch leaves in a
direction of the Jacobian's null space: for ``"sym"`` (a crossing inside
the same symmetry subspace) the null vector orthogonal to the old tangent;
for ``"hind"`` or ``"front"`` the null vector of that pair's difference
block, and the new branch has lost that pair's symmetry
(:func:`switch_direction`). :func:`switch` corrects a first point off the
old branch and continues from there, with the run's stop rule
:func:`gait_stop`.

The multiple point on pronking
------------------------------
At the first junction on pronking (apex speed about 4.43) all three test
functions vanish together: the full Jacobian has a four-dimensional null
space. A null vector alone does not say which directions branches leave
in there; :mod:`quadgait.gaits.multiple` solves the reduced equations, and the
builder switches with its directions (:class:`Switch` objects like the
ones made here).

Through the apex
----------------
The stride starts at the apex, and each leg's rate there is an unknown:
the swing rate for a leg in the air, the rate its fixed foot dictates for a
leg on the ground. Where a touchdown moves across the apex the gait changes
smoothly but that unknown jumps, so a continuation step across it is
refused (:meth:`quadgait.gaits.problems.GaitProblem.same_chart`) and
:func:`gait_continuation` crosses on purpose (:func:`across_apex`). Every
gait branch is continued that way, by :func:`switch` and by
:mod:`quadgait.gaits.primaries`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace

import numpy as np

from ..engine.core import Branch, ContinuationOptions, EndReason, Kind, SpecialPoint, Stop, continuation
from ..engine.corrector import correct
from ..engine.errors import BudgetExceeded, ContinuationError
from ..model.dynamics import touchdown
from ..model.layout import (
    DX,
    LIFTOFF,
    PERIOD,
    RATE,
    TOUCHDOWN,
    Z_NAMES,
    ZIDX,
    apex_offsets,
    apex_state,
    canonical,
    event_times,
    stance_at_start,
)
from ..model.params import packed
from .families import SPEED_BOUND
from .problems import GaitKind, GaitProblem, SectionCrossing, gait_options
from .seeds import find_pronking
from .symmetry import (
    broken_by,
    images,
    near_polyline,
    polyline_distance,
    segment_distance,
    segment_distances,
    symmetry_of_label,
)


def crossing_direction(J, t_old) -> np.ndarray:
    """Direction of the crossing branch at a simple branch point.

    There the Jacobian's null space is two-dimensional and contains the old
    tangent; the new direction is its unit vector orthogonal to ``t_old``
    (the combination of the two right singular vectors of smallest singular
    value that ``t_old`` does not see).
    """
    _, _, vt = np.linalg.svd(J)
    cands = vt[-2:]
    coef = cands @ t_old
    v = coef[1] * cands[0] - coef[0] * cands[1]
    return v / np.linalg.norm(v)


@dataclass
class Switch:
    """A branch switch: where (``z``), onto which symmetry, in which direction (in ``Z``), found by which test."""

    z: np.ndarray
    symmetry: str
    direction: np.ndarray
    test: str


def switch_direction(problem: GaitProblem, z_bp, t_old_z, test: str) -> Switch:
    """Direction of the new branch at a simple branch point found by test function ``test``.

    ``"sym"``: the null vector of the restricted Jacobian orthogonal to the
    old tangent (same symmetry). ``"hind"``/``"front"``: the null vector of
    that difference block (the new branch loses that pair's symmetry).
    """
    u = problem.reduce(z_bp)
    R, J = problem.full(u)
    if test == "sym":
        v = crossing_direction(problem.B.T @ J @ problem.B, problem.reduce(t_old_z))
        return Switch(np.asarray(z_bp, float), problem.symmetry, problem.B @ v, test)
    C = problem.blocks[test]
    _, _, vt = np.linalg.svd(C.T @ J @ C)
    v = C @ vt[-1]
    new_sym = broken_by(problem.symmetry, "H" if test == "hind" else "F")
    return Switch(np.asarray(z_bp, float), new_sym, v / np.linalg.norm(v), test)


class JunctionKind(enum.StrEnum):
    """How two families meet at a :class:`quadgait.atlas.Junction` (equal to their strings:
    ``JunctionKind.END == "end"``)."""

    SWITCH = "switch"  #: The child family branches off the parent there (the builder switched).
    END = "end"  #: The child family ends there, on the parent.


class GaitEnd(enum.StrEnum):
    """Why a gait branch ended by its stop rule (:func:`gait_stop`) or its crossings (:func:`gait_continuation`): the
    ``reason`` of its end point (:class:`quadgait.engine.core.SpecialPoint`), with ``junction`` and ``label`` set."""

    JUNCTION = "reached junction"  #: At a known junction, whose index in ``targets`` is the ``junction`` field.
    CLOSED_LOOP = "closed loop"  #: Back at its first point (a closed curve).
    LOOP_FROM_BP = "closed loop, entered from a branch point"  #: Back on its own earlier points.
    REJOINED = "rejoined"  #: Back on a more symmetric family, ``label``.
    RETRACES = "retraces a known branch"  #: Its third point is on a branch found already.
    CROSSING_BUDGET = "crossing budget"  #: :data:`MAX_CROSSINGS` crossings of the apex made.


#: A branch back within a fifth of a join radius of a point this many points before is going round a loop again.
LOOP_LAG = 20


def gait_stop(symmetry: str, targets=(), join_radius: float = 0.05, known=()):
    """The stop rule of a gait branch continued in ``Fix(G)`` of ``symmetry``, for :func:`quadgait.continuation`.

    The branch ends when

    - the segment from the previous point to the new one passes within
      ``join_radius`` of a known junction in ``targets`` or of one of its
      images under the pair exchanges (:attr:`GaitEnd.JUNCTION`, ``junction = k``);
    - it has gone more than ten join radii from its first point and comes
      back within one join radius of it: a closed curve, complete
      (``"closed loop"``);
    - it comes back to a more symmetric family: pronking again after another
      family on a ``"both"`` branch, or a family of another symmetry after
      its own (``"rejoined ..."``);
    - it comes back onto its own earlier points (more than :data:`LOOP_LAG`
      points back, within a fifth of a join radius): a loop entered away from
      its first point, which it would go round again (``"closed loop, entered
      from a branch point"``);
    - its third point lies on one of the branches ``known`` (arrays of
      points, :func:`quadgait.gaits.symmetry.near_polyline`): it retraces a branch
      found already (``"retraces a known branch"``), and following it
      further would only repeat that branch.

    Returns ``stop(points, labels) -> Stop or None`` (reasons :class:`GaitEnd`), which depends on nothing but its
    arguments: the same rule can serve any number of runs.
    """
    marks = np.array([w for z in targets for w in images(z)]).reshape(-1, 22)

    def stop(points, labels):
        if len(points) == 3 and any(near_polyline(points[2], k) for k in known):
            return Stop(GaitEnd.RETRACES)
        if len(points) >= 3:  # the start (points[0]) is never tested, as a branch may start at a junction
            z, prev, first = canonical(points[-1]), canonical(points[-2]), canonical(points[1])
            near = np.flatnonzero(segment_distances(marks, prev, z) < join_radius)
            if len(near):
                k = int(near[0]) // 4  # the target of the image within join_radius
                return Stop(GaitEnd.JUNCTION, f"reached junction {k}", junction=k)
            far = float(np.linalg.norm(canonical(np.asarray(points[1:])) - first, axis=1).max())
            if far > 10 * join_radius and segment_distance(first, prev, z) < join_radius:
                return Stop(GaitEnd.CLOSED_LOOP)
            if len(points) > LOOP_LAG + 2:  # back on itself further on: a loop that does not pass its start
                if polyline_distance(z, canonical(np.asarray(points[1:-LOOP_LAG]))) < join_radius / 5:
                    return Stop(GaitEnd.LOOP_FROM_BP)
        label = labels[-1]
        if symmetry == "both":
            other = next((lab for lab in labels if lab != "PF"), None)
            rejoined = other is not None and label == "PF"
            return Stop(GaitEnd.REJOINED, f"rejoined PF after {other}", label="PF") if rejoined else None
        if symmetry_of_label(label) == symmetry:
            return None
        seen_own = any(symmetry_of_label(lab) == symmetry for lab in labels[1:-1])
        return Stop(GaitEnd.REJOINED, f"rejoined {label}", label=label) if seen_own else None

    return stop


#: A touchdown closer to the apex than this (a fraction of the stride) is on the section (:func:`across_apex`).
AT_APEX = 1e-5
#: How far past the apex the first point after a crossing is predicted (a fraction of the stride).
PAST_APEX = 1e-4
#: Crossings of the apex one branch may make (:func:`gait_continuation`).
MAX_CROSSINGS = 8


def _apex_offsets(z, t):
    """Signed distance of each touchdown from the nearest apex (:func:`quadgait.model.layout.apex_offsets`) and its rate
    along ``t``."""
    d, n = apex_offsets(z)
    return d, t[TOUCHDOWN] - n * t[PERIOD]


def across_apex(problem: GaitProblem, u, t, options: ContinuationOptions):
    """The first point past the apex when the branch at ``u`` (tangent ``t``) ends with touchdowns on it.

    The stride starts at the apex, and a leg's rate at ``t = 0`` is an
    unknown. When a touchdown moves across the apex, the leg is on the
    ground at the start of the stride on one side and in the air on the
    other: its rate unknown jumps (to the rate the touchdown sets, or back
    to the swing rate), while the gait itself changes smoothly. So the
    continuation's corrector fails there. This predicts past the apex by
    :data:`PAST_APEX` of the stride, sets each crossing leg's rate (the
    touchdown reset at ``t = 0`` for a leg now on the ground, the rate the
    stride ends with for a leg now in the air) and corrects.

    Returns ``(u, direction, legs)`` (the corrected point, the direction to go on in, the crossing legs'
    indices) or ``None`` if no touchdown crosses the apex here or the point does not converge.
    """
    z, tz = problem.embed(u), problem.embed(t)
    d, dd = _apex_offsets(z, tz)
    T = z[PERIOD]
    legs = np.flatnonzero(np.abs(d) < AT_APEX * T)
    lift = np.abs(apex_offsets(z, LIFTOFF[legs])[0])  # the legs' lift-offs from the apex
    if not len(legs) or np.any(d[legs] * dd[legs] >= 0) or np.any(lift < 10 * PAST_APEX * T):
        return None  # no touchdown on the apex, one moving away, or a stance or flight shrinking to nothing
    zp = z + np.max((np.abs(d[legs]) + PAST_APEX * T) / np.abs(dd[legs])) * tz
    on_ground = stance_at_start(event_times(zp))
    s = apex_state(zp)
    R = problem.full(problem.reduce(zp))[0]
    for leg in legs:
        if on_ground[leg]:
            touchdown(s, int(leg), packed(problem.params))  # the rate the foot-fixed leg must have
            zp[RATE[leg]] = s[ZIDX[RATE[leg]]]
        else:
            zp[RATE[leg]] += R[RATE[leg]]  # the rate the swinging leg ends the stride with
    tz[RATE[legs]] = 0.0
    v = problem.reduce(tz)
    v /= np.linalg.norm(v)
    c = correct(problem.evaluate, problem.reduce(zp), v, options.tol, options.max_iterations, problem.project)
    zc = problem.embed(c.u)
    if not c.converged or np.any(apex_offsets(zc)[0][legs] * d[legs] >= 0):
        return None
    t_new = problem.tangent(c.u, c.J)  # oriented to go on moving the touchdowns the same way
    return c.u, t_new * np.sign(_apex_offsets(zc, problem.embed(t_new))[1][legs[0]] * dd[legs[0]]), legs


def _continued(first: Branch, second: Branch, crossing: SectionCrossing) -> Branch:
    """``first`` followed by ``second``, which starts just past its end: its end becomes a
    :attr:`quadgait.gaits.problems.GaitKind.SECTION` point (``crossing``: its detail)."""
    n = len(first.points)
    end = first.end
    mark = SpecialPoint(GaitKind.SECTION, n - 1, first.coords[-1].copy(), first.points[-1].copy(), detail=crossing)
    both = (first, second)
    return Branch(
        points=np.vstack([b.points for b in both]),
        coords=np.vstack([b.coords for b in both]),
        tangents=np.vstack([b.tangents for b in both]),
        labels=[*first.labels, *second.labels],
        residuals=np.concatenate([b.residuals for b in both]),
        tests=np.vstack([b.tests for b in both]),
        special_points=[*(s for s in first.special_points if s is not end), mark]
        + [s.shifted(s.index + n) for s in second.special_points],
        data=None if first.data is None or second.data is None else [*first.data, *second.data],
        steps=first.steps + second.steps,
    )


def gait_continuation(problem: GaitProblem, u0, direction, options: ContinuationOptions, stop=None, progress=None):
    """:func:`quadgait.engine.core.continuation` of a gait branch, continued through touchdowns crossing the apex.

    Where the corrector fails because touchdowns meet the apex
    (:func:`across_apex`), the branch goes on past it, up to
    :data:`MAX_CROSSINGS` times (then it ends with the reason ``"crossing
    budget"``, :attr:`GaitEnd.CROSSING_BUDGET`) and within the point and step budgets of ``options`` (for the
    whole branch, its pieces together); each crossing is a
    special point of kind :attr:`quadgait.gaits.problems.GaitKind.SECTION` whose detail (a
    :class:`~quadgait.gaits.problems.SectionCrossing`) names the touchdowns.
    The stop rule sees the whole branch.
    """
    br = continuation(problem, u0, direction, options, stop=stop, progress=progress)
    for k in range(MAX_CROSSINGS + 1):
        room, steps_left = options.max_points - len(br.points), options.max_steps - br.steps
        if br.end.reason is not EndReason.STEP_MIN or room < 2:
            break
        if steps_left < 1:
            raise BudgetExceeded(
                f"continuation: the branch's step budget ran out at a crossing of the apex (after {len(br.points)} "
                f"points; ContinuationOptions.max_steps = {options.max_steps} steps tried, accepted or not)",
                br,
                "steps",
            )
        past = across_apex(problem, br.coords[-1], br.tangents[-1], options)
        if past is None:
            break
        if k == MAX_CROSSINGS:
            text = f"crossing budget ({MAX_CROSSINGS} crossings of the apex)"
            end = br.end
            budget = replace(end, reason=GaitEnd.CROSSING_BUDGET, text=text)
            br = replace(br, special_points=tuple(budget if sp is end else sp for sp in br.special_points))
            break
        u, v, legs = past
        head = br

        def whole(points, labels, head=head):
            return stop([*head.points, *points], [*head.labels, *labels]) if stop is not None else None

        try:
            more = replace(options, max_points=room, max_steps=steps_left)
            nxt = continuation(problem, u, v, more, stop=whole, progress=progress)
        except BudgetExceeded:
            raise
        except ContinuationError:
            break
        names = " ".join(Z_NAMES[int(TOUCHDOWN[leg])] for leg in legs)
        into = stance_at_start(event_times(nxt.points[0]))[legs[0]]
        br = _continued(br, nxt, SectionCrossing(names, "stance" if into else "flight"))
    return br


def switch(
    sw: Switch,
    params=None,
    options: ContinuationOptions | None = None,
    sign: int = 1,
    progress=None,
    targets=(),
    known=(),
):
    """Follow the new branch of a :class:`Switch` in the sense ``sign * direction``.

    The first point is ``z_bp + ds * direction`` corrected in the hyperplane
    orthogonal to the direction; from there, ordinary continuation with the
    stop rule :func:`gait_stop` (``targets``: known junctions at which the
    branch ends; ``known``: branches found already, whose retrace it stops at once).

    Returns
    -------
    Branch
        The new branch, from next to the branch point to where it ends.

    Raises
    ------
    ContinuationError
        If no point could be corrected onto the new branch.
    """
    opts = options or gait_options()
    prob = GaitProblem(params, sw.symmetry)
    v = prob.reduce(sign * sw.direction)
    v /= np.linalg.norm(v)
    u_bp = prob.reduce(sw.z)
    ds = opts.step
    while ds >= opts.step_min:
        c = correct(prob.evaluate, u_bp + ds * v, v, opts.tol, opts.max_iterations, prob.project)
        # accept only a point that moved off the old branch along the new direction
        if c.converged and (c.u - u_bp) @ v > 0.5 * ds:
            stop = gait_stop(sw.symmetry, targets, known=known)
            return gait_continuation(prob, c.u, v, opts, stop=stop, progress=progress)
        ds *= opts.shrink
    raise ContinuationError(
        f"switch at dx = {sw.z[DX]:.6f} ({sw.test}): no point could be corrected onto the new branch"
    )


def first_pronking_branch_point(params=None, start: float = 1.0, p_max: float = SPEED_BOUND) -> float:
    """Apex speed of the first branch point on pronking (junction A on the default body).

    Pronking is found at apex speed ``start`` (:func:`quadgait.find_pronking`)
    and continued towards higher speed up to ``p_max``; the first sign
    change of a test function is located and returned.

    Raises
    ------
    ContinuationError
        If pronking has no branch point below ``p_max``.
    """
    prob = GaitProblem(params, "both")
    u0 = prob.reduce(find_pronking(start, params=prob.params))
    opts = gait_options(p_max=p_max, stop_at_bp=True)
    bps = continuation(prob, u0, prob.forward_tangent(u0), opts, stop=gait_stop("both")).of_kind(Kind.BP)
    if not bps:
        raise ContinuationError(f"no branch point on pronking between apex speed {start:g} and {p_max:g}")
    return float(bps[0].z[DX])


__all__ = [
    "JunctionKind",
    "AT_APEX",
    "LOOP_LAG",
    "MAX_CROSSINGS",
    "PAST_APEX",
    "GaitEnd",
    "Switch",
    "across_apex",
    "crossing_direction",
    "first_pronking_branch_point",
    "gait_continuation",
    "gait_stop",
    "switch",
    "switch_direction",
]
