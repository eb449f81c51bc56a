"""Gait labels from footfall patterns (the table of :ref:`conventions`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.layout import DPHI, DX, LIFTOFF, PERIOD, TOUCHDOWN, check_z
from ..stride.orbit import residual

#: The largest apex speed (sqrt(g l0)) that atlases, body maps and the first pronking branch go to by default.
SPEED_BOUND = 10.0
#: The nine gait families of the model.
FAMILIES = ("PF", "BG", "BE", "FG", "FE", "HG", "HE", "GG", "GE")
#: Families the atlas finds beyond the paper's nine, keyed by how they are found, not by :func:`classify`
#: (whose nine labels stay the coarse level). ``"GP"``: the *pace* that leaves the multiple point A, left
#: legs together and right legs together, the pitch at rest (:mod:`quadgait.gaits.multiple`); :func:`classify`
#: calls its points ``GG`` or ``GE`` by the sign of a pitch rate that is zero up to rounding. ``"P2"``: the
#: second pronking family from hopping in place (:mod:`quadgait.gaits.primaries`), all four legs together like
#: ``PF`` (which :func:`classify` calls it), its legs tilted back at the apex.
NEW_FAMILIES = ("P2", "GP")
#: Every family key an atlas may hold, in the order atlases list them.
ATLAS_FAMILIES = FAMILIES + NEW_FAMILIES
#: Default tolerance (time units) under which two touchdown times count as equal.
TD_TOL = 1e-6


def _circular_gap(a: float, b: float, T: float) -> float:
    """Distance between two times on a circle of circumference ``T``."""
    d = abs((a - b) % T)
    return min(d, T - d)


#: A ``Z`` whose residual exceeds this is not a gait (:func:`classify` says so); gaits have ``max |R| <= 1e-9``.
NOT_A_GAIT = 1e-6


def check_residual(R, what: str = "Z") -> None:
    """Raise ``ValueError`` (with the residual) if the residual ``R`` of ``what`` is above :data:`NOT_A_GAIT`."""
    r = float(np.abs(R).max())
    if not r <= NOT_A_GAIT:
        raise ValueError(
            f"{what} is not a gait: max|R| = {r:.2e} (a gait has max|R| <= 1e-9; the limit here is {NOT_A_GAIT:g})"
        )


def check_gait(z, params=None, what: str = "Z") -> np.ndarray:
    """``z`` if it is a gait of ``params`` (``max |R|`` at most :data:`NOT_A_GAIT`), else ``ValueError``."""
    z = check_z(z)
    check_residual(residual(z, params), what)  # residual() checks the stride itself
    return z


def classify(z, tol: float = TD_TOL, params=None, check: bool = True) -> str:
    """Gait label of a solution ``Z`` from its touchdown times.

    Two touchdowns are simultaneous when their times, taken modulo ``T``,
    differ by at most ``tol`` (default :data:`quadgait.gaits.families.TD_TOL` = 1e-6 time units,
    well above the ~1e-10 spread that a converged symmetric solution shows,
    and well below the splitting of a gait one continuation step away from
    its branch point). Then, by the table of :ref:`conventions`:

    - all four together: ``"PF"`` (pronking, no suffix);
    - hind pair together, front pair together, hind and front apart: ``"B"``;
    - hind pair together, front pair split: ``"F"``;
    - front pair together, hind pair split: ``"H"``;
    - neither pair together: ``"G"``;

    followed by ``"G"`` (gathered suspension) if the apex pitch rate
    ``dphi = Z[4] > 0`` and ``"E"`` (extended) otherwise.

    With ``check`` (the default) ``Z`` must be a gait of the body
    ``params``: a vector whose residual is above :data:`NOT_A_GAIT` raises
    ``ValueError`` (it has a footfall pattern but no gait). ``check=False``
    labels the pattern of any ``Z``, as for hand-built examples.

    Examples
    --------
    >>> import quadgait
    >>> quadgait.classify(quadgait.hopping_in_place())
    'PF'
    """
    z = check_gait(z, params) if check else check_z(z)
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol!r}")
    T = z[PERIOD]
    td = z[TOUCHDOWN]  # LH, LF, RH, RF
    hind = _circular_gap(td[0], td[2], T) <= tol
    front = _circular_gap(td[1], td[3], T) <= tol
    if hind and front:
        if _circular_gap(td[0], td[1], T) <= tol:
            return "PF"
        base = "B"
    elif hind:
        base = "F"
    elif front:
        base = "H"
    else:
        base = "G"
    return base + ("G" if z[DPHI] > 0 else "E")


@dataclass(frozen=True)
class Family:
    """A kind of gait family: its letter, its symmetry group, its mirror images and its labels (:func:`family_of`).

    ``mirrors`` are the pair exchanges whose images of its gaits are other gaits (``"H"``: the hind legs swapped,
    ``"F"``: the front legs, ``"LR"``: both, the left/right mirror); pronking and bounding are their own images. An
    atlas stores each family's images under ``"<key>~<pair>"`` (:func:`mirror_key`).
    """

    letter: str  #: The letter its labels start with (``"P"``, ``"B"``, ``"F"``, ``"H"``, ``"G"``).
    symmetry: str  #: Its group of pair exchanges, a key of :data:`quadgait.gaits.symmetry.SYMMETRIES`.
    mirrors: tuple  #: The pair exchanges that map its gaits to other gaits.
    labels: tuple  #: The family keys of this kind (:data:`ATLAS_FAMILIES`).


#: Pronking (``PF``, and ``P2``): all four legs together.
PRONKING = Family("P", "both", (), ("PF", "P2"))
#: Bounding (``BG``, ``BE``): each pair together, the pairs apart.
BOUNDING = Family("B", "both", (), ("BG", "BE"))
#: The half-bounds ``F*``: the hind pair together, the front pair split.
FRONT_SPLIT = Family("F", "hind", ("F",), ("FG", "FE"))
#: The half-bounds ``H*``: the front pair together, the hind pair split.
HIND_SPLIT = Family("H", "front", ("H",), ("HG", "HE"))
#: The gallops ``G*`` (and the pace ``GP``): neither pair together.
GALLOP = Family("G", "none", ("H", "F", "LR"), ("GG", "GE", "GP"))
#: Every kind of family, from the most symmetric.
FAMILY_KINDS = (PRONKING, BOUNDING, FRONT_SPLIT, HIND_SPLIT, GALLOP)
_FAMILY_OF = {lab: f for f in FAMILY_KINDS for lab in f.labels}


def family_of(label: str) -> Family:
    """The :class:`Family` of a family key or label (one of :data:`ATLAS_FAMILIES`), else ``ValueError``."""
    if label not in _FAMILY_OF:
        raise ValueError(f"unknown gait label {label!r}; allowed: {', '.join(ATLAS_FAMILIES)}")
    return _FAMILY_OF[label]


#: The pair exchanges of each kind of family by its letter (:attr:`Family.mirrors`; ask :func:`family_of`).
MIRRORS = {f.letter: f.mirrors for f in FAMILY_KINDS}
#: What the letters of a fine label's order say (:func:`fine_label`).
ORDER_CODES = {
    "L": "the left leg of the split pair lands first",
    "R": "the right leg of the split pair lands first",
    "T": "transverse gallop: the first legs of the hind and the front pair are on the same side",
    "X": "rotary gallop: they are on opposite sides (the sequence goes round the body)",
    "A": "a pair split by half a stride: neither of its legs leads",
}
#: The fine labels of gallop patterns whose hind and front legs land in pairs across the body. ``GP`` is the
#: pace (the legs of each side together) and ``GT`` the trot (the diagonal legs together). Their pitch is at
#: rest in this model, so the suspension letter gives way to the pairing.
PAIRED_GALLOPS = {"GP": ((0, 1), (2, 3)), "GT": ((0, 3), (2, 1))}


def mirror_key(key: str, pair: str) -> str:
    """The atlas key of the image of family ``key`` under the exchange ``pair`` (:data:`MIRRORS`)."""
    mirrors = family_of(check_label(key)).mirrors
    if pair not in mirrors:
        raise ValueError(f"family {key!r} has no image under {pair!r}; its images: {mirrors or 'none'}")
    return f"{key}~{pair}"


def _first(t_left: float, t_right: float, T: float, tol: float) -> str:
    """Which leg of a split pair leads: the one the other follows within less than half a stride."""
    d = (t_right - t_left) % T
    if abs(d - 0.5 * T) <= tol:
        return "A"
    return "L" if d < 0.5 * T else "R"


def gallop_kind(td, T, tol: float = TD_TOL, in_turn: bool = False) -> str:
    """Hildebrand's kind of a gallop from its touchdown times ``td`` (LH, LF, RH, RF) and period ``T``.

    ``"transverse"`` when the first legs of the hind and of the front pair
    are on the same side, ``"rotary"`` when they are on opposite sides (the
    codes ``T`` and ``X`` of :func:`fine_label`, which uses this test). The
    first leg of a pair is the one that the other follows within less than
    half a stride (the leading leg, the second to land, is the other:
    chapter 8). ``"neither"`` when a pair has no first leg (its legs land
    together, within ``tol``, or half a stride apart), and for the pace and
    the trot (:data:`PAIRED_GALLOPS`: legs of two pairs land together).

    With ``in_turn``, also ``"neither"`` when the pairs do not land in
    turn: a touchdown of one pair falls strictly between the first and the
    second touchdown of the other (the footfall sequence does not read hind,
    hind, front, front round the stride; ``LH LF RH RF``, say), as course
    assignment 8 asks.

    Examples
    --------
    >>> gallop_kind([0.1, 0.5, 0.2, 0.6], 1.0)  # LH RH LF RF
    'transverse'
    >>> gallop_kind([0.1, 0.6, 0.2, 0.5], 1.0)  # LH RH RF LF
    'rotary'
    >>> gallop_kind([0.1, 0.3, 0.5, 0.7], 1.0), gallop_kind([0.1, 0.3, 0.5, 0.7], 1.0, in_turn=True)  # LH LF RH RF
    ('transverse', 'neither')
    """
    T = float(T)
    td = np.asarray(td, dtype=float)
    if td.shape != (4,) or not np.isfinite(td).all() or not T > 0:
        raise ValueError(f"gallop_kind needs 4 finite touchdown times (LH, LF, RH, RF) and T > 0, got {td!r}, {T!r}")
    td = np.mod(td, T)
    for paired in PAIRED_GALLOPS.values():
        if all(_circular_gap(td[i], td[j], T) <= tol for i, j in paired):
            return "neither"
    pairs = ((0, 2), (1, 3))  # the hind pair (LH, RH), the front pair (LF, RF)
    first = []
    for a, b in pairs:
        lead = _first(td[a], td[b], T, tol)
        if lead == "A" or _circular_gap(td[a], td[b], T) <= tol:
            return "neither"
        first.append(lead)
    if in_turn:
        for (a, b), lead, other in zip(pairs, first, pairs[::-1], strict=True):
            start, span = (td[a], (td[b] - td[a]) % T) if lead == "L" else (td[b], (td[a] - td[b]) % T)
            if any(tol < (td[k] - start) % T < span - tol for k in other):
                return "neither"
    return "transverse" if first[0] == first[1] else "rotary"


def fine_label(z, tol: float = TD_TOL) -> str:
    """The gait label with its footfall order: ``"<label>.<order>"`` (:data:`ORDER_CODES`).

    The nine labels of :func:`classify` are the coarse level; the order tells
    apart gaits that share a label but not their sequence of footfalls
    (mirror images under the pair exchanges, :data:`MIRRORS`):

    - ``PF``, ``BG``, ``BE``: no split pair, no order (the label alone);
    - ``F*``, ``H*``: which leg of the split pair (front, hind) lands first,
      ``L`` or ``R``, e.g. ``"FG.L"``;
    - ``G*``: ``T`` (transverse) or ``X`` (rotary), then the side of the hind
      pair's first leg, e.g. ``"GG.TL"``; when the legs of each side land
      together the label is ``"GP.<side>"`` (pace), when the diagonal legs do
      ``"GT.<side>"`` (trot): :data:`PAIRED_GALLOPS`;
    - ``"<label>.A"``: a pair is split by half a stride, so that it has no first leg
      (for ``F*``/``H*``: ``A`` in place of the side).

    "First" is cyclic: the leg that the other one of its pair follows
    within less than half a stride. Touchdowns count as simultaneous within
    ``tol`` (:func:`classify`). The label is of any ``Z`` (no residual check).

    Examples
    --------
    >>> import numpy as np
    >>> z = np.zeros(22); z[21] = 1.0; z[13:21] = [0.1, 0.2, 0.3, 0.4, 0.2, 0.3, 0.35, 0.45]  # LH RH LF RF
    >>> fine_label(z)
    'GE.TL'
    """
    z = check_z(z)
    label = classify(z, tol, check=False)
    T = z[PERIOD]
    td = np.mod(z[TOUCHDOWN], T)  # LH, LF, RH, RF
    hind, front = _first(td[0], td[2], T, tol), _first(td[1], td[3], T, tol)
    family = family_of(label)
    if family in (PRONKING, BOUNDING):
        return label
    if family is FRONT_SPLIT:
        return f"{label}.{front}"
    if family is HIND_SPLIT:
        return f"{label}.{hind}"
    for name, pairs in PAIRED_GALLOPS.items():
        if all(_circular_gap(td[a], td[b], T) <= tol for a, b in pairs):
            return f"{name}.{hind}"
    if "A" in (hind, front):
        return f"{label}.A"
    return f"{label}.{'T' if gallop_kind(td, T, tol) == 'transverse' else 'X'}{hind}"


def footfall_sequence(z, tol: float = TD_TOL) -> str:
    """The order of the four touchdowns in one stride, from the hind pair's first leg: e.g. ``"LH RH LF RF"``
    (simultaneous ones joined by ``+``, as ``"LH+LF RH+RF"`` for a pace)."""
    z = check_z(z)
    T = z[PERIOD]
    td = np.mod(z[TOUCHDOWN], T)
    names = ("LH", "LF", "RH", "RF")
    start = td[0] if _first(td[0], td[2], T, tol) in "LA" else td[2]
    after = np.mod(td - start + tol, T) - tol  # the start leg (and any leg within tol of it) first
    groups: list = []
    for i in np.argsort(after, kind="stable"):
        if groups and abs(after[i] - after[groups[-1][-1]]) <= tol:
            groups[-1].append(i)
        else:
            groups.append([i])
    return " ".join("+".join(names[i] for i in g) for g in groups)


def check_label(label: str) -> str:
    """Return ``label`` if it names one of :data:`ATLAS_FAMILIES`, else raise ``ValueError``."""
    if label not in ATLAS_FAMILIES:
        raise ValueError(f"unknown gait label {label!r}; allowed: {', '.join(ATLAS_FAMILIES)}")
    return label


def footfall(z) -> dict:
    """Footfall pattern of a gait ``Z``: duty factors and phase lags, in Hildebrand's terms.

    Returns
    -------
    dict with
        ``"duty"`` : ndarray (4,)
            Fraction of the stride each leg (LH, LF, RH, RF) is on the ground.
        ``"phase"`` : ndarray (4,)
            Touchdown of each leg after the left hind's, as a fraction of the
            stride in ``[0, 1)`` (so ``phase[0] = 0``).
        ``"fore_lead"`` : float
            Mean front touchdown after mean hind touchdown, fraction of the
            stride in ``[-0.5, 0.5)``: positive when the hind legs land first.
        ``"hind_split"``, ``"fore_split"`` : float
            Touchdown lag within the hind and the front pair, in ``[0, 0.5]``.
    """
    z = check_z(z)
    T = z[PERIOD]
    td = np.mod(z[TOUCHDOWN], T)
    lo = np.mod(z[LIFTOFF], T)
    duty = np.mod(lo - td, T) / T
    phase = np.mod(td - td[0], T) / T

    def gap(a, b):
        d = np.mod(b - a, T) / T
        return min(d, 1 - d)

    def circ_mean(a, b):
        # the mean of two times on the circle, taken along the shorter arc from a to b
        d = np.mod(b - a + 0.5 * T, T) - 0.5 * T
        return a + 0.5 * d

    hind, front = circ_mean(td[0], td[2]), circ_mean(td[1], td[3])
    lead = (np.mod(front - hind + 0.5 * T, T) - 0.5 * T) / T
    return {
        "duty": duty,
        "phase": phase,
        "fore_lead": float(lead),
        "hind_split": float(gap(td[0], td[2])),
        "fore_split": float(gap(td[1], td[3])),
    }


def describe(z, params=None) -> str:
    """One line about a gait: label, apex speed, period, apex pitch rate and the four duty factors.

    >>> import quadgait
    >>> describe(quadgait.hopping_in_place())
    'PF at apex speed 0.000: period 1.839, apex pitch rate +0.0000, duty factors [0.312 0.312 0.312 0.312]'
    """
    z = check_z(z)
    duty = np.round(footfall(z)["duty"], 3)
    return (
        f"{classify(z, params=params)} at apex speed {z[DX]:.3f}: period {z[PERIOD]:.3f}, "
        f"apex pitch rate {z[DPHI]:+.4f}, duty factors {duty}"
    )


__all__ = [
    "ATLAS_FAMILIES",
    "BOUNDING",
    "FAMILIES",
    "FAMILY_KINDS",
    "FRONT_SPLIT",
    "GALLOP",
    "HIND_SPLIT",
    "PRONKING",
    "Family",
    "family_of",
    "NEW_FAMILIES",
    "NOT_A_GAIT",
    "SPEED_BOUND",
    "TD_TOL",
    "check_gait",
    "check_residual",
    "check_label",
    "classify",
    "describe",
    "fine_label",
    "gallop_kind",
    "footfall",
    "footfall_sequence",
    "mirror_key",
    "MIRRORS",
    "ORDER_CODES",
    "PAIRED_GALLOPS",
]
