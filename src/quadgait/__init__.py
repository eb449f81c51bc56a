"""quadgait: the gaits of a planar spring-loaded quadruped with passively swinging legs.

Public API (the model's conventions are on the book's page :ref:`conventions`):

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
- :mod:`quadgait.gaits.bodies`, :mod:`quadgait.maps.morphology` - other bodies;
  :func:`~quadgait.maps.morphology.body_map` and :func:`~quadgait.open_map` - gaits over a grid of bodies
  (:mod:`quadgait.figures.mapplots` draws them).

How the package is built
------------------------
Layers, lowest first. A module imports only from the layers above it in
this list (``tests/test_layers.py`` reads every import and checks it):

0. ``_version``, ``errors``, ``_checks``, ``_files``, ``_progress``, ``_dop853``, ``_interrupt``, ``layout``,
   ``_kernel_cache``
1. ``params``
2. ``derive``, ``_generated``, ``kinematics``
3. ``codegen``, ``dynamics``
4. ``scipy_backend``, ``_flight``, ``_steps``
5. ``stride``
6. ``trajectory``
7. ``gaits``, ``eventdriven``, ``ground``
8. ``seeds``
9. ``solve``
10. ``engine``, ``symmetry``
11. ``problems``
12. ``branching``, ``bodies``
13. ``stability``, ``multiple``, ``admissible``
14. ``atlas``, ``special``, ``primaries``
15. ``builder``
16. ``atlasfile``, ``mapfile``
17. ``morphology``
18. ``drawing``
19. ``plotting``
20. ``course`` (a subpackage: grading), ``explorer``, ``mapplots``
21. ``assignments``, ``cli``
22. ``__main__``

Modules on one line do not import each other. A subpackage counts as one
module: its modules import each other (``from .x``) and the package's
modules (``from ..x``) of the layers above it. The package's top (this
file) re-exports the public names.
"""

import importlib

from ._version import __version__

#: Where each public name lives. They are imported on first use (PEP 562), so that ``python -m quadgait``
#: can take Ctrl-C from its first moment (``quadgait._interrupt``) and ``import quadgait`` stays quick.
_EXPORTS = {
    "Atlas": "atlas",
    "cached_atlas": "atlasfile",
    "load_atlas": "atlasfile",
    "save_atlas": "atlasfile",
    "open_map": "mapfile",
    "build_atlas": "builder",
    "energy": "dynamics",
    "Branch": "engine",
    "ContinuationOptions": "engine",
    "continuation": "engine",
    "ContinuationError": "errors",
    "replay": "eventdriven",
    "FAMILIES": "gaits",
    "ATLAS_FAMILIES": "gaits",
    "classify": "gaits",
    "footfall": "gaits",
    "clearance": "ground",
    "early_crossings": "ground",
    "STATE_NAMES": "layout",
    "Z_NAMES": "layout",
    "LEGS": "params",
    "Params": "params",
    "balanced_kr": "params",
    "is_balanced": "params",
    "find_pronking": "seeds",
    "hopping_in_place": "seeds",
    "hopping_period": "seeds",
    "floquet": "stability",
    "jacobian": "stride",
    "residual": "stride",
    "residual_and_jacobian": "stride",
    "Trajectory": "trajectory",
    "simulate": "trajectory",
}


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    else:
        try:  # a module of the package (quadgait.gaits.bodies, quadgait.figures.plotting, ...)
            value = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


#: The public names: every lazily imported one, the version, and the two modules of studies over bodies.
__all__ = ["__version__", "bodies", "morphology", *_EXPORTS]
