"""Gait labels from footfall patterns (MODEL.md's table)."""

from __future__ import annotations

from .stride import check_z

#: The nine gait families of the model.
FAMILIES = ("PF", "BG", "BE", "FG", "FE", "HG", "HE", "GG", "GE")
#: Default tolerance (time units) under which two touchdown times count as equal.
TD_TOL = 1e-6


def _circular_gap(a: float, b: float, T: float) -> float:
    """Distance between two times on a circle of circumference ``T``."""
    d = abs((a - b) % T)
    return min(d, T - d)


def classify(z, tol: float = TD_TOL) -> str:
    """Gait label of a solution ``Z`` from its touchdown times.

    Two touchdowns are simultaneous when their times, taken modulo ``T``,
    differ by at most ``tol`` (default :data:`TD_TOL` = 1e-6 time units,
    well above the ~1e-10 spread that a converged symmetric solution shows,
    and well below the splitting of a gait one continuation step away from
    its branch point). Then, by MODEL.md's table:

    - all four together: ``"PF"`` (pronking, no suffix);
    - hind pair together, front pair together, hind and front apart: ``"B"``;
    - hind pair together, front pair split: ``"F"``;
    - front pair together, hind pair split: ``"H"``;
    - neither pair together: ``"G"``;

    followed by ``"G"`` (gathered suspension) if the apex pitch rate
    ``dphi = Z[4] > 0`` and ``"E"`` (extended) otherwise.

    Examples
    --------
    >>> import quadgait
    >>> quadgait.classify(quadgait.hopping_in_place())
    'PF'
    """
    z = check_z(z)
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol!r}")
    T = z[21]
    td = z[[13, 15, 17, 19]]  # LH, LF, RH, RF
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
    return base + ("G" if z[4] > 0 else "E")


def check_label(label: str) -> str:
    """Return ``label`` if it names one of :data:`FAMILIES`, else raise ``ValueError``."""
    if label not in FAMILIES:
        raise ValueError(f"unknown gait label {label!r}; allowed: {', '.join(FAMILIES)}")
    return label


__all__ = ["FAMILIES", "TD_TOL", "check_label", "classify"]
