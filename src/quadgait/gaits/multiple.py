"""The multiple point on pronking (junction A): its null space, its symmetry, and every branch through it.

At junction A all three test functions of pronking vanish together
(:mod:`quadgait.gaits.problems`); the Jacobian of the 21 independent equations
(the residual without its redundant ``y``-periodicity row) has a null
space of dimension four there instead of one. This module finds the
branches through such a point from the point itself, by a Lyapunov-Schmidt
reduction written out to second order.

Symmetry of the null space
--------------------------
Pronking is fixed by the group ``{1, S_H, S_F, S_H S_F}`` of pair exchanges
(:mod:`quadgait.gaits.symmetry`). Its linear action on ``Z`` splits ``R^22`` into
three isotypic components, by how ``(S_H, S_F)`` act: ``(+, +)`` the torso,
period and pair sums (``Fix(S_H, S_F)``), ``(-, +)`` the hind differences,
``(+, -)`` the front differences; the fourth character ``(-, -)`` does not
occur. The Jacobian at a symmetric point maps each component into itself,
so its null space splits too. At A (:func:`analyse`):

- ``(+, +)``: two vectors, the pronking tangent ``t`` and the bounding
  direction ``b``;
- ``(-, +)``: one, ``h`` (the hind legs split);
- ``(+, -)``: one, ``f`` (the front legs split).

The hind- and front-difference blocks of the Jacobian coincide all along
pronking of the default body: with the pitch at rest and the hip and
shoulder at the same height, each leg pair sees the same torso motion, and
a split of one pair changes no force on the torso to first order. That is
why both pair tests vanish at one point; that the bounding test vanishes
there too is what makes A a multiple point (it does not move with the
torso's inertia ``J``, which pronking never feels).

The reduced equations
---------------------
Write a point near A as ``z_A + a t + b b + h h + f f + w`` with ``w``
outside the null space. The equations split the same way: three left null
vectors ``psi_s``, ``psi_h``, ``psi_f``, one per component. To second order
the reduced (bifurcation) equations are ``g_k = 1/2 psi_k . D^2R[xi, xi]``,
and equivariance leaves only these terms (:attr:`MultiplePoint.coefficients`,
``C[k, i, j] = psi_k . D^2R[phi_i, phi_j]``)::

    g_s = 1/2 (2 C_tb a b + C_bb b^2 + C_hh h^2 + C_ff f^2)   (C_tt = 0: pronking)
    g_h = h (C_th a + C_bh b)
    g_f = f (C_tf a + C_bf b)

Their solution lines through the origin are the tangents of the branches
through A (:func:`directions`):

- ``h = f = 0``: pronking (``b = 0``) and **bounding**, ``a : b = -C_bb : 2 C_tb``;
- ``h = 0``, ``f != 0``: a **half-bound with the front pair split**
  (``F*``, in ``Fix(S_H)``), ``a : b = -C_bf : C_tf`` and
  ``f^2 = -(2 C_tb a b + C_bb b^2) / C_ff``, two lines (``+-f``, images
  under ``S_F``);
- ``f = 0``, ``h != 0``: the same with the hind pair split (``H*``, in ``Fix(S_F)``);
- ``h != 0`` and ``f != 0``: the two linear conditions give ``a = b = 0``
  to this order and ``C_hh h^2 + C_ff f^2 = 0``, so ``h = +-r f`` with
  ``r = sqrt(-C_ff / C_hh)``: two **gallop** curves whose speed changes
  only at second order (a pitchfork); their two arms are images under the
  left/right mirror ``S_H S_F``. With ``h = f`` the left legs land together
  and the right legs together (a *pace*), with ``h = -f`` the diagonal
  pairs do (a *trot*); ``S_H`` maps one to the other.

Each line is followed from A in both senses in its fixed-point subspace
(:func:`follow`); a gallop curve in one sense (the other is its mirror).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.layout import DPHI, Y
from ..model.params import as_params
from ..stride.orbit import residual_and_jacobian
from .branching import Switch, switch
from .symmetry import symmetry_basis

#: Singular values (of the 21 x 22 Jacobian) below this count as zero at a multiple point.
KERNEL_TOL = 1e-6
#: Step of the central differences of the Jacobian that give the second derivatives.
H_SECOND = 1e-4
#: Names of the null vectors, in the order of :attr:`MultiplePoint.kernel`'s columns.
KERNEL_NAMES = ("t", "b", "h", "f")


def _components() -> dict:
    """The isotypic components of ``R^22`` under the pair exchanges: name -> (characters, basis (22, k))."""
    b = symmetry_basis()
    return {
        "sym": ((1, 1), np.hstack([b["torso"], b["hsum"], b["fsum"]])),
        "hind": ((-1, 1), b["hdiff"]),
        "front": ((1, -1), b["fdiff"]),
    }


def _equations(z, params):
    """The 21 independent equations (``R`` without its ``y``-periodicity row) and their Jacobian (21, 22)."""
    R, J = residual_and_jacobian(z, params)
    return np.delete(R, Y), np.delete(J, Y, axis=0)


def _null(M):
    """Smallest singular values of ``M`` and the right and left singular vectors that go with them."""
    U, S, Vt = np.linalg.svd(M)
    return S, Vt, U


@dataclass
class Direction:
    """The tangent at the multiple point of a branch through it.

    Attributes
    ----------
    name : str
        ``"bounding"``, ``"half-bound F"``, ``"half-bound H"``, ``"pace"`` or ``"trot"``.
    symmetry : str
        The group whose fixed subspace the branch lies in (:data:`quadgait.gaits.symmetry.SYMMETRIES`).
    xi : ndarray (4,)
        Coordinates in the null-space basis ``t, b, h, f`` (unit length).
    vector : ndarray (22,)
        The same direction in ``Z``.
    senses : tuple of int
        The senses followed: ``(1, -1)`` for a line through the point, ``(1,)`` for a gallop
        curve whose other arm is its mirror image.
    images : int
        How many distinct half-branches each followed one stands for: 2 for a half-bound (its
        image under the pair exchange it breaks is another line) and for a gallop (its other
        arm), 1 for bounding.
    """

    name: str
    symmetry: str
    xi: np.ndarray
    vector: np.ndarray
    senses: tuple = (1, -1)
    images: int = 1


@dataclass
class MultiplePoint:
    """The analysis of a multiple point (:func:`analyse`).

    Attributes
    ----------
    z : ndarray (22,)
    singular_values : ndarray
        The five smallest singular values of the 21 x 22 Jacobian (its null space has one more
        dimension than it has zero singular values).
    kernel : ndarray (22, 4)
        Null vectors ``t`` (the pronking tangent), ``b``, ``h``, ``f`` (:data:`KERNEL_NAMES`).
    dimensions : dict
        Dimension of the null space in each isotypic component (``"sym"``, ``"hind"``, ``"front"``).
    left : ndarray (21, 3)
        Left null vectors ``psi_s``, ``psi_h``, ``psi_f``.
    coefficients : ndarray (3, 4, 4)
        ``C[k, i, j] = psi_k . D^2R[phi_i, phi_j]`` (module docstring).
    directions : list of Direction
    """

    z: np.ndarray
    singular_values: np.ndarray
    kernel: np.ndarray
    dimensions: dict
    left: np.ndarray
    coefficients: np.ndarray
    directions: list = field(default_factory=list)

    def n_branches(self) -> int:
        """Number of half-branches that leave the point, mirror images included (two of them are pronking's)."""
        return 2 + sum(len(d.senses) * d.images for d in self.directions)

    def forbidden(self) -> float:
        """The largest coefficient that equivariance (and pronking being a solution) makes zero, relative to the
        largest coefficient: a measure of how well the point is located and the derivatives computed."""
        C = np.abs(self.coefficients)
        allowed = np.zeros(C.shape, dtype=bool)
        t, b, h, f = range(4)
        for i, j in ((t, b), (b, t), (b, b), (h, h), (f, f)):
            allowed[0, i, j] = True
        for i, j in ((t, h), (h, t), (b, h), (h, b)):
            allowed[1, i, j] = True
        for i, j in ((t, f), (f, t), (b, f), (f, b)):
            allowed[2, i, j] = True
        return float(C[~allowed].max() / C[allowed].max())


def analyse(z, tangent, params=None) -> MultiplePoint:
    """The null space, its symmetry and the reduced equations at the multiple point ``z`` (module docstring).

    Parameters
    ----------
    z : array (22,)
        The point (a located branch point of pronking).
    tangent : array (22,)
        The pronking tangent there (any length or sense); ``t`` is the null vector closest to it.
    params : Params, optional

    Raises
    ------
    ValueError
        If the null space is not four-dimensional with dimensions 2, 1, 1 in the components
        ``sym``, ``hind``, ``front``: ``z`` is not this kind of multiple point.
    """
    p = as_params(params)
    z = np.asarray(z, dtype=float)
    _, J = _equations(z, p)
    S = np.linalg.svd(J, compute_uv=False)
    n_null = int(np.sum(S < KERNEL_TOL)) + J.shape[1] - J.shape[0]  # 21 equations in 22 unknowns: one for free
    comps = _components()
    rows = {name: np.delete(C, Y, axis=0) for name, (_, C) in comps.items()}
    rows["sym"] = rows["sym"][:, np.linalg.norm(rows["sym"], axis=0) > 0]  # the y row is gone
    vecs, left, dims = {}, {}, {}
    for name, (_, C) in comps.items():
        s, Vt, U = _null(rows[name].T @ J @ C)
        dims[name] = int(np.sum(s < KERNEL_TOL)) + max(0, C.shape[1] - rows[name].shape[1])
        vecs[name] = C @ Vt[-max(dims[name], 1) :].T
        left[name] = rows[name] @ U[:, -1]
    if n_null != 4 or dims != {"sym": 2, "hind": 1, "front": 1}:
        raise ValueError(
            f"not a multiple point of pronking's kind: null space of dimension {n_null} "
            f"(components {dims}; need 4, split 2, 1, 1); smallest singular values {S[-5:]}"
        )
    K2 = vecs["sym"]
    c = K2.T @ np.asarray(tangent, dtype=float)
    t = K2 @ c / np.linalg.norm(c)
    b = K2 @ np.array([c[1], -c[0]]) / np.linalg.norm(c)
    Phi = np.column_stack([t, b, vecs["hind"][:, 0], vecs["front"][:, 0]])
    Psi = np.column_stack([left["sym"], left["hind"], left["front"]])
    second = []
    for i in range(4):  # D^2R[phi_i, .] from central differences of the exact Jacobian
        hi = H_SECOND * Phi[:, i]
        second.append((_equations(z + hi, p)[1] - _equations(z - hi, p)[1]) / (2 * H_SECOND))
    C = np.array([[[Psi[:, k] @ second[i] @ Phi[:, j] for j in range(4)] for i in range(4)] for k in range(3)])
    C = 0.5 * (C + C.transpose(0, 2, 1))
    mp = MultiplePoint(z.copy(), S[-5:], Phi, dims, Psi, C)
    mp.directions = directions(C, Phi)
    return mp


def _unit(xi, Phi, name, symmetry, senses=(1, -1), images=1) -> Direction:
    xi = np.asarray(xi, dtype=float) / np.linalg.norm(xi)
    v = Phi @ xi
    return Direction(name, symmetry, xi, v / np.linalg.norm(v), senses, images)


def directions(C, Phi) -> list:
    """The branch directions through the multiple point from the reduced equations' coefficients ``C``.

    Pronking itself (``t``) is not listed. A half-bound or gallop whose
    squared split would be negative does not exist to this order and is
    left out.
    """
    Cs, Ch, Cf = C
    t, b, h, f = range(4)
    bounding = np.array([-Cs[b, b], 2 * Cs[t, b], 0, 0])
    if (Phi @ bounding)[DPHI] < 0:
        bounding = -bounding  # sense +1 leaves towards gathered suspension (BG), -1 towards extended (BE)
    out = [_unit(bounding, Phi, "bounding", "both")]
    for name, symmetry, k, (Ck, split) in (("half-bound F", "hind", f, (Cf, f)), ("half-bound H", "front", h, (Ch, h))):
        a_, b_ = -Ck[b, split], Ck[t, split]
        sq = -(2 * Cs[t, b] * a_ * b_ + Cs[b, b] * b_**2) / Cs[k, k]
        if sq > 0:
            xi = np.zeros(4)
            xi[[t, b, k]] = a_, b_, np.sqrt(sq)
            if xi[b] < 0:
                xi = -xi
            xi[k] = abs(xi[k])
            out.append(_unit(xi, Phi, name, symmetry, images=2))
    r2 = -Cs[f, f] / Cs[h, h]
    if r2 > 0:
        r = np.sqrt(r2)
        out.append(_unit([0, 0, r, 1], Phi, "pace", "none", (1,), 2))
        out.append(_unit([0, 0, -r, 1], Phi, "trot", "none", (1,), 2))
    return out


def switches(mp: MultiplePoint, names=None, skip=()) -> list:
    """The switches onto every branch through the multiple point: ``(direction, sense, Switch)`` triples.

    One per sense of each direction (:attr:`Direction.senses`); ``names``
    picks directions by :attr:`Direction.name` (default all), ``skip`` leaves
    some out.
    """
    out = []
    for d in mp.directions:
        if (names is not None and d.name not in names) or d.name in skip:
            continue
        sw = Switch(mp.z, d.symmetry, d.vector, d.name)
        out += [(d, sense, sw) for sense in d.senses]
    return out


def follow(mp: MultiplePoint, params=None, options=None, targets=(), names=None) -> list:
    """Every branch through the multiple point, started there: ``(direction, sense, Branch)`` triples.

    Each branch is :func:`quadgait.gaits.branching.switch`'s (first point
    ``z + ds * sense * vector`` corrected in the direction's fixed
    subspace, then continued with ``targets`` as junctions to end on), for
    the switches of :func:`switches`.
    """
    return [
        (d, sense, switch(sw, params, options, sign=sense, targets=targets)) for d, sense, sw in switches(mp, names)
    ]


__all__ = [
    "H_SECOND",
    "KERNEL_NAMES",
    "KERNEL_TOL",
    "Direction",
    "MultiplePoint",
    "analyse",
    "directions",
    "follow",
    "switches",
]
