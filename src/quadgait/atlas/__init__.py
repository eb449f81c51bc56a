"""The atlas: every gait family of a body and their junctions, how it is built, its file and its cache.

Owns what an atlas is (:mod:`.core`: :class:`~quadgait.Atlas`, junctions,
the paper's letters), how it is built (:mod:`.builder`:
:func:`~quadgait.build_atlas`) and its file format, validated loading and
cache (:mod:`.storage`).

May import: :mod:`quadgait.analysis`, :mod:`quadgait.gaits` and everything
below them.

The names of :mod:`.core` are re-exported here (``quadgait.atlas.Atlas``).
"""

from .core import *  # noqa: F403 (the names of the module whose path this package took)
from .core import __all__ as _names

__all__ = list(_names)
