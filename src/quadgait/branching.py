"""Branch points of the gait problem: symmetry, test functions and switching.

Symmetry
--------
The two legs of a pair are identical and share a joint, so exchanging the
hind legs (``S_H``: LH <-> RH) or the front legs (``S_F``: LF <-> RF) maps
solutions to solutions; the residual is equivariant, ``R(S z) = S R(z)``,
with the same permutation of entries (the 22 equations follow the layout of
``Z``). A gait fixed by a group ``G`` of these exchanges lives in the linear
subspace ``Fix(G)``:

- pronking and bounding (``PF``, ``B*``): both pairs together, ``G = {S_H, S_F}``;
- ``F*`` (hind pair together, front split): ``G = {S_H}``;
- ``H*`` (front pair together, hind split): ``G = {S_F}``;
- gallops ``G*``: no symmetry.

In the orthonormal coordinates of :func:`symmetry_basis` (torso and period;
pair sums; hind-pair differences; front-pair differences) the Jacobian at a
point of ``Fix(G)`` is block diagonal. The continuation of a family runs in
``Fix(G)`` (:class:`GaitProblem`), which keeps symmetric gaits exactly
symmetric and makes the tangent well defined even where the Jacobian of the
full problem has a larger null space.

Test functions
--------------
- ``"sym"``: ``det`` of the Jacobian restricted to ``Fix(G)``, with the
  y-periodicity row removed and bordered by the tangent. Energy conservation
  ties the periodicity rows together with the energy gradient at the apex as
  coefficients; the coefficient of ``y`` is ``M g`` plus spring terms and
  never vanishes for an apex in flight, so that row is the redundant one.
  The bordered matrix is regular at regular points and at folds and changes
  sign at a simple branch point inside ``Fix(G)`` (pronking to bounding).
- ``"hind"`` (when ``S_H`` is in ``G``): ``det`` of the 4 x 4 hind-difference
  block. It vanishes where a branch that breaks the hind pair's symmetry
  bifurcates (bounding to ``H*``, ``F*`` to gallop).
- ``"front"`` (when ``S_F`` is in ``G``): the same for the front pair
  (bounding to ``F*``, ``H*`` to gallop).

Each changes sign at its own kind of branch point only, so the three are
clean, separate indicators; determinants of small blocks are cheap.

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
junctions on the bounding branches instead. :func:`switch` and
:mod:`quadgait.atlas` apply that rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .continuation import Branch, ContinuationOptions, Problem, continuation
from .gaits import classify
from .params import as_params
from .solve import correct
from .stride import residual_and_jacobian

TORSO = (0, 1, 2, 3, 4, 21)
LH, LF, RH, RF = range(4)


def _leg_entries(leg: int):
    """Entries of ``Z`` (and ``R``) of one leg: angle, rate, touchdown, lift-off."""
    return (5 + 2 * leg, 6 + 2 * leg, 13 + 2 * leg, 14 + 2 * leg)


def symmetry_basis() -> dict:
    """Orthonormal bases (22, k) of the symmetry coordinates.

    Keys: ``"torso"`` (6: dx, y, dy, phi, dphi, T), ``"hsum"``, ``"fsum"``
    (4 each: (LH + RH)/sqrt 2 and (LF + RF)/sqrt 2 of angle, rate,
    touchdown, lift-off), ``"hdiff"``, ``"fdiff"`` (the differences).
    """
    r = 1.0 / np.sqrt(2.0)
    out = {"torso": np.eye(22)[:, list(TORSO)]}
    for name, (a, b), sign in (
        ("hsum", (LH, RH), 1),
        ("fsum", (LF, RF), 1),
        ("hdiff", (LH, RH), -1),
        ("fdiff", (LF, RF), -1),
    ):
        B = np.zeros((22, 4))
        for j, (ia, ib) in enumerate(zip(_leg_entries(a), _leg_entries(b), strict=True)):
            B[ia, j] = r
            B[ib, j] = sign * r
        out[name] = B
    return out


#: Symmetry groups by name: which pair exchanges fix the branch.
SYMMETRIES = {"both": ("H", "F"), "hind": ("H",), "front": ("F",), "none": ()}


def fixed_basis(symmetry: str) -> np.ndarray:
    """Orthonormal basis (22, k) of ``Fix(G)`` for a symmetry name of :data:`SYMMETRIES`."""
    if symmetry not in SYMMETRIES:
        raise ValueError(f"unknown symmetry {symmetry!r}; allowed: {', '.join(SYMMETRIES)}")
    b = symmetry_basis()
    g = SYMMETRIES[symmetry]
    cols = [b["torso"], b["hsum"], b["fsum"]]
    if "H" not in g:
        cols.append(b["hdiff"])
    if "F" not in g:
        cols.append(b["fdiff"])
    return np.hstack(cols)


def symmetry_of_label(label: str) -> str:
    """The symmetry group of a gait family (``PF``/``B*``: both, ``F*``: hind, ``H*``: front, ``G*``: none)."""
    return {"P": "both", "B": "both", "F": "hind", "H": "front", "G": "none"}[label[0]]


def swap(z, pair: str) -> np.ndarray:
    """Exchange the two legs of a pair (``"H"``, ``"F"``) or both (``"LR"``, the left/right mirror)."""
    z = np.array(z, dtype=float)
    w = z.copy()
    pairs = {"H": [(LH, RH)], "F": [(LF, RF)], "LR": [(LH, RH), (LF, RF)]}[pair]
    for a, b in pairs:
        ia, ib = list(_leg_entries(a)), list(_leg_entries(b))
        w[ia], w[ib] = z[ib], z[ia]
    return w


class GaitProblem(Problem):
    """The periodic-orbit problem restricted to ``Fix(G)``, for :func:`quadgait.continuation.continuation`.

    Coordinates ``u = B^T z`` with ``B`` = :func:`fixed_basis`; equations
    ``F(u) = B^T R(B u)`` (rows outside ``Fix(G)`` vanish identically there).
    The speed is the apex speed ``dx = z[0] = u[0]``.
    """

    def __init__(self, params=None, symmetry: str = "both", targets=(), join_radius: float = 0.05):
        self.params = as_params(params)
        self.symmetry = symmetry
        self.B = fixed_basis(symmetry)
        # known junctions (and their images under the pair exchanges) at which the branch ends
        self.targets = [w for z in targets for w in images(z)]
        self.join_radius = join_radius
        basis = symmetry_basis()
        g = SYMMETRIES[symmetry]
        self.blocks = {}
        if "H" in g:
            self.blocks["hind"] = basis["hdiff"]
        if "F" in g:
            self.blocks["front"] = basis["fdiff"]
        self.test_names = ("sym", *self.blocks)
        self._cache = (None, None)
        self.reset()

    def reset(self):
        """Start a new branch: forget the previous point, the first point and the families seen."""
        self._prev = None
        self._seen_own = False
        self._first = None
        self._far = 0.0

    # -- coordinates
    def embed(self, u):
        return self.B @ np.asarray(u, dtype=float)

    def reduce(self, z):
        """Coordinates of ``z`` (projected onto ``Fix(G)``)."""
        return self.B.T @ np.asarray(z, dtype=float)

    def speed(self, u):
        return float(u[0])

    def forward_tangent(self, u):
        """Unit tangent of the family at ``u``, oriented towards higher apex speed."""
        _, JF = self.evaluate(u)
        t = self.tangent(u, JF)
        return t if t[0] > 0 else -t

    # -- equations
    def full(self, u):
        """Residual (22,) and full Jacobian (22, 22) at the point ``B u`` (NaN where ``Z`` is invalid)."""
        key = np.asarray(u, dtype=float).tobytes()
        if self._cache[0] != key:
            try:
                value = residual_and_jacobian(self.embed(u), self.params)
            except ValueError:  # e.g. a Newton step to T <= 0: the corrector sees NaN and backs off
                value = (np.full(22, np.nan), np.full((22, 22), np.nan))
            self._cache = (key, value)
        return self._cache[1]

    def evaluate(self, u):
        R, J = self.full(u)
        with np.errstate(invalid="ignore"):  # NaN (an invalid Z) passes through to the corrector, which backs off
            return self.B.T @ R, self.B.T @ J @ self.B

    def test_functions(self, u, JF, t):
        rows = np.delete(JF, 1, axis=0)  # drop the redundant y-periodicity row
        vals = [np.linalg.det(np.vstack([rows, t]))]
        _, J = self.full(u)
        for C in self.blocks.values():
            vals.append(np.linalg.det(C.T @ J @ C))
        return np.array(vals, dtype=float)

    def label(self, u):
        return classify(self.embed(u))

    def stop(self, u, label, labels):
        """End a branch that reaches a known junction, closes on itself, or comes back to a more symmetric family.

        A known junction (:attr:`targets`) counts as reached when the segment
        from the previous point to this one passes within :attr:`join_radius`
        of it or of one of its images under the pair exchanges. A branch that
        has gone more than ten join radii from its first point and comes back
        within one join radius of it is a closed curve, complete.
        """
        z = canonical(self.embed(u))
        prev, self._prev = self._prev, z
        if self._first is None:
            self._first = z
        self._far = max(self._far, float(np.linalg.norm(z - self._first)))
        if prev is not None:
            for k, target in enumerate(self.targets):
                if _segment_distance(target, prev, z) < self.join_radius:
                    return f"reached junction {k // 4}"
            # a closed branch (an isola) is complete once it comes back to where it started
            if self._far > 10 * self.join_radius and _segment_distance(self._first, prev, z) < self.join_radius:
                return "closed loop"
        if self.symmetry == "both":
            first = next((lab for lab in labels if lab != "PF"), None)
            if first is not None and label == "PF":
                return f"rejoined PF after {first}"
            return None
        own = symmetry_of_label(label)
        if own == self.symmetry:
            self._seen_own = True
        elif self._seen_own:
            return f"rejoined {label}"
        return None


def _segment_distance(p, a, b) -> float:
    """Distance from ``p`` to the segment ``[a, b]``."""
    ab = b - a
    s = np.clip((p - a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + s * ab)))


def polyline_distance(p, pts) -> float:
    """Distance from ``p`` to the polyline through the rows of ``pts`` (to the point itself if there is one row)."""
    pts = np.asarray(pts, dtype=float)
    if len(pts) == 1:
        return float(np.linalg.norm(p - pts[0]))
    a = pts[:-1]
    ab = pts[1:] - a
    s = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(p - (a + s[:, None] * ab), axis=1)))


def canonical(z) -> np.ndarray:
    """``z`` (or each row of an ``(n, 22)`` array) with its event times wrapped into ``[0, T)``.

    One representative of the same gait: event times only count modulo
    ``T``, so continuation can carry a gait's touchdowns and lift-offs to
    other representatives; comparisons of gaits use this form.
    """
    w = np.array(z, dtype=float)
    w[..., 13:21] = np.mod(w[..., 13:21], w[..., 21:22])
    return w


def images(z) -> list:
    """``z`` and its images under the hind, front and both-pair exchanges (4 arrays, in canonical form)."""
    z = canonical(z)
    return [z, swap(z, "H"), swap(z, "F"), swap(z, "LR")]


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
    """A branch switch: where, onto which symmetry, in which direction (in ``Z``)."""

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
    lost = "H" if test == "hind" else "F"
    remaining = tuple(p for p in SYMMETRIES[problem.symmetry] if p != lost)
    new_sym = next(k for k, g in SYMMETRIES.items() if g == remaining)
    return Switch(np.asarray(z_bp, float), new_sym, v / np.linalg.norm(v), test)


def switch(
    sw: Switch,
    params=None,
    options: ContinuationOptions | None = None,
    sign: int = 1,
    progress=None,
    targets=(),
):
    """Follow the new branch of a :class:`Switch` in the sense ``sign * direction``.

    The first point is ``z_bp + ds * direction`` corrected in the hyperplane
    orthogonal to the direction; from there, ordinary continuation.

    Returns
    -------
    Branch or None (if no point could be corrected onto the new branch).
    """
    opts = options or ContinuationOptions()
    prob = GaitProblem(params, sw.symmetry, targets=targets)
    v = prob.reduce(sign * sw.direction)
    v /= np.linalg.norm(v)
    u_bp = prob.reduce(sw.z)
    ds = opts.step
    while ds >= opts.step_min:
        c = correct(prob.evaluate, u_bp + ds * v, v, opts.tol, opts.max_iterations, prob.project)
        # accept only a point that moved off the old branch along the new direction
        if c.converged and (c.u - u_bp) @ v > 0.5 * ds:
            return continuation(prob, c.u, v, opts, progress=progress)
        ds *= opts.shrink
    return None


__all__ = [
    "SYMMETRIES",
    "Branch",
    "GaitProblem",
    "Switch",
    "canonical",
    "crossing_direction",
    "polyline_distance",
    "fixed_basis",
    "images",
    "swap",
    "switch",
    "switch_direction",
    "symmetry_basis",
    "symmetry_of_label",
]
