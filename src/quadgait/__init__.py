"""quadgait: the gaits of a planar spring-loaded quadruped with passively swinging legs.

Public API (conventions in MODEL.md):

- :class:`Params` - model parameters;
- :func:`residual`, :func:`jacobian` - the periodic-orbit problem at ``Z``;
- :func:`simulate` - one stride as a :class:`Trajectory`;
- :func:`energy`, :func:`classify` - energy of a state, gait label of a ``Z``;
- :func:`hopping_in_place`, :func:`find_pronking` - first solutions;
- :func:`continuation`, :class:`ContinuationOptions`, :class:`Branch` - the continuation engine;
- :func:`build_atlas`, :func:`load_atlas`, :func:`cached_atlas` - all gait families and their junctions;
- :func:`footfall`, :func:`clearance`, :func:`early_crossings` - footfall patterns and where the swinging feet go;
- :func:`replay` - the event-driven simulation; :func:`floquet` - the multipliers of a gait;
- :mod:`quadgait.morphology` - other bodies: continuation in a body parameter, junction paths, the sweep.
"""

from . import morphology
from ._version import __version__
from .atlas import Atlas, build_atlas, cached_atlas, load_atlas, save_atlas
from .clearance import clearance, early_crossings
from .continuation import Branch, ContinuationOptions, continuation
from .dynamics import STATE_NAMES, energy
from .gaits import FAMILIES, classify, footfall
from .params import LEGS, Params
from .replay import replay
from .seeds import find_pronking, hopping_in_place, hopping_period
from .stability import floquet
from .stride import Z_NAMES, Trajectory, jacobian, residual, residual_and_jacobian, simulate

__all__ = [
    "__version__",
    "Atlas",
    "Branch",
    "ContinuationOptions",
    "build_atlas",
    "clearance",
    "early_crossings",
    "floquet",
    "footfall",
    "cached_atlas",
    "continuation",
    "load_atlas",
    "morphology",
    "save_atlas",
    "FAMILIES",
    "LEGS",
    "STATE_NAMES",
    "Z_NAMES",
    "Params",
    "Trajectory",
    "classify",
    "energy",
    "find_pronking",
    "hopping_in_place",
    "hopping_period",
    "jacobian",
    "replay",
    "residual",
    "residual_and_jacobian",
    "simulate",
]
