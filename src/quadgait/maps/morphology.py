"""Studies over bodies: the morphology sweep, body maps over a grid, junction paths, which families each body has.

The tools underneath are elsewhere: a gait carried to another body and a
junction followed in two parameters are in :mod:`quadgait.gaits.bodies`; the atlas
of any body, balanced or not, comes from :func:`quadgait.cached_atlas`; a
body map's store is :mod:`quadgait.maps.store`. This module runs them over
many bodies and keeps the results.
"""

from __future__ import annotations

import functools
import tempfile
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import nullcontext
from dataclasses import replace

import numpy as np

from .. import _interrupt
from .._checks import jobs as check_jobs
from .._checks import positive_float, positive_int
from .._files import cache_dir, cached
from .._interrupt import ignore_in_worker
from .._progress import counter, iterate
from ..atlas.builder import MAX_SPEED, build_atlas
from ..atlas.core import build_id
from ..atlas.storage import cached_atlas, load_junction_path, params_tag, save_junction_path
from ..engine.errors import ContinuationError
from ..gaits.bodies import JunctionPath, continue_junction, junction_slope, junction_test
from ..gaits.primaries import reference_params
from ..gaits.problems import check_parameter, with_value
from ..model.layout import DX
from ..model.params import as_params, is_balanced
from .store import (
    AXES,
    MAX_BODIES,
    check_grid_size,
    create_map,
    failed,
    finished,
    grid_axis,
    open_map,
    summarize,
    write_body,
)

#: The default morphology sweep, COM position at kr = 1 and stiffness ratio at lb = 0.5.
SWEEP_LB = (0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65)
SWEEP_KR = (0.5, 0.75, 1.0, 1.5, 2.0)


def junction_path(name: str, params=None, *, parameter: str, bounds, cache: bool = True) -> JunctionPath:
    """The path of the atlas junction ``name`` (``"A"`` to ``"G"``) against a body parameter, cached.

    The junction is taken from :func:`quadgait.cached_atlas` of ``params``
    (:meth:`quadgait.Atlas.junction`) and followed with
    :func:`quadgait.gaits.bodies.continue_junction` over ``bounds`` of
    ``parameter``. The result is kept in the cache folder next to the
    atlases, validated on load and recomputed when the algorithm that made
    it has changed (:func:`quadgait.atlas.core.build_id`) or the file is corrupt.
    """
    p = as_params(params)
    check_parameter(parameter)
    lo, hi = (float(b) for b in bounds)
    j = cached_atlas(p, admissibility=False).junction(name)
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
    of its path at the body (:func:`quadgait.gaits.bodies.junction_slope`), so it
    agrees with the path of :func:`junction_path` without following it.
    """
    p = as_params(params)
    check_parameter(parameter)
    j = cached_atlas(p, admissibility=False).junction(name)
    symmetry, test = junction_test(j.parent, j.child)
    return junction_slope(j.z, p, parameter, symmetry=symmetry, test=test)


def sweep_bodies(lbs=SWEEP_LB, krs=SWEEP_KR, base=None) -> list:
    """The bodies of a morphology sweep: ``lb`` varied at the base's ``kr``, then ``kr`` at its ``lb`` (no repeats)."""
    b = as_params(base)
    return list(dict.fromkeys([with_value(b, "lb", v) for v in lbs] + [with_value(b, "kr", v) for v in krs]))


def morphology_sweep(bodies=None, jobs: int = 1, progress: bool = False, admissibility: bool = False) -> list:
    """The atlas of every body of a sweep (default :func:`sweep_bodies`), from the cache or built and cached.

    Bodies are built in ``jobs`` processes. Each atlas is kept by
    :func:`quadgait.cached_atlas`, so a second call only loads files.
    Without ``admissibility`` (the default) the atlases have none: measuring
    it replays every point, which for some bodies of the default sweep takes
    longer than the rest of their atlas
    (:func:`quadgait.atlas.with_admissibility` measures it for one).
    Returns the atlases in the order of ``bodies``.
    """
    bodies = sweep_bodies() if bodies is None else [as_params(b) for b in bodies]
    jobs = check_jobs(jobs)
    pool = ProcessPoolExecutor(max_workers=jobs, initializer=ignore_in_worker) if jobs > 1 else nullcontext()
    with pool as ex:
        one = functools.partial(cached_atlas, admissibility=bool(admissibility))
        it = ex.map(one, bodies) if ex is not None else map(one, bodies)
        return list(iterate(it, progress, total=len(bodies), desc="bodies", unit="atlas"))


def map_body(params, max_speed: float | None = None) -> dict:
    """One body of a body map: its atlas as the builder makes it, summarized (:func:`quadgait.maps.store.summarize`).

    A body that is not balanced starts from the balanced body with the same
    ``lb`` and ``J`` (:func:`quadgait.cached_atlas`, so the bodies of one
    grid row share it and it is built once per machine); ``max_speed`` is the
    builder's (default 10). The stability changes between points are not
    located (the map keeps the points' stability). The result depends only
    on the arguments. A body whose atlas cannot be built is reported
    failed, with the reason in one line. Runs in a worker: it needs only
    the package.
    """
    p = as_params(params)
    try:
        reference = None if is_balanced(p) else cached_atlas(reference_params(p), admissibility=False)
        return summarize(
            build_atlas(p, max_speed=max_speed, reference=reference, locate_changes=False, admissibility=False)
        )
    except (ContinuationError, ValueError, RuntimeError) as exc:  # ContinuationError is a RuntimeError
        return failed(f"{type(exc).__name__}: {exc}")


def _stop_workers(executor) -> None:
    """End the processes of our own pool at once (the bodies in flight are lost; the others are written)."""
    for proc in list((getattr(executor, "_processes", None) or {}).values()):
        proc.terminate()


def _grid(specs: dict, base, max_bodies: int):
    """``(axes, bodies)`` of the grid ``{name: spec}``: its values per axis and its bodies by grid index; a grid of
    more than ``max_bodies`` bodies is refused before any value is made, a body outside its ranges once made."""
    max_bodies = positive_int("max_bodies", max_bodies)
    check_grid_size(specs, max_bodies)
    axes = {name: grid_axis(name, spec, max_bodies) for name, spec in specs.items()}
    bodies = {}
    for idx in np.ndindex(*(len(axes[a]) for a in AXES)):
        values = {a: float(axes[a][i]) for a, i in zip(AXES, idx, strict=True)}
        try:
            bodies[idx] = replace(base, **values)
        except ValueError as exc:
            raise ValueError(f"the grid has a body that is not allowed: {exc}") from None
    return axes, bodies


def body_map(
    lb=0.5,
    kr=1.0,
    J=2.0,
    executor=None,
    store=None,
    *,
    base=None,
    max_speed: float | None = None,
    jobs: int = 1,
    progress: bool = False,
    max_bodies: int = MAX_BODIES,
):
    """Gaits over a grid of bodies: per body, its families, their speeds and stability, and its junctions.

    Parameters
    ----------
    lb, kr, J
        The grid: each a number, ``"START:STOP:N"`` (``N`` evenly spaced
        values, both ends included) or a sequence of increasing numbers
        (:func:`quadgait.maps.store.grid_axis`).
    executor : concurrent.futures.Executor, optional
        Where the bodies are computed: any executor, e.g. a Dask cluster's
        ``client.get_executor()``. Default: ``jobs`` local processes (or
        this process when ``jobs`` is 1).
    store : path, optional
        A Zarr store (a folder, ``map.zarr``). Each body is written there as
        it finishes; a store that exists already is resumed: its finished
        bodies are skipped (it must be a map of the same grid). Default: a
        temporary store, removed after loading.
    base : Params, optional
        The parameters that are not on the grid (``k``, ``omega2``, ...).
    max_speed : float, optional
        The largest apex speed of every atlas (default 10,
        :func:`quadgait.build_atlas`).
    jobs : int
        Processes of the default executor.
    progress : bool
        A progress bar with the time left.
    max_bodies : int
        The most bodies the grid may have (default
        :data:`~quadgait.maps.store.MAX_BODIES`); a larger grid is refused
        before any of its values is made.

    Returns
    -------
    xarray.Dataset
        The map (:mod:`quadgait.maps.store` lists its variables), as
        :func:`quadgait.open_map` reads it.

    Each body's result depends only on its parameters, so the map does not
    depend on the executor, the number of workers or the order in which
    bodies finish. Ctrl-C (or a failed worker) stops the sweep; the bodies
    written so far stay, and running it again computes only the others.
    """
    b = as_params(base)
    axes, bodies = _grid({"lb": lb, "kr": kr, "J": J}, b, max_bodies)
    if executor is None:
        jobs = check_jobs(jobs)
    elif not callable(getattr(executor, "submit", None)):
        raise ValueError(f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}")
    if max_speed is not None and not positive_float("max_speed", max_speed) <= MAX_SPEED:
        raise ValueError(f"max_speed must be at most {MAX_SPEED:g} (apex speed in sqrt(g l0)), got {max_speed!r}")
    with tempfile.TemporaryDirectory(prefix="quadgait-map-") if store is None else nullcontext(store) as where:
        path = f"{where}/map.zarr" if store is None else store
        group = create_map(path, axes, b, 10.0 if max_speed is None else max_speed)
        done = finished(group)
        todo = [idx for idx in bodies if not done[idx]]
        bar = counter(progress, total=len(bodies), initial=len(bodies) - len(todo), desc="bodies", unit="body")
        try:
            _run(todo, bodies, max_speed, group, executor, jobs, bar)
        finally:
            bar.close()
        return open_map(path)


def _run(todo, bodies, max_speed, group, executor, jobs, bar) -> None:
    """Compute the bodies ``todo`` and write each one as it finishes (:func:`body_map`)."""
    if executor is None and jobs == 1:
        for idx in todo:
            write_body(group, idx, map_body(bodies[idx], max_speed))
            bar.update()
        return
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=jobs, initializer=ignore_in_worker)
    pending = {executor.submit(map_body, bodies[idx], max_speed): idx for idx in todo}
    try:
        while pending:
            done, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            _interrupt.check()  # Ctrl-C under the command line's deferred handler
            for fut in done:
                idx = pending.pop(fut)
                write_body(group, idx, fut.result())
                bar.update()
    except BrokenProcessPool:
        raise RuntimeError(
            f"a worker process died; {len(pending)} bodies were not computed (the finished ones are kept: "
            "run again to resume)"
        ) from None
    finally:
        for fut in pending:
            fut.cancel()
        if own:
            if pending:
                _stop_workers(executor)
            executor.shutdown(wait=True, cancel_futures=True)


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
    "body_map",
    "family_ranges",
    "junction_path",
    "junction_sensitivity",
    "map_body",
    "morphology_sweep",
    "sweep_bodies",
]
