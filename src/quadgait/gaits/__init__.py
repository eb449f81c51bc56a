"""Gaits: the families and their labels, symmetry, first solutions, the gait problems, branch switching.

Owns what a gait and a family are (:mod:`.families`: labels, footfalls,
the families of the atlas), the pair-exchange symmetries (:mod:`.symmetry`),
hopping in place and a first pronking gait (:mod:`.seeds`), the gait,
parameter and junction problems for the engine (:mod:`.problems`), branch
switching (:mod:`.branching`), the first branches of an atlas
(:mod:`.primaries`), the multiple point A (:mod:`.multiple`) and gaits
carried to other bodies (:mod:`.bodies`).

May import: :mod:`quadgait.stride`, :mod:`quadgait.engine`,
:mod:`quadgait.model` and the package's helpers.

The names of :mod:`.families` are re-exported here (``quadgait.gaits.classify``).
"""

from .families import (
    ATLAS_FAMILIES,
    BOUNDING,
    FAMILIES,
    FAMILY_KINDS,
    FRONT_SPLIT,
    GALLOP,
    HIND_SPLIT,
    MIRRORS,
    NEW_FAMILIES,
    NOT_A_GAIT,
    ORDER_CODES,
    PAIRED_GALLOPS,
    PRONKING,
    SPEED_BOUND,
    TD_TOL,
    Family,
    check_gait,
    check_label,
    check_residual,
    classify,
    describe,
    family_of,
    fine_label,
    footfall,
    footfall_sequence,
    gallop_kind,
    mirror_key,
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
