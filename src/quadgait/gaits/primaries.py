"""The first branches of an atlas: from hopping in place, or carried over from the balanced body.

On a fore-aft balanced body (:func:`quadgait.model.params.is_balanced`) hopping in
place (:func:`quadgait.hopping_in_place`, apex height 1.2) is continued
down in apex height, inside the fully symmetric subspace, until the apex
reaches one leg length: there the feet touch the ground at the apex
itself and the family ends (:func:`hopping_branch`). Two families of
forward gaits branch off it (:data:`HOPPING_FAMILIES`): at apex height
1.117 on the default body **pronking** (``PF``), with the legs vertical at
the apex and swinging forward; at 1.062 a second pronking family (``P2``),
whose legs at the apex are tilted back and land a quarter swing period
later. Both are followed forward from ``dx = 0`` to the speed bound
(:func:`from_hopping`).

On a body that is not balanced there is no hopping in place:
:func:`from_balanced_body` carries the symmetric gaits of the balanced body
with the same ``lb`` over in ``kr`` and continues each both ways in speed.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from ..engine.core import Branch, Kind, continuation, join_branches, prepend_point
from ..engine.errors import BudgetExceeded, ContinuationError
from ..model.layout import DX, Y
from ..model.params import balanced_kr
from .bodies import continue_parameter
from .branching import gait_continuation, gait_stop, switch, switch_direction
from .families import classify
from .problems import GaitProblem, gait_options
from .seeds import hopping_in_place
from .symmetry import images, near_polyline

#: The families that branch off hopping in place, in the order of their branch points from apex height 1.2 down.
HOPPING_FAMILIES = ("PF", "P2")
#: Where along each symmetric family of the balanced body (fractions of its points) seeds are taken.
SEED_FRACTIONS = (0.1, 0.3, 0.5, 0.7, 0.9)


def hopping_branch(params) -> Branch:
    """Hopping in place from apex height 1.2 down to where the apex reaches one leg length, with its branch points."""
    sym = GaitProblem(params, "both")
    up = np.zeros(sym.B.shape[1])
    up[Y] = 1.0
    opts = gait_options(step=0.02, step_max=0.05, max_points=200)
    return continuation(sym, sym.reduce(hopping_in_place(1.2, sym.params)), -up, opts, stop=gait_stop("both"))


def _on(progress, label):
    """The engine's ``progress(n, p)`` for a branch on family ``label`` from this module's ``progress(label, n, p)``."""
    return None if progress is None else functools.partial(progress, label)


def from_hopping(params, options, *, progress=None) -> tuple:
    """The families that branch off hopping in place (:data:`HOPPING_FAMILIES`), each from ``dx = 0`` forward.

    ``progress``, if given, is called as ``progress(label, n, p)`` after each accepted point of a branch on family
    ``label`` (its ``n`` points so far, ``p`` the apex speed), as in :func:`from_balanced_body` and :func:`both_ways`.

    Returns ``(branches, hopping, junctions)``: the branches (their labels are
    the family keys), the hopping branch, and ``("PF", key, z)`` for every
    family after the first, where it branches off (pronking itself starts
    where it leaves hopping in place).
    """
    sym = GaitProblem(params, "both")
    hop = hopping_branch(params)
    bps = [s for s in hop.of_kind(Kind.BP) if s.test == "sym"]
    if not bps:
        raise ContinuationError("no branch point on hopping in place between apex height 1.2 and 1: no pronking")
    branches, junctions = [], []
    for key, bp in zip(HOPPING_FAMILIES, bps, strict=False):
        sw = switch_direction(sym, bp.z, sym.embed(hop.tangents[bp.index]), "sym")
        try:
            br = switch(sw, params, options, sign=1 if sw.direction[DX] > 0 else -1, progress=_on(progress, key))
        except BudgetExceeded:
            raise
        except ContinuationError as exc:
            if key == "PF":
                raise ContinuationError(f"could not switch from hopping in place onto pronking ({exc})") from None
            continue
        br = prepend_point(br, sym, bp.u)  # it starts where it leaves hopping in place, at dx = 0
        br = replace(br, labels=[key] * len(br.labels))
        branches.append(br)
        if key != "PF":
            junctions.append(("PF", key, bp.z.copy()))
    return branches, hop, junctions


def _stepped(reference, label):
    """The points of family ``label`` of the atlas ``reference`` that its continuation stepped to (``None`` if it
    has no such family): those it stores at its special points and junctions (:mod:`quadgait.atlas.through`)
    left out, so that the seeds are the same gaits whether the reference stores them or not."""
    pts = reference.families.get(label)
    if pts is None:
        return None
    marks = [s.z for s in reference.special if s.kind != Kind.END] + [j.z for j in reference.junctions]
    stored = {w.tobytes() for z in marks for w in images(np.asarray(z, dtype=float))}  # as stored: bit for bit
    # a family from hopping in place starts at dx = 0 where it leaves it: a point of its continuation, kept
    keep = [z.tobytes() not in stored or (i == 0 and abs(z[DX]) < 1e-9) for i, z in enumerate(pts)]
    return pts[keep]


def from_balanced_body(params, options, reference, *, progress=None) -> list:
    """The symmetric branches of an unbalanced body, carried over from the balanced body's atlas ``reference``.

    Points of its pronking and bounding families (:data:`SEED_FRACTIONS`)
    are continued in ``kr`` at fixed apex speed to the target body; each
    one that arrives and is not on a branch found already is continued in
    apex speed both ways, from ``dx = 0`` to ``max_speed`` (:func:`both_ways`).
    """
    found: list[Branch] = []
    for lab in ("PF", "BG", "BE"):
        pts = _stepped(reference, lab)
        if pts is None:
            continue
        for frac in SEED_FRACTIONS:
            z0 = pts[int(round(frac * (len(pts) - 1)))]
            if not options.p_min <= z0[DX] <= options.p_max:
                continue  # a seed faster than this atlas goes (the reference's range may be wider)
            try:
                z = continue_parameter(z0, reference.params, "kr", params.kr, "both").z
            except BudgetExceeded:
                raise
            except ContinuationError:
                continue  # this gait does not reach the target body at its speed
            if any(near_polyline(z, br.points) for br in found):
                continue
            found.append(both_ways(params, options, z, progress=progress))
    if not found:
        raise ContinuationError(
            f"no gait of the balanced body (kr = {balanced_kr(params.lb):.6g}) could be continued to kr = {params.kr:g}"
        )
    return found


def both_ways(params, options, z, *, progress=None) -> Branch:
    """The branch of symmetric gaits through ``z``, continued down and up in apex speed, as one branch."""
    prob = GaitProblem(params, "both")
    u = prob.reduce(z)
    t = prob.forward_tangent(u)
    halves = []
    for sense in (-t, t):
        stop = gait_stop("both")
        halves.append(gait_continuation(prob, u, sense, options, stop, _on(progress, classify(z, check=False))))
    return join_branches(*halves)


def reference_params(params):
    """The balanced body with the same ``lb`` (whose atlas seeds an unbalanced one)."""
    return replace(params, kr=balanced_kr(params.lb))


__all__ = [
    "HOPPING_FAMILIES",
    "SEED_FRACTIONS",
    "both_ways",
    "from_balanced_body",
    "from_hopping",
    "hopping_branch",
    "reference_params",
]
