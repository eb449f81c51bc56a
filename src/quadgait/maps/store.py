"""Body maps on disk: what one body of a map holds, the Zarr store they are written to, and :func:`open_map`.

A body map (:func:`quadgait.maps.morphology.body_map`) covers a grid of bodies
over the COM position ``lb``, the stiffness ratio ``kr`` and the pitch
inertia ``J``. Per body it keeps what :func:`summarize` takes from the
body's atlas; the store is an ``xarray.Dataset`` in Zarr (format 2)
with these variables (dimensions in brackets):

- ``status`` [lb, kr, J]: 0 not computed yet, 1 done, 2 failed (:data:`STATUS`);
- ``reason`` [lb, kr, J]: why a body failed, in one line (``""`` otherwise);
- ``exists`` [lb, kr, J, family]: the builder found the family on this body;
- ``speed_min``, ``speed_max`` [lb, kr, J, family]: its apex-speed range, in sqrt(g l0);
- ``stable_min``, ``stable_max`` [lb, kr, J, family]: its slowest and fastest
  stable gait (NaN: none is stable);
- ``stable_length`` [lb, kr, J, family]: the total length of its stable
  apex-speed intervals;
- ``junction_speed`` [lb, kr, J, junction]: the apex speed of each junction,
  slowest first (NaN pads);
- ``junction_parent``, ``junction_child`` [lb, kr, J, junction]: the two
  families that meet there (the child branches off the parent or ends on
  it; ``""`` pads): a junction is identified by them, since letters repeat
  on other bodies;
- ``junction_name`` [lb, kr, J, junction]: the paper's letter the builder gives it.

``family`` is :data:`quadgait.FAMILIES`; ``junction`` numbers the
junctions of a body by apex speed, each place once (:data:`MAX_JUNCTIONS` places). The
attributes hold the map format, the package version and the algorithm's
:func:`map_id`, the parameters that are not on the
grid and the atlases' largest apex speed.

Every body is one chunk of every variable, so each body is written on its
own, in any order. Zarr writes a chunk to a temporary file and renames it;
a body's ``status`` is written after all its other chunks, so a body whose
status is 0 holds nothing that counts, and is computed again when the map
is resumed. The store is made complete (with every body pending) in a
temporary folder and renamed into place, so no half-made store exists
under its name.
"""

from __future__ import annotations

import os
import shutil
import uuid
from pathlib import Path

import numpy as np

from .._version import __version__
from ..atlas.core import SAME_POINT, Atlas, build_id, distinct_junctions
from ..gaits.families import FAMILIES, SPEED_BOUND
from ..model.layout import DX
from ..model.params import Params

#: Format of a map store (attribute ``quadgait_map_format``).
MAP_FORMAT = 1
#: Junction places per body. On the 31 x 31 map of the default ranges a body has 11 at the median and up to 36.
MAX_JUNCTIONS = 64
#: The values of ``status``.
STATUS = {0: "pending", 1: "done", 2: "failed"}
PENDING, DONE, FAILED = 0, 1, 2
#: The grid's parameters, in the order of the dimensions.
AXES = ("lb", "kr", "J")
#: Per-family variables (floats; ``exists`` is boolean).
FAMILY_VARS = ("speed_min", "speed_max", "stable_min", "stable_max", "stable_length")
#: Per-junction labels (strings).
JUNCTION_LABELS = ("junction_parent", "junction_child", "junction_name")
#: Points a family needs on a body to count as existing there (one point is a label at the end of another branch).
MIN_POINTS = 2
#: Longest ``reason`` kept (characters).
REASON_CHARS = 240


def map_id() -> str:
    """What a map is stamped with (its ``build_id``): :func:`~quadgait.atlas.core.build_id`, the algorithm's version.

    The code that summarizes a body is part of the algorithm: a change in
    its values bumps the same version. A store made by another version is
    not resumed: its bodies would not match new ones.
    """
    return build_id()


#: Most bodies a grid may have unless the caller says more (``body_map(max_bodies=...)``, ``--max-bodies``).
MAX_BODIES = 100_000


def _range_spec(name: str, spec: str) -> tuple:
    """``(start, stop, n)`` of ``"START:STOP:N"``, or ``(value, value, 1)`` of a number; ``ValueError`` otherwise."""
    parts = spec.split(":")
    try:
        if len(parts) == 1:
            v = float(parts[0])
            return v, v, 1
        if len(parts) == 3:
            start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n >= 1 and (n > 1 or start == stop):
                return start, stop, n
    except ValueError:
        pass
    raise ValueError(
        f"{name}: expected a number or START:STOP:N (N evenly spaced values including both ends, "
        f"N a positive integer), got {spec!r}"
    )


def axis_length(name: str, spec) -> int:
    """How many values :func:`grid_axis` would make of ``spec``, found without making them."""
    if isinstance(spec, str):
        return _range_spec(name, spec)[2]
    return int(np.size(spec))


def check_grid_size(axes: dict, max_bodies: int = MAX_BODIES) -> int:
    """The number of bodies of the grid ``{name: spec}``; ``ValueError`` if it is more than ``max_bodies``
    (checked before any value is made)."""
    n = 1
    for name, spec in axes.items():
        n *= axis_length(name, spec)
    if n > max_bodies:
        sizes = " x ".join(f"{axis_length(k, v)} ({k})" for k, v in axes.items())
        raise ValueError(
            f"the grid would have {n} bodies ({sizes}); at most {max_bodies} are allowed "
            "(max_bodies, or --max-bodies on the command line, says more)"
        )
    return n


def grid_axis(name: str, spec, max_values: int = MAX_BODIES) -> np.ndarray:
    """The values of one grid parameter from ``spec``: a number, ``"START:STOP:N"`` or a sequence of numbers.

    ``"START:STOP:N"`` is ``N`` evenly spaced values from ``START`` to
    ``STOP``, both included (``N = 1`` needs ``START == STOP``); a single
    number is a one-value axis. Values must be finite and strictly
    increasing; whether they make a body is checked by :class:`~quadgait.Params`.
    More than ``max_values`` values are refused before they are made.
    """
    n = axis_length(name, spec)
    if n > max_values:
        raise ValueError(f"{name}: {n} values; a grid has at most {max_values} bodies (max_bodies, --max-bodies)")
    if isinstance(spec, str):
        start, stop, n = _range_spec(name, spec)
        values = np.linspace(start, stop, n)
    else:
        try:
            values = np.atleast_1d(np.asarray(spec, dtype=float))
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected a number, numbers or 'START:STOP:N', got {spec!r}") from None
    if values.ndim != 1 or values.size == 0:
        raise ValueError(f"{name}: expected at least one value, got {spec!r}")
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{name}: every value must be finite, got {spec!r}")
    if np.any(np.diff(values) <= 0):
        raise ValueError(f"{name}: the values must be strictly increasing (no repeats), got {spec!r}")
    return values


def _stable_length(dx: np.ndarray, stable: np.ndarray, segments: np.ndarray) -> float:
    """Length of the union of the apex-speed intervals between neighbouring stable points of one branch piece."""
    pieces = []
    for a, b in segments:
        for i in range(int(a), int(b) - 1):
            if stable[i] and stable[i + 1]:
                pieces.append(sorted((dx[i], dx[i + 1])))
    total, end = 0.0, -np.inf
    for lo, hi in sorted(pieces):
        if hi > end:
            total += hi - max(lo, end)
            end = hi
    return float(total)


def summarize(atlas: Atlas) -> dict:
    """What a body map keeps of one body's atlas: ``{variable: array}`` (module docstring), status done.

    A family exists on the body if the atlas has at least
    :data:`MIN_POINTS` of its gaits. Stable intervals are measured between
    neighbouring stored points that are both stable (the atlas's point
    spacing is their resolution).
    """
    nf = len(FAMILIES)
    out = {"status": np.int8(DONE), "reason": "", "exists": np.zeros(nf, bool)}
    out.update({v: np.full(nf, np.nan) for v in FAMILY_VARS})
    for f, lab in enumerate(FAMILIES):
        pts = atlas.families.get(lab)
        if pts is None or len(pts) < MIN_POINTS:
            continue
        dx = pts[:, DX]
        out["exists"][f] = True
        out["speed_min"][f], out["speed_max"][f] = dx.min(), dx.max()
        if lab not in atlas.multipliers:
            raise ValueError("a body map needs the atlas's multipliers (build it with stability)")
        stable = atlas.stable(lab)
        if stable.any():
            out["stable_min"][f], out["stable_max"][f] = dx[stable].min(), dx[stable].max()
        segments = atlas.segments.get(lab, np.array([[0, len(pts)]]))
        out["stable_length"][f] = _stable_length(dx, stable, segments)
    by_speed = sorted(atlas.junctions, key=lambda j: (j.z[DX], j.parent, j.child, j.kind))
    js = distinct_junctions(by_speed, SAME_POINT, by_kind=False)  # a switch and an end at one place: once
    if len(js) > MAX_JUNCTIONS:
        raise ValueError(f"the atlas has {len(js)} junctions; a body map keeps at most {MAX_JUNCTIONS}")
    out["junction_speed"] = np.full(MAX_JUNCTIONS, np.nan)
    for key in JUNCTION_LABELS:
        out[key] = np.full(MAX_JUNCTIONS, "", dtype="<U4")
    for i, j in enumerate(js):
        out["junction_speed"][i] = j.z[DX]
        out["junction_parent"][i], out["junction_child"][i], out["junction_name"][i] = j.parent, j.child, j.name
    return out


def failed(reason: str) -> dict:
    """What a body map keeps of a body whose atlas could not be built: status failed and the reason, one line."""
    line = " ".join(str(reason).split())
    return {"status": np.int8(FAILED), "reason": line[:REASON_CHARS]}


def _template(axes: dict, base: Params, max_speed: float):
    import xarray as xr  # start-up: only maps need xarray (workers do not)

    shape = tuple(len(axes[a]) for a in AXES)
    nf, nj = len(FAMILIES), MAX_JUNCTIONS
    body, fam, junc = AXES, (*AXES, "family"), (*AXES, "junction")
    data = {
        "status": (body, np.zeros(shape, np.int8)),
        "reason": (body, np.full(shape, "", dtype=f"<U{REASON_CHARS}")),
        "exists": (fam, np.zeros((*shape, nf), bool)),
        **{v: (fam, np.full((*shape, nf), np.nan)) for v in FAMILY_VARS},
        "junction_speed": (junc, np.full((*shape, nj), np.nan)),
        **{v: (junc, np.full((*shape, nj), "", dtype="<U4")) for v in JUNCTION_LABELS},
    }
    coords = {**{a: axes[a] for a in AXES}, "family": list(FAMILIES), "junction": np.arange(nj)}
    fixed = {f: getattr(base, f) for f in ("k", "omega2", "L", "l0")}
    attrs = {
        "title": "quadgait body map",
        "quadgait_map_format": MAP_FORMAT,
        "quadgait_version": __version__,
        "build_id": map_id(),
        **{f"param_{k}": v for k, v in fixed.items()},
        "max_speed": float(max_speed),
        "status_values": "0 pending, 1 done, 2 failed",
        "units": "apex speeds in sqrt(g l0); lb a fraction of L; J in M L^2",
    }
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    ds["speed_min"].attrs["long_name"] = "slowest gait of the family"
    ds["stable_length"].attrs["long_name"] = "total length of the family's stable apex-speed intervals"
    return ds


def _chunks(ds) -> dict:
    return {v: {"chunks": (1, 1, 1, *ds[v].shape[3:])} for v in ds.data_vars}


def create_map(path, axes: dict, base: Params, max_speed: float = SPEED_BOUND):
    """The Zarr group of the map at ``path``, made with every body pending if there is none.

    An existing store must be a map of the same grid and parameters
    (``ValueError`` otherwise, saying what differs).
    """
    import zarr  # start-up: only maps need zarr (workers do not)

    path = Path(path)
    if path.exists():
        ds = open_map(path)
        for a in AXES:
            if ds.sizes[a] != len(axes[a]) or not np.array_equal(ds[a].values, axes[a]):
                raise ValueError(
                    f"{path}: holds a map over {a} = {_show(ds[a].values)}, not {_show(axes[a])}: "
                    "give another --out, or remove it to start again"
                )
        for k in ("k", "omega2", "L", "l0"):
            if ds.attrs[f"param_{k}"] != getattr(base, k):
                raise ValueError(f"{path}: holds a map for {k} = {ds.attrs[f'param_{k}']}, not {getattr(base, k)}")
        if ds.attrs["max_speed"] != max_speed:
            raise ValueError(f"{path}: holds a map up to apex speed {ds.attrs['max_speed']:g}, not {max_speed:g}")
        if ds.attrs["build_id"] != map_id():
            raise ValueError(
                f"{path}: was made by another algorithm ({ds.attrs['build_id']}, this is {map_id()}); "
                "its bodies would not match new ones: give another --out, or remove it to start again"
            )
        return zarr.open_group(str(path), mode="r+")
    ds = _template(axes, base, max_speed)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.partial")
    ds.to_zarr(tmp, mode="w", encoding=_chunks(ds), zarr_format=2, consolidated=True)
    try:
        os.rename(tmp, path)  # atomic; fails if another run made the store meanwhile
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        return create_map(path, axes, base, max_speed)
    return zarr.open_group(str(path), mode="r+")


def _show(values) -> str:
    v = np.asarray(values)
    return f"{v[0]:g}" if v.size == 1 else f"{v[0]:g}:{v[-1]:g}:{v.size}"


def write_body(group, index: tuple, result: dict) -> None:
    """Write one body's ``result`` (:func:`summarize` or :func:`failed`) at grid ``index``; its status last."""
    for key, value in result.items():
        if key != "status":
            group[key][index] = value
    group["status"][index] = result["status"]


def finished(group) -> np.ndarray:
    """``(lb, kr, J)`` booleans: the bodies of the store that are done or failed."""
    return np.asarray(group["status"][...]) != PENDING


def save_map(ds, path) -> Path:
    """Write a finished map (as :func:`open_map` returns it) to a new Zarr store, one chunk per variable, atomically.

    For shipping a map or copying it out of a sweep's store (which has a
    chunk per body and variable); :func:`open_map` reads either. An
    existing store at ``path`` is replaced only once the new one is complete.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{path}: is a file, not a Zarr store")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.partial")
    clean = ds.copy()
    for v in clean.variables.values():
        v.encoding = {}
    clean.to_zarr(tmp, mode="w", zarr_format=2, consolidated=True)
    old = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.old")
    if path.exists():
        os.rename(path, old)
    os.rename(tmp, path)
    shutil.rmtree(old, ignore_errors=True)
    return path


def junction_speeds(ds, parent: str, child: str, which: str = "slowest"):
    """The apex speed of the junction from family ``parent`` to ``child`` on every body of a map (NaN: none).

    A body may have several junctions between the same two families;
    ``which`` picks the ``"slowest"`` or the ``"fastest"``. Returns an
    ``xarray.DataArray`` over the grid's dimensions.
    """
    if which not in ("slowest", "fastest"):
        raise ValueError(f"which must be 'slowest' or 'fastest', got {which!r}")
    for lab in (parent, child):
        if lab not in FAMILIES:
            raise ValueError(f"unknown gait family {lab!r}: one of {', '.join(FAMILIES)}")
    match = (ds["junction_parent"] == parent) & (ds["junction_child"] == child)
    speeds = ds["junction_speed"].where(match)
    out = speeds.min("junction") if which == "slowest" else speeds.max("junction")
    return out.rename(f"junction {parent}-{child}")


def open_map(path):
    """The body map stored at ``path``, as an ``xarray.Dataset`` loaded into memory.

    ``ValueError`` if there is no map there, it is not a quadgait map, or
    it cannot be read (a damaged store), saying which.
    """
    import xarray as xr  # start-up: only maps need xarray (workers do not)

    path = Path(path)
    if not path.is_dir():
        raise ValueError(f"{path}: no body map there" + (" (a file is)" if path.exists() else ""))
    try:
        ds = xr.open_zarr(path, consolidated=True).load()
    except Exception as exc:  # KeyError, FileNotFoundError, a codec's error, ...
        raise ValueError(f"{path}: not a readable body map ({type(exc).__name__}: {exc})") from None
    if ds.attrs.get("quadgait_map_format") != MAP_FORMAT:
        raise ValueError(
            f"{path}: not a quadgait body map of format {MAP_FORMAT} "
            f"(its quadgait_map_format is {ds.attrs.get('quadgait_map_format')!r})"
        )
    need = {"status", "reason", "exists", *FAMILY_VARS, "junction_speed", "junction_parent", "junction_child"}
    missing = sorted(need - set(ds.data_vars)) + sorted(set(AXES) - set(ds.dims))
    if missing:
        raise ValueError(f"{path}: a damaged body map (no {', '.join(missing)})")
    return ds


__all__ = [
    "AXES",
    "MAP_FORMAT",
    "MAX_BODIES",
    "MIN_POINTS",
    "MAX_JUNCTIONS",
    "STATUS",
    "axis_length",
    "check_grid_size",
    "create_map",
    "failed",
    "finished",
    "grid_axis",
    "junction_speeds",
    "map_id",
    "open_map",
    "save_map",
    "summarize",
    "write_body",
]
