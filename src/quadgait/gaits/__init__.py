"""Gaits: the families and their labels, symmetry, first solutions, the gait problems, branch switching.

Owns what a gait and a family are (:mod:`.families`: labels, footfalls,
the families of the atlas), the pair-exchange symmetries (:mod:`.symmetry`),
hopping in place and a first pronking gait (:mod:`.seeds`), the gait,
parameter and junction problems for the engine (:mod:`.problems`), branch
switching (:mod:`.branching`), the first branches of an atlas
(:mod:`.primaries`), the multiple point A (:mod:`.multiple`), gaits
carried to other bodies (:mod:`.bodies`) and period-two gaits, their problem
and the switch onto them at a period doubling (:mod:`.period_two`).

May import: :mod:`quadgait.stride`, :mod:`quadgait.engine`,
:mod:`quadgait.model` and the package's helpers.

The names of :mod:`.families` are re-exported here (``quadgait.gaits.classify``).
"""

from .families import *  # noqa: F403 (the names of the module whose path this package took)
from .families import __all__ as _names

__all__ = list(_names)
