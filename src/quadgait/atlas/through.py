"""Branches through their special points: every located point of a branch stored as a point of it.

The continuation steps over the points it finds (a branch point, a fold, a
change of stability lies between two stored points) and a switched branch
starts one step away from its junction. :func:`through_special_points`
makes the branch the atlas keeps: the same branch with every special point
that is a gait (located: corrected onto the branch, ``max |R| <= 1e-9``)
stored in its place along it (:func:`quadgait.engine.core.insert_points`),
with the junction it starts from as its first point and the junction it ends
on as its last. Its special points then sit at their own stored points
(``SpecialPoint.index`` is the point itself, and so is the ``index`` of a
stability change's record), and the multipliers of the new points are
computed, so that the families, their multipliers and the figures drawn from
them reach every junction and fold tip.

Points that are not gaits are left where they were: a fold not located, a
stability change not located (:attr:`quadgait.Atlas.unlocated`, a blend of
two points), a special point outside the branch's symmetry subspace.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..analysis.special import LOCATED
from ..analysis.stability import floquet
from ..engine.core import Branch, Insertion, Kind, insert_points
from ..gaits.problems import GaitKind, GaitProblem
from ..gaits.symmetry import images
from ..model.layout import DX
from ..stride.orbit import residual

#: A special point is stored when it is a gait to this (the limit every stored point is held to).
GAIT = 1e-9
#: ... and lies in the branch's symmetry subspace to this (in ``Z``).
IN_SUBSPACE = 1e-10
#: A located stability change this close (in ``Z``) to a cleanly located branch point of its branch is stored
#: at that branch point: at a multiple point branches meet, and a change located there may lie on another one
#: (by 2e-7 in pitch rate at junction A). The same tolerance as for two junctions being one
#: (:data:`quadgait.atlas.core.SAME_POINT`).
AT_BRANCH_POINT = 1e-4


def _is_gait(prob: GaitProblem, z) -> bool:
    z = np.asarray(z, dtype=float)
    if np.linalg.norm(prob.embed(prob.reduce(z)) - z) > IN_SUBSPACE:
        return False
    with np.errstate(all="ignore"):
        try:
            return bool(np.abs(residual(z, prob.params)).max() <= GAIT)
        except ValueError:
            return False


def _stored(sp) -> bool:
    """Whether the special point ``sp`` is a located point of its branch (one to store)."""
    if sp.kind is Kind.END:
        return False
    if sp.kind is Kind.FOLD:
        return bool(sp.located)
    if sp.kind is GaitKind.STABILITY:
        return bool(sp.located) and not sp.detail.reason
    if sp.kind is Kind.BP:  # cleanly located; one that is not is an echo of a junction the branch ends on
        return sp.du <= LOCATED
    return True  # a crossing of the apex: where the engine found it


def _nearest_image(z, to):
    """The image of the gait ``z`` under the pair exchanges nearest to ``to`` (a branch may meet a junction's
    mirror image)."""
    return min(images(np.asarray(z, dtype=float)), key=lambda w: float(np.linalg.norm(w - to)))


def through_special_points(branch: Branch, params, symmetry: str, multipliers, start=None, end=None, bounds=None):
    """A new branch: ``branch`` with its located special points and its junctions stored as points of it.

    Parameters
    ----------
    branch : Branch
        A gait branch continued in the subspace ``symmetry`` (its folds located and its stability changes
        marked, :func:`quadgait.analysis.stability.locate_folds`, :func:`quadgait.analysis.stability.mark_changes`).
    params : Params
    symmetry : str
    multipliers : ndarray (n, 12)
        The Floquet multipliers of its points.
    start, end : array_like (22,), optional
        The junction it starts from and the one it ends on (or their mirror image nearest its first or last
        point), stored first and last with the label of the family.
    bounds : (float, float), optional
        The apex speeds the branch was continued between (``p_min``, ``p_max``): a special point or junction
        beyond them (a branch point located past the bound where the branch ends) is not stored.

    Returns
    -------
    Branch
        The new branch (module docstring); ``branch`` itself is not changed.
    ndarray (m, 12) complex
        The multipliers of its points: those given, and computed for the new ones.
    list
        ``(z before, z stored)`` of every stability change stored at a branch point (:data:`AT_BRANCH_POINT`).
    """
    prob = GaitProblem(params, symmetry)
    ins = []
    lo, hi = (-np.inf, np.inf) if bounds is None else bounds
    stored = [
        (k, sp)
        for k, sp in enumerate(branch.special_points)
        if _stored(sp) and lo <= sp.z[DX] <= hi and _is_gait(prob, sp.z)
    ]
    bps = [sp.z for _, sp in stored if sp.kind is Kind.BP]
    moved = []
    for k, sp in stored:  # a change at a branch point is stored there (the branch point is the branch's own)
        near = [w for w in bps if np.linalg.norm(w - sp.z) <= AT_BRANCH_POINT] if sp.kind is GaitKind.STABILITY else []
        if near:
            moved.append((sp.z, near[0]))
        z = near[0] if near else sp.z
        ins.append(Insertion(prob.reduce(z), (k,), along=sp.kind is Kind.BP, z=z))
    ends = [k for k, sp in enumerate(branch.special_points) if sp.kind is Kind.END]
    for at, z, label, near in (("start", start, 0, 0), ("end", end, -1, -1)):
        if z is None:
            continue
        z = _nearest_image(z, branch.points[near])
        if lo - GAIT <= z[DX] <= hi + GAIT and _is_gait(prob, z):  # a junction past the bound is not the atlas's
            tail = tuple(ends[-1:]) if at == "end" else ()
            ins.append(Insertion(prob.reduce(z), tail, at=at, label=branch.labels[label], along=True, z=z))
    new, kept, _ = insert_points(branch, prob, ins)
    mults = np.empty((len(new.points), np.shape(multipliers)[1]), dtype=complex)
    mults[kept] = multipliers
    for j in sorted(set(range(len(new.points))) - set(kept.tolist())):
        mults[j] = floquet(new.points[j], params)
    marks = [
        replace(sp, detail=replace(sp.detail, index=sp.index, z=sp.z.copy()))
        if sp.kind is GaitKind.STABILITY and _stored(sp)
        else sp
        for sp in new.special_points
    ]
    return replace(new, special_points=tuple(marks)), mults, moved


__all__ = ["AT_BRANCH_POINT", "GAIT", "IN_SUBSPACE", "through_special_points"]
