"""quadgait: the gaits of a planar spring-loaded quadruped with passively swinging legs.

Public API (the model's conventions are on the book's page :ref:`conventions`):

- :class:`~quadgait.Params` - model parameters; :func:`~quadgait.is_balanced`,
  :func:`~quadgait.balanced_kr` - fore-aft balance;
- :func:`~quadgait.residual`, :func:`~quadgait.jacobian`, :func:`~quadgait.residual_and_jacobian` -
  the periodic-orbit problem at ``Z``; :func:`~quadgait.period_two_residual` - two strides (period two);
- :func:`~quadgait.simulate` - one stride as a :class:`~quadgait.Trajectory`;
- :func:`~quadgait.energy`, :func:`~quadgait.classify`, :func:`~quadgait.footfall` - energy of a
  state, gait label and footfall of a ``Z``;
- :func:`~quadgait.hopping_in_place`, :func:`~quadgait.find_pronking` - first solutions;
- :func:`~quadgait.continuation`, :class:`~quadgait.ContinuationOptions`, :class:`~quadgait.Branch` -
  the continuation engine; :class:`~quadgait.ContinuationError` - what every numerical failure raises;
- :func:`~quadgait.build_atlas`, :func:`~quadgait.save_atlas`, :func:`~quadgait.load_atlas`,
  :func:`~quadgait.cached_atlas`, :class:`~quadgait.Atlas` - all gait families and their junctions;
- :func:`~quadgait.bifurcation_curves`, :func:`~quadgait.save_curves`, :func:`~quadgait.load_curves` - the
  atlas's special points followed in a body parameter;
- :func:`~quadgait.clearance`, :func:`~quadgait.early_crossings` - where the swinging feet go;
- :func:`~quadgait.replay` - the event-driven simulation; :func:`~quadgait.floquet` - the
  multipliers of a gait;
- :mod:`quadgait.gaits.bodies`, :mod:`quadgait.maps` - other bodies;
  :func:`~quadgait.maps.morphology.body_map` and :func:`~quadgait.open_map` - gaits over a grid of bodies
  (:mod:`quadgait.figures.mapplots` draws them).

How the package is built
------------------------
One subpackage per part of the method, each importing only the ones below
it (the contracts are in ``pyproject.toml``, ``[tool.importlinter]``;
``tests/test_layers.py`` checks them):

- :mod:`quadgait.cli` - the command line (``python -m quadgait``);
- :mod:`quadgait.course` - grading a class's notebooks, each in a sandbox;
- :mod:`quadgait.figures` and :mod:`quadgait.maps` (independent of each
  other) - the book's figures; studies over a grid of bodies;
- :mod:`quadgait.atlas` - every family of a body, how it is built, its file;
- :mod:`quadgait.analysis` - stability, admissibility, clearance, the causes of special points;
- :mod:`quadgait.gaits` - families, symmetry, seeds, the gait problems, branch switching, other bodies;
- :mod:`quadgait.stride` - one stride: the residual and its Jacobian, the sampled stride, the replay;
- :mod:`quadgait.model` and :mod:`quadgait.engine` (independent) - the
  equations of motion; the generic continuation engine, which imports
  nothing else of the package;
- the helpers every part may use: ``_checks`` (argument checks), ``_files``
  (atomic writes, safe loads, the cache folder), ``_progress``,
  ``_interrupt`` (Ctrl-C at a safe moment), ``_kernel_cache`` (the numba
  kernels' decorator) and ``_version``.

Modules of the earlier flat layout (``quadgait.stability``,
``quadgait.morphology``, ...) are still importable under their old names:
each is the module it became (``quadgait.MOVED`` lists them).
"""

import importlib
import importlib.abc
import importlib.util
import sys

from ._version import __version__

#: Where each public name lives. They are imported on first use (PEP 562), so that ``python -m quadgait``
#: can take Ctrl-C from its first moment (``quadgait._interrupt``) and ``import quadgait`` stays quick.
_EXPORTS = {
    "Atlas": "atlas.core",
    "cached_atlas": "atlas.storage",
    "load_atlas": "atlas.storage",
    "save_atlas": "atlas.storage",
    "open_map": "maps.store",
    "build_atlas": "atlas.builder",
    "bifurcation_curves": "atlas.curves",
    "load_curves": "atlas.curves",
    "save_curves": "atlas.curves",
    "energy": "model.dynamics",
    "Branch": "engine.core",
    "ContinuationOptions": "engine.core",
    "continuation": "engine.core",
    "ContinuationError": "engine.errors",
    "BudgetExceeded": "engine.errors",
    "AtlasBudget": "atlas.builder",
    "replay": "stride.eventdriven",
    "FAMILIES": "gaits.families",
    "ATLAS_FAMILIES": "gaits.families",
    "classify": "gaits.families",
    "footfall": "gaits.families",
    "clearance": "analysis.ground",
    "early_crossings": "analysis.ground",
    "STATE_NAMES": "model.layout",
    "Z_NAMES": "model.layout",
    "LEGS": "model.params",
    "Params": "model.params",
    "balanced_kr": "model.params",
    "is_balanced": "model.params",
    "find_pronking": "gaits.seeds",
    "hopping_in_place": "gaits.seeds",
    "hopping_period": "gaits.seeds",
    "floquet": "analysis.stability",
    "jacobian": "stride.orbit",
    "residual": "stride.orbit",
    "residual_and_jacobian": "stride.orbit",
    "period_two_residual": "stride.period_two",
    "Trajectory": "stride.trajectory",
    "simulate": "stride.trajectory",
}

#: The modules of the flat layout (``quadgait.<old>``) and the modules they became (``quadgait.<new>``).
#: ``import quadgait.stability`` gives the module ``quadgait.analysis.stability`` itself (not a copy), so
#: everything done to it (a patch in a test) is done to the one module. ``quadgait.stride``,
#: ``quadgait.engine``, ``quadgait.gaits`` and ``quadgait.atlas`` are subpackages now that re-export the old
#: module's names.
MOVED = {
    "params": "model.params",
    "layout": "model.layout",
    "derive": "model.derive",
    "codegen": "model.codegen",
    "_generated": "model._generated",
    "dynamics": "model.dynamics",
    "kinematics": "model.kinematics",
    "_flight": "stride._flight",
    "_steps": "stride._steps",
    "_dop853": "stride._dop853",
    "trajectory": "stride.trajectory",
    "scipy_backend": "stride.scipy_backend",
    "eventdriven": "stride.eventdriven",
    "solve": "engine.corrector",
    "errors": "engine.errors",
    "symmetry": "gaits.symmetry",
    "seeds": "gaits.seeds",
    "problems": "gaits.problems",
    "branching": "gaits.branching",
    "multiple": "gaits.multiple",
    "bodies": "gaits.bodies",
    "primaries": "gaits.primaries",
    "stability": "analysis.stability",
    "admissible": "analysis.admissible",
    "ground": "analysis.ground",
    "special": "analysis.special",
    "builder": "atlas.builder",
    "atlasfile": "atlas.storage",
    "morphology": "maps.morphology",
    "mapfile": "maps.store",
    "drawing": "figures.drawing",
    "plotting": "figures.plotting",
    "mapplots": "figures.mapplots",
    "explorer": "figures.explorer",
    "assignments": "course.gradebook",
}


class _Moved(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``quadgait.<old>`` of :data:`MOVED` and loads it as the module it became."""

    def find_spec(self, fullname, path=None, target=None):
        head, _, old = fullname.partition(".")
        if head != __name__ or old not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        module = importlib.import_module(f"{__name__}.{MOVED[spec.name.partition('.')[2]]}")
        spec.loader_state = module.__spec__  # the import system sets the old name's spec on the module
        return module

    def exec_module(self, module):
        module.__spec__ = module.__spec__.loader_state  # it keeps its own


if not any(isinstance(f, _Moved) for f in sys.meta_path):
    sys.meta_path.append(_Moved())


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    else:
        try:  # a subpackage or module (quadgait.gaits, quadgait.plotting, ...)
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
