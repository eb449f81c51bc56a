"""One stride: the periodic-orbit residual and its exact Jacobian, the stride sampled, the event-driven replay.

Owns the integration of one stride from the apex: the compiled steps of a
contact configuration (``_steps``, ``_flight``, the DOP853 tableau
``_dop853``), the residual and its Jacobian (:mod:`.orbit`), one stride
sampled for looking at it (:mod:`.trajectory`), the readable SciPy
reference (:mod:`.scipy_backend`), two strides joined into a period-two
problem (:mod:`.period_two`) and the simulation whose events are found
by the motion (:mod:`.eventdriven`). The residual, the sampled stride and
the SciPy reference cut the stride at its events by one plan
(:func:`.orbit.intervals`).

May import: :mod:`quadgait.model`, :mod:`quadgait.engine` (for
:class:`~quadgait.ContinuationError`) and the package's helpers.

The names of :mod:`.orbit` are re-exported here (``quadgait.stride.residual``).
"""

from .orbit import *  # noqa: F403 (the names of the module whose path this package took)
from .orbit import __all__ as _names

__all__ = list(_names)
