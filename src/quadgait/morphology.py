"""Studies over bodies: the morphology sweep, cached junction paths, and which families each body has.

The tools underneath are elsewhere: a gait carried to another body and a
junction followed in two parameters are in :mod:`quadgait.bodies`; the atlas
of any body, balanced or not, comes from :func:`quadgait.cached_atlas`. This
module runs them over many bodies and keeps the results.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext

from ._checks import jobs as check_jobs
from ._files import cache_dir, cached
from ._interrupt import ignore_in_worker
from ._progress import iterate
from .atlas import build_id
from .atlasfile import cached_atlas, load_junction_path, params_tag, save_junction_path
from .bodies import JunctionPath, continue_junction, junction_slope, junction_test
from .layout import DX
from .params import as_params
from .problems import check_parameter, with_value

#: The default morphology sweep, COM position at kr = 1 and stiffness ratio at lb = 0.5.
SWEEP_LB = (0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65)
SWEEP_KR = (0.5, 0.75, 1.0, 1.5, 2.0)


def junction_path(name: str, params=None, *, parameter: str, bounds, cache: bool = True) -> JunctionPath:
    """The path of the atlas junction ``name`` (``"A"`` to ``"G"``) against a body parameter, cached.

    The junction is taken from :func:`quadgait.cached_atlas` of ``params``
    (:meth:`quadgait.Atlas.junction`) and followed with
    :func:`quadgait.bodies.continue_junction` over ``bounds`` of
    ``parameter``. The result is kept in the cache folder next to the
    atlases, validated on load and recomputed when the code that made it
    has changed (:func:`quadgait.atlas.build_id`) or the file is corrupt.
    """
    p = as_params(params)
    check_parameter(parameter)
    lo, hi = (float(b) for b in bounds)
    j = cached_atlas(p).junction(name)
    symmetry, test = junction_test(j.parent, j.child)

    def build():
        return continue_junction(j.z, p, parameter, (lo, hi), symmetry=symmetry, test=test)

    if not cache:
        return build()
    path = cache_dir() / f"junction_{name}_{parameter}{lo:.6g}-{hi:.6g}_{params_tag(p)}.npz"

    def load(f):
        return load_junction_path(f, version=build_id())

    return cached(path, load, build, save_junction_path, "junction path")


def junction_sensitivity(name: str, parameter: str, params=None) -> float:
    """``d(apex speed)/d(parameter)`` of the atlas junction ``name`` at the body ``params``.

    The junction comes from :func:`quadgait.cached_atlas`; the slope is that
    of its path at the body (:func:`quadgait.bodies.junction_slope`), so it
    agrees with the path of :func:`junction_path` without following it.
    """
    p = as_params(params)
    check_parameter(parameter)
    j = cached_atlas(p).junction(name)
    symmetry, test = junction_test(j.parent, j.child)
    return junction_slope(j.z, p, parameter, symmetry=symmetry, test=test)


def sweep_bodies(lbs=SWEEP_LB, krs=SWEEP_KR, base=None) -> list:
    """The bodies of a morphology sweep: ``lb`` varied at the base's ``kr``, then ``kr`` at its ``lb`` (no repeats)."""
    b = as_params(base)
    return list(dict.fromkeys([with_value(b, "lb", v) for v in lbs] + [with_value(b, "kr", v) for v in krs]))


def morphology_sweep(bodies=None, jobs: int = 1, progress: bool = False) -> list:
    """The atlas of every body of a sweep (default :func:`sweep_bodies`), from the cache or built and cached.

    Bodies are built in ``jobs`` processes. Each atlas is kept by
    :func:`quadgait.cached_atlas`, so a second call only loads files.
    Returns the atlases in the order of ``bodies``.
    """
    bodies = sweep_bodies() if bodies is None else [as_params(b) for b in bodies]
    jobs = check_jobs(jobs)
    pool = ProcessPoolExecutor(max_workers=jobs, initializer=ignore_in_worker) if jobs > 1 else nullcontext()
    with pool as ex:
        it = ex.map(cached_atlas, bodies) if ex is not None else map(cached_atlas, bodies)
        return list(iterate(it, progress, total=len(bodies), desc="bodies", unit="atlas"))


def family_ranges(atlas, min_points: int = 2) -> dict:
    """``label -> (dx min, dx max, stable points, points)`` per family of ``atlas`` with at least ``min_points``."""
    out = {}
    for lab, pts in atlas.families.items():
        if len(pts) >= min_points:
            st = int(atlas.stable(lab).sum()) if atlas.multipliers else 0
            out[lab] = (float(pts[:, DX].min()), float(pts[:, DX].max()), st, len(pts))
    return out


__all__ = [
    "SWEEP_KR",
    "SWEEP_LB",
    "family_ranges",
    "junction_path",
    "junction_sensitivity",
    "morphology_sweep",
    "sweep_bodies",
]
