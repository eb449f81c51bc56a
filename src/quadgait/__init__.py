"""quadgait: the gaits of a planar spring-loaded quadruped with passively swinging legs.

Public API (conventions in MODEL.md):

- :class:`Params` - model parameters;
- :func:`residual`, :func:`jacobian` - the periodic-orbit problem at ``Z``;
- :func:`simulate` - one stride as a :class:`Trajectory`;
- :func:`energy`, :func:`classify` - energy of a state, gait label of a ``Z``;
- :func:`hopping_in_place`, :func:`find_pronking` - first solutions.
"""

from .dynamics import STATE_NAMES, energy
from .gaits import FAMILIES, classify
from .params import LEGS, Params
from .seeds import find_pronking, hopping_in_place, hopping_period
from .stride import Z_NAMES, Trajectory, jacobian, residual, residual_and_jacobian, simulate

__version__ = "0.1.0"

__all__ = [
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
    "residual",
    "residual_and_jacobian",
    "simulate",
]
