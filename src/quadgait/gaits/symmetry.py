"""The pair-exchange symmetries of the quadruped, their fixed subspaces, and distances between gaits.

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
point of ``Fix(G)`` is block diagonal; :class:`quadgait.gaits.problems.GaitProblem`
continues a family inside ``Fix(G)``.

Two gaits are the same when they agree up to the wrap of event times
(:func:`quadgait.model.layout.canonical`) and the pair exchanges
(:func:`images`); :func:`is_near` and :func:`near_polyline` compare them so.
"""

from __future__ import annotations

import numpy as np

from ..model.layout import PERIOD, TORSO, canonical, leg_entries
from .families import family_of

#: Legs by index (LEGS order).
LH, LF, RH, RF = range(4)
#: Symmetry groups by name, each with the pair exchanges that fix its branches.
SYMMETRIES = {"both": ("H", "F"), "hind": ("H",), "front": ("F",), "none": ()}


def symmetry_basis() -> dict:
    """Orthonormal bases (22, k) of the symmetry coordinates.

    Keys: ``"torso"`` (6: dx, y, dy, phi, dphi, T), ``"hsum"``, ``"fsum"``
    (4 each: (LH + RH)/sqrt 2 and (LF + RF)/sqrt 2 of angle, rate,
    touchdown, lift-off), ``"hdiff"``, ``"fdiff"`` (the differences).
    """
    r = 1.0 / np.sqrt(2.0)
    torso = [*range(TORSO.start, TORSO.stop), PERIOD]
    out = {"torso": np.eye(22)[:, torso]}
    for name, (a, b), sign in (
        ("hsum", (LH, RH), 1),
        ("fsum", (LF, RF), 1),
        ("hdiff", (LH, RH), -1),
        ("fdiff", (LF, RF), -1),
    ):
        B = np.zeros((22, 4))
        for j, (ia, ib) in enumerate(zip(leg_entries(a), leg_entries(b), strict=True)):
            B[ia, j] = r
            B[ib, j] = sign * r
        out[name] = B
    return out


def check_symmetry(symmetry: str) -> str:
    """``symmetry`` if it names a group of :data:`SYMMETRIES`, else ``ValueError``."""
    if symmetry not in SYMMETRIES:
        raise ValueError(f"unknown symmetry {symmetry!r}; allowed: {', '.join(SYMMETRIES)}")
    return symmetry


def fixed_basis(symmetry: str) -> np.ndarray:
    """Orthonormal basis (22, k) of ``Fix(G)`` for a symmetry name of :data:`SYMMETRIES`."""
    b = symmetry_basis()
    g = SYMMETRIES[check_symmetry(symmetry)]
    cols = [b["torso"], b["hsum"], b["fsum"]]
    if "H" not in g:
        cols.append(b["hdiff"])
    if "F" not in g:
        cols.append(b["fdiff"])
    return np.hstack(cols)


def symmetry_of_label(label: str) -> str:
    """The symmetry group of a gait family (``PF``/``B*``: both, ``F*``: hind, ``H*``: front, ``G*``: none):
    :attr:`quadgait.gaits.families.Family.symmetry` of :func:`quadgait.gaits.families.family_of`."""
    return family_of(label).symmetry


def broken_by(symmetry: str, lost: str) -> str:
    """The group left when the pair exchange ``lost`` (``"H"`` or ``"F"``) is broken in ``symmetry``."""
    remaining = tuple(p for p in SYMMETRIES[check_symmetry(symmetry)] if p != lost)
    return next(k for k, g in SYMMETRIES.items() if g == remaining)


def swap(z, pair: str) -> np.ndarray:
    """Exchange the two legs of a pair (``"H"``, ``"F"``) or both (``"LR"``, the left/right mirror)."""
    exchanges = {"H": [(LH, RH)], "F": [(LF, RF)], "LR": [(LH, RH), (LF, RF)]}
    if pair not in exchanges:
        raise ValueError(f"pair must be one of {', '.join(exchanges)}, got {pair!r}")
    z = np.array(z, dtype=float)
    w = z.copy()
    pairs = exchanges[pair]
    for a, b in pairs:
        ia, ib = list(leg_entries(a)), list(leg_entries(b))
        w[ia], w[ib] = z[ib], z[ia]
    return w


def images(z) -> list:
    """``z`` and its images under the hind, front and both-pair exchanges (4 arrays, in canonical form)."""
    z = canonical(z)
    return [z, swap(z, "H"), swap(z, "F"), swap(z, "LR")]


def segment_distance(p, a, b) -> float:
    """Distance from ``p`` to the segment ``[a, b]``."""
    return float(segment_distances(np.asarray(p, dtype=float)[None], a, b)[0])


def segment_distances(ps, a, b) -> np.ndarray:
    """Distances from each row of ``ps`` to the segment ``[a, b]``."""
    ab = b - a
    s = np.clip((ps - a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
    return np.linalg.norm(ps - (a + s[:, None] * ab), axis=1)


def polyline_distance(p, pts) -> float:
    """Distance from ``p`` to the polyline through the rows of ``pts`` (to the point itself if there is one row)."""
    pts = np.asarray(pts, dtype=float)
    if len(pts) == 1:
        return float(np.linalg.norm(p - pts[0]))
    a = pts[:-1]
    ab = pts[1:] - a
    s = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(p - (a + s[:, None] * ab), axis=1)))


def is_near(z, points, tol: float) -> bool:
    """Whether ``z``, or one of its :func:`images`, is within ``tol`` of one of ``points`` (in canonical form)."""
    return any(np.linalg.norm(w - canonical(p)) < tol for p in points for w in images(z))


def near_polyline(z, pts, radius: float = 0.05) -> bool:
    """Whether ``z`` (or an image) lies within ``radius`` of the polyline through ``pts`` (in canonical form)."""
    pts = canonical(pts)
    return any(polyline_distance(w, pts) < radius for w in images(z))


__all__ = [
    "SYMMETRIES",
    "broken_by",
    "check_symmetry",
    "fixed_basis",
    "images",
    "is_near",
    "near_polyline",
    "polyline_distance",
    "segment_distance",
    "segment_distances",
    "swap",
    "symmetry_basis",
    "symmetry_of_label",
]
