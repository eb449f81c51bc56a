"""Branch switching: from a branch point of one gait family onto the family that crosses it.

At a simple branch point found by the gait problem's test functions
(:class:`quadgait.problems.GaitProblem`) the new branch leaves in a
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
space (tangent, bounding, two half-bound directions). Inside ``Fix(S_H,
S_F)`` it is a simple branch point, so the atlas switches there with the
null vector of the symmetric block only, which gives the two halves ``BG``
and ``BE`` of the bounding branch. It does not switch onto half-bounds at
the multiple point (their directions mix with the others and a null vector
alone sends the corrector astray); it reaches them through the simple
junctions on the bounding branches instead. :mod:`quadgait.atlas` applies
that rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .engine import ContinuationOptions, continuation
from .errors import ContinuationError
from .layout import DX, canonical
from .problems import GaitProblem
from .seeds import find_pronking
from .solve import correct
from .symmetry import broken_by, images, segment_distance, segment_distances, symmetry_of_label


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


def gait_stop(symmetry: str, targets=(), join_radius: float = 0.05):
    """The stop rule of a gait branch continued in ``Fix(G)`` of ``symmetry``, for :func:`quadgait.engine.continuation`.

    The branch ends when

    - the segment from the previous point to the new one passes within
      ``join_radius`` of a known junction in ``targets`` or of one of its
      images under the pair exchanges (``"reached junction k"``);
    - it has gone more than ten join radii from its first point and comes
      back within one join radius of it: a closed curve, complete
      (``"closed loop"``);
    - it comes back to a more symmetric family: pronking again after another
      family on a ``"both"`` branch, or a family of another symmetry after
      its own (``"rejoined ..."``).

    Returns ``stop(points, labels)``, which depends on nothing but its
    arguments: the same rule can serve any number of runs.
    """
    known = np.array([w for z in targets for w in images(z)]).reshape(-1, 22)

    def stop(points, labels):
        if len(points) >= 3:  # the start (points[0]) is never tested, as a branch may start at a junction
            z, prev, first = canonical(points[-1]), canonical(points[-2]), canonical(points[1])
            near = np.flatnonzero(segment_distances(known, prev, z) < join_radius)
            if len(near):
                return f"reached junction {int(near[0]) // 4}"
            far = float(np.linalg.norm(canonical(np.asarray(points[1:])) - first, axis=1).max())
            if far > 10 * join_radius and segment_distance(first, prev, z) < join_radius:
                return "closed loop"
        label = labels[-1]
        if symmetry == "both":
            other = next((lab for lab in labels if lab != "PF"), None)
            return f"rejoined PF after {other}" if other is not None and label == "PF" else None
        if symmetry_of_label(label) == symmetry:
            return None
        seen_own = any(symmetry_of_label(lab) == symmetry for lab in labels[1:-1])
        return f"rejoined {label}" if seen_own else None

    return stop


def switch(
    sw: Switch, params=None, options: ContinuationOptions | None = None, sign: int = 1, progress=None, targets=()
):
    """Follow the new branch of a :class:`Switch` in the sense ``sign * direction``.

    The first point is ``z_bp + ds * direction`` corrected in the hyperplane
    orthogonal to the direction; from there, ordinary continuation with the
    stop rule :func:`gait_stop` (``targets``: known junctions at which the
    branch ends).

    Returns
    -------
    Branch
        The new branch, from next to the branch point to where it ends.

    Raises
    ------
    ContinuationError
        If no point could be corrected onto the new branch.
    """
    opts = options or ContinuationOptions()
    prob = GaitProblem(params, sw.symmetry)
    v = prob.reduce(sign * sw.direction)
    v /= np.linalg.norm(v)
    u_bp = prob.reduce(sw.z)
    ds = opts.step
    while ds >= opts.step_min:
        c = correct(prob.evaluate, u_bp + ds * v, v, opts.tol, opts.max_iterations, prob.project)
        # accept only a point that moved off the old branch along the new direction
        if c.converged and (c.u - u_bp) @ v > 0.5 * ds:
            return continuation(prob, c.u, v, opts, stop=gait_stop(sw.symmetry, targets), progress=progress)
        ds *= opts.shrink
    raise ContinuationError(
        f"switch at dx = {sw.z[DX]:.6f} ({sw.test}): no point could be corrected onto the new branch"
    )


def first_pronking_branch_point(params=None, start: float = 1.0, p_max: float = 10.0) -> float:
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
    opts = ContinuationOptions(p_max=p_max, stop_at_bp=True)
    bps = continuation(prob, u0, prob.forward_tangent(u0), opts, stop=gait_stop("both")).of_kind("bp")
    if not bps:
        raise ContinuationError(f"no branch point on pronking between apex speed {start:g} and {p_max:g}")
    return float(bps[0].z[DX])


__all__ = [
    "Switch",
    "crossing_direction",
    "first_pronking_branch_point",
    "gait_stop",
    "switch",
    "switch_direction",
]
