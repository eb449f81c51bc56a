"""The continuation engine: generic, it knows nothing of the quadruped.

Owns the problem protocol, the options, the corrector (:mod:`.corrector`:
Newton with the pseudo-arclength condition, the safeguarded secant
search), pseudo-arclength continuation with its special points and
branches (:mod:`.core`), and the package's exception
:class:`~quadgait.ContinuationError` (:mod:`.errors`).

May import: nothing else of quadgait (a contract of the package, checked by
``tests/test_layers.py``). The gait problems are in :mod:`quadgait.gaits`.

The names of :mod:`.core` are re-exported here (``quadgait.engine.continuation``).
"""

from .core import *  # noqa: F403 (the names of the module whose path this package took)
from .core import __all__ as _names
from .errors import BudgetExceeded, ContinuationError

__all__ = ["BudgetExceeded", "ContinuationError", *_names]
