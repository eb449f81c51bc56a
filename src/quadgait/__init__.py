"""quadgait: the gaits of a planar spring-loaded quadruped with passively swinging legs.

Public API (conventions in MODEL.md):

- :class:`~quadgait.Params` - model parameters; :func:`~quadgait.is_balanced`,
  :func:`~quadgait.balanced_kr` - fore-aft balance;
- :func:`~quadgait.residual`, :func:`~quadgait.jacobian`, :func:`~quadgait.residual_and_jacobian` -
  the periodic-orbit problem at ``Z``;
- :func:`~quadgait.simulate` - one stride as a :class:`~quadgait.Trajectory`;
- :func:`~quadgait.energy`, :func:`~quadgait.classify`, :func:`~quadgait.footfall` - energy of a
  state, gait label and footfall of a ``Z``;
- :func:`~quadgait.hopping_in_place`, :func:`~quadgait.find_pronking` - first solutions;
- :func:`~quadgait.continuation`, :class:`~quadgait.ContinuationOptions`, :class:`~quadgait.Branch` -
  the continuation engine; :class:`~quadgait.ContinuationError` - what every numerical failure raises;
- :func:`~quadgait.build_atlas`, :func:`~quadgait.save_atlas`, :func:`~quadgait.load_atlas`,
  :func:`~quadgait.cached_atlas`, :class:`~quadgait.Atlas` - all gait families and their junctions;
- :func:`~quadgait.clearance`, :func:`~quadgait.early_crossings` - where the swinging feet go;
- :func:`~quadgait.replay` - the event-driven simulation; :func:`~quadgait.floquet` - the
  multipliers of a gait;
- :mod:`quadgait.bodies`, :mod:`quadgait.morphology` - other bodies.

How the package is built
------------------------
Layers, lowest first. A module imports only from the layers above it in
this list (``tests/test_layers.py`` reads every import and checks it):

0. ``_version``, ``errors``, ``_checks``, ``_files``, ``_progress``, ``_dop853``, ``layout``
1. ``params``
2. ``derive``, ``_generated``, ``kinematics``
3. ``codegen``, ``dynamics``
4. ``scipy_backend``
5. ``stride``
6. ``trajectory``
7. ``gaits``, ``eventdriven``, ``ground``
8. ``seeds``
9. ``solve``
10. ``engine``, ``symmetry``
11. ``problems``
12. ``branching``, ``bodies``
13. ``stability``
14. ``atlas``
15. ``builder``
16. ``atlasfile``
17. ``morphology``
18. ``drawing``
19. ``plotting``
20. ``assignments``, ``cli``
21. ``__main__``

Modules on one line do not import each other. The package's top (this
file) re-exports the public names.
"""

from . import bodies, morphology
from ._version import __version__
from .atlas import Atlas
from .atlasfile import cached_atlas, load_atlas, save_atlas
from .builder import build_atlas
from .dynamics import energy
from .engine import Branch, ContinuationOptions, continuation
from .errors import ContinuationError
from .eventdriven import replay
from .gaits import FAMILIES, classify, footfall
from .ground import clearance, early_crossings
from .layout import STATE_NAMES, Z_NAMES
from .params import LEGS, Params, balanced_kr, is_balanced
from .seeds import find_pronking, hopping_in_place, hopping_period
from .stability import floquet
from .stride import jacobian, residual, residual_and_jacobian
from .trajectory import Trajectory, simulate

__all__ = [
    "FAMILIES",
    "LEGS",
    "STATE_NAMES",
    "Z_NAMES",
    "Atlas",
    "Branch",
    "ContinuationError",
    "ContinuationOptions",
    "Params",
    "Trajectory",
    "__version__",
    "balanced_kr",
    "bodies",
    "build_atlas",
    "cached_atlas",
    "classify",
    "clearance",
    "continuation",
    "early_crossings",
    "energy",
    "find_pronking",
    "floquet",
    "footfall",
    "hopping_in_place",
    "hopping_period",
    "is_balanced",
    "jacobian",
    "load_atlas",
    "morphology",
    "replay",
    "residual",
    "residual_and_jacobian",
    "save_atlas",
    "simulate",
]
