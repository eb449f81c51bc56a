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

Every chunk of a finished body is written, also one that holds only the
fill value (Zarr leaves those out by default), so a chunk missing on disk
is damage, not an empty body; a store says so in its attribute
:data:`CHUNKS_ATTR` (a store made before that has none, and its missing
chunks cannot be told from empty ones: only the checks below by value are
made there). A store is checked for what it claims when it is opened
(:func:`open_map`) and when it is resumed (:func:`create_map`), by
:func:`check_bodies`: a done body must have a readable chunk of every
variable of :data:`BODY_VARS`, a failed body of ``status`` and
``reason`` (a reason that is not empty), and a done body's values must be
in their range: ``status`` 0, 1 or 2; ``speed_min <= speed_max`` within 0
to the attribute ``max_speed`` (give or take :data:`SPEED_SLACK`), NaN
exactly where the family does not exist, as ``stable_length``, which is
at least 0 and at most ``speed_max - speed_min``; ``stable_min`` and
``stable_max`` NaN or within the family's speeds; ``junction_speed`` NaN
or within 0 to ``max_speed`` (same slack), the junctions first, slowest
first; ``junction_parent`` and ``junction_child`` a family of
:data:`~quadgait.gaits.families.ATLAS_FAMILIES` at a junction and ``""`` elsewhere, as
``junction_name`` is ``""`` where there is no junction. Resuming sets a
damaged body pending again (its ``status`` 0), says so in a one-line
``UserWarning`` and computes it again; :func:`open_map` reads it pending
and warns, and changes nothing. In a store with one chunk per variable
(:func:`save_map`'s, as the map shipped with the book) a damaged chunk is
every body's: :func:`open_map` raises ``ValueError``. Each variable is read
whole and its folder listed once, so a check costs little beside reading
the store.
"""

from __future__ import annotations

import os
import shutil
import uuid
import warnings
from pathlib import Path

import numpy as np

from .._version import __version__
from ..atlas.core import SAME_POINT, Atlas, build_id, distinct_junctions
from ..gaits.families import ATLAS_FAMILIES, FAMILIES, SPEED_BOUND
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
#: The variables a done body has a chunk of (all but ``junction_name`` are needed to open a map).
BODY_VARS = ("status", "reason", "exists", *FAMILY_VARS, "junction_speed", *JUNCTION_LABELS)
#: The variables a failed body has a chunk of.
FAILED_VARS = ("status", "reason")
#: The attribute of a store whose finished bodies have every chunk on disk, and its value. A store made before
#: has none, and a chunk missing there is not damage (a chunk that held only the fill value was left out).
CHUNKS_ATTR, CHUNKS_STORED = "quadgait_chunks", "every chunk of a finished body is stored"
#: How far a stored apex speed may lie below 0 or above the map's largest speed (sqrt(g l0)). A junction
#: located next to hopping in place lies up to 0.003 below 0 on the shipped map.
SPEED_SLACK = 0.01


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
        CHUNKS_ATTR: CHUNKS_STORED,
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
    (``ValueError`` otherwise, saying what differs). Its finished bodies
    that are damaged (:func:`check_bodies`) are set pending again, to be
    computed again, and a ``UserWarning`` says in one line how many and why.
    """
    import zarr  # start-up: only maps need zarr (workers do not)

    path = Path(path)
    if path.exists():
        ds, damage = _open(path)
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
        group = zarr.open_group(str(path), mode="r+")
        if damage:
            status = _writer(group["status"])
            for idx in damage:
                status[idx] = PENDING
            warnings.warn(f"{path}: {_summary(damage, ds)}: computed again", UserWarning, stacklevel=2)
        return group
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
    """Write one body's ``result`` (:func:`summarize` or :func:`failed`) at grid ``index``; its status last.

    Every chunk is written, also one that holds only the fill value (Zarr
    leaves those out by default), so a chunk missing on disk is a damaged
    body (:func:`check_bodies`), not an empty one.
    """
    for key, value in result.items():
        if key != "status":
            _writer(group[key])[index] = value
    _writer(group["status"])[index] = result["status"]


def _writer(array):
    """``array`` writing chunks that hold only the fill value too."""
    return array.with_config({"write_empty_chunks": True})


def _body_chunks(array) -> tuple:
    """``(sizes, counts)``: the chunk size and the number of chunks of ``array`` along the grid's dimensions."""
    sizes = tuple(array.chunks[: len(AXES)])
    return sizes, tuple(-(-n // c) for n, c in zip(array.shape, sizes, strict=False))


def _per_body(mask: np.ndarray, array) -> np.ndarray:
    """``mask`` over the chunks of ``array`` along the grid, spread to the bodies they hold."""
    for axis, c in enumerate(_body_chunks(array)[0]):
        mask = np.repeat(mask, c, axis=axis)
    return mask[tuple(slice(n) for n in array.shape[: len(AXES)])]


def _stored(root: Path, name: str, array) -> np.ndarray:
    """Per chunk of ``array`` along the grid: all its chunks are files of the store (the folder is listed once)."""
    counts = _body_chunks(array)[1]
    full = tuple(-(-n // c) for n, c in zip(array.shape, array.chunks, strict=True))
    folder = root / name
    if not folder.is_dir():
        names = []
    elif array.metadata.dimension_separator == "/":  # format 2 keys "0/0/0" (ours are "0.0.0")
        names = [".".join(f.relative_to(folder).parts) for f in folder.rglob("*") if f.is_file()]
    else:
        names = os.listdir(folder)
    keys = [k for k in names if k.count(".") == len(full) - 1 and k.replace(".", "").isdigit()]
    present = np.zeros(full, bool)
    if keys:
        idx = np.array(".".join(keys).split("."), dtype=np.int64).reshape(len(keys), len(full))
        idx = idx[(idx < np.array(full)).all(axis=1)]
        present[tuple(idx.T)] = True
    return present.reshape(*counts, -1).all(axis=-1)


def _read(array) -> tuple:
    """``(values, unreadable)``: the values of ``array`` (the fill value where a chunk cannot be read) and, per
    chunk along the grid, whether one of its chunks cannot be read (a damaged file: the codec raises)."""
    sizes, counts = _body_chunks(array)
    unreadable = np.zeros(counts, bool)
    try:
        return np.asarray(array[...]), unreadable
    except Exception:  # a codec's error (RuntimeError, ValueError, ...): find the chunks by halving the region
        pass
    values = np.full(array.shape, np.nan) if array.dtype.kind == "f" else np.zeros(array.shape, array.dtype)
    boxes = [tuple((0, n) for n in counts)]
    while boxes:
        box = boxes.pop()
        region = tuple(slice(a * c, min(b * c, n)) for (a, b), c, n in zip(box, sizes, array.shape, strict=False))
        try:
            values[region] = array[region]
        except Exception:  # as above
            axis = int(np.argmax([b - a for a, b in box]))
            a, b = box[axis]
            if b - a == 1:  # one chunk along every axis
                unreadable[tuple(slice(a, b) for a, b in box)] = True
                continue
            boxes += [(*box[:axis], half, *box[axis + 1 :]) for half in ((a, (a + b) // 2), ((a + b) // 2, b))]
    return values, unreadable


def _out_of_range(v: dict, max_speed: float) -> dict:
    """``{variable: (lb, kr, J) booleans}``: the bodies whose values of it are outside their range (a done
    body's; for ``reason`` a failed body's: it must say why), as the module docstring states them."""
    lo, hi = -SPEED_SLACK, max_speed + SPEED_SLACK
    ex = v["exists"]
    gone = ~ex.astype(bool)
    smin, smax, length, js = v["speed_min"], v["speed_max"], v["stable_length"], v["junction_speed"]
    fin = ~np.isnan(js)
    with np.errstate(invalid="ignore"):
        out = {
            "status": ~np.isin(v["status"], list(STATUS)),
            "reason": v["reason"] == "",
            "exists": np.full(gone.shape[:-1], ex.dtype != bool),
            "speed_min": ((np.isnan(smin) != gone) | (~gone & ~((lo <= smin) & (smin <= smax)))).any(-1),
            "speed_max": ((np.isnan(smax) != gone) | (~gone & ~(smax <= hi))).any(-1),
            "stable_length": (
                (np.isnan(length) != gone) | (~gone & ~((length >= 0) & (length <= smax - smin + 1e-9 * hi)))
            ).any(-1),
            "junction_speed": (
                (fin & ~((lo <= js) & (js <= hi))).any(-1)
                | (fin[..., 1:] & ~fin[..., :-1]).any(-1)  # padding (NaN) only after the junctions
                | (np.diff(js, axis=-1) < 0).any(-1)  # slowest first
            ),
        }
        for name in ("stable_min", "stable_max"):
            out[name] = (~np.isnan(v[name]) & ~((smin <= v[name]) & (v[name] <= smax))).any(-1)
    for name in JUNCTION_LABELS[:2]:
        out[name] = np.where(fin, ~np.isin(v[name], ATLAS_FAMILIES), v[name] != "").any(-1)
    if "junction_name" in v:
        out["junction_name"] = (~fin & (v["junction_name"] != "")).any(-1)
    return out


def _damage(root: Path, group, values: dict, unreadable: dict | None = None) -> dict:
    """``{(lb, kr, J) index: what is wrong}``: the finished bodies of the store at ``root`` (``group``, read into
    ``values``, with ``unreadable`` chunks: none if not given) that are damaged (:func:`check_bodies`)."""
    arrays = {name: group[name] for name in values}
    if unreadable is None:
        unreadable = {name: np.zeros(_body_chunks(a)[1], bool) for name, a in arrays.items()}
    status = values["status"]
    lost = _per_body(unreadable["status"], arrays["status"])
    done, failed = (status == DONE) & ~lost, (status == FAILED) & ~lost
    ranges = _out_of_range(values, float(group.attrs["max_speed"]))
    listed = CHUNKS_ATTR in group.attrs or _body_chunks(arrays["status"])[0] != (1, 1, 1)  # save_map's: all chunks
    found, wrong = [("unreadable status chunk", lost)], [("status out of range", ranges["status"] & ~lost)]
    for name in (n for n in BODY_VARS if n in values and n != "status"):
        needs = done | failed if name in FAILED_VARS else done
        array = arrays[name]
        missing = needs & ~_per_body(_stored(root, name, array), array) if listed else np.zeros_like(needs)
        broken = needs & _per_body(unreadable[name], array)
        found += [(f"no {name} chunk", missing), (f"unreadable {name} chunk", broken)]
        wrong.append((f"{name} out of range", ranges[name] & (failed if name == "reason" else done)))
    lacking = np.logical_or.reduce([mask for _, mask in found])  # their values are fill values: not checked
    damage: dict = {}
    for what, mask in found + [(what, mask & ~lacking) for what, mask in wrong]:
        for idx in np.argwhere(mask).tolist():
            damage.setdefault(tuple(idx), []).append(what)
    return {idx: ", ".join(damage[idx]) for idx in sorted(damage)}


def check_bodies(store) -> dict:
    """The finished bodies of a map's store that are damaged: ``{(lb, kr, J) grid index: what is wrong}``.

    ``store`` is a path or the Zarr group of :func:`create_map`. A done
    body is damaged if a chunk of one of its variables is missing from
    the store or cannot be read (a truncated or overwritten file), or if
    its values are outside their range (module docstring); a failed body
    if its ``status`` or ``reason`` chunk is, or its reason is empty. A
    body whose ``status`` chunk cannot be read is damaged too. Each
    variable is read whole, and its folder listed once; the chunks of a
    damaged file are found by halving the region read. Nothing is changed.
    """
    import zarr  # start-up: only maps need zarr (workers do not)

    if isinstance(store, zarr.Group):
        group, root = store, Path(store.store.root) / store.path
    else:
        group, root = zarr.open_group(str(store), mode="r"), Path(store)
    values, unreadable = {}, {}
    for name in (n for n in BODY_VARS if n in group):
        values[name], unreadable[name] = _read(group[name])
    return _damage(root, group, values, unreadable)


def _summary(damage: dict, axes: dict, shown: int = 3) -> str:
    """One line naming the first ``shown`` damaged bodies (``damage`` as :func:`check_bodies` gives it)."""
    parts = []
    for idx in list(damage)[:shown]:
        where = " ".join(f"{a}={float(axes[a][i]):g}" for a, i in zip(AXES, idx, strict=True))
        parts.append(f"{damage[idx]} at {where}")
    more = f", and {len(damage) - shown} more" if len(damage) > shown else ""
    n = len(damage)
    return f"{n} finished {'body was' if n == 1 else 'bodies were'} damaged ({'; '.join(parts)}{more})"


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
    clean.attrs[CHUNKS_ATTR] = CHUNKS_STORED
    clean.to_zarr(tmp, mode="w", zarr_format=2, consolidated=True, write_empty_chunks=True)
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
    """The body map stored at ``path``, as an ``xarray.Dataset`` loaded into memory, its bodies checked.

    ``ValueError`` if there is no map there, it is not a quadgait map, or
    it cannot be read (a damaged store), saying which. A store with a
    chunk per body (a sweep's) whose finished bodies are damaged
    (:func:`check_bodies`) is read with those bodies pending (status 0),
    and a ``UserWarning`` says how many and why; the store is not changed
    (resuming the sweep computes them again). In a store with a chunk per
    variable (:func:`save_map`'s) a damaged chunk is every body's:
    ``ValueError``.
    """
    ds, damage = _open(path)
    ds.attrs.pop(CHUNKS_ATTR, None)  # it tells of the store, not of the map
    if damage:
        ds["status"].values[tuple(np.array(list(damage)).T)] = PENDING
        warnings.warn(
            f"{path}: {_summary(damage, ds)}: read as pending (run the sweep again to compute them)",
            UserWarning,
            stacklevel=2,
        )
    return ds


def _open(path) -> tuple:
    """``(ds, damage)``: the map at ``path`` as it is stored and its damaged bodies (:func:`open_map`)."""
    import xarray as xr  # start-up: only maps need xarray (workers do not)
    import zarr  # start-up: as xarray

    path = Path(path)
    if not path.is_dir():
        raise ValueError(f"{path}: no body map there" + (" (a file is)" if path.exists() else ""))
    try:
        lazy = xr.open_zarr(path, consolidated=True)
        group = zarr.open_group(str(path), mode="r", use_consolidated=True)
    except Exception as exc:  # KeyError, FileNotFoundError, a codec's error, ...
        raise ValueError(f"{path}: not a readable body map ({type(exc).__name__}: {exc})") from None
    if lazy.attrs.get("quadgait_map_format") != MAP_FORMAT:
        raise ValueError(
            f"{path}: not a quadgait body map of format {MAP_FORMAT} "
            f"(its quadgait_map_format is {lazy.attrs.get('quadgait_map_format')!r})"
        )
    need = {"status", "reason", "exists", *FAMILY_VARS, "junction_speed", "junction_parent", "junction_child"}
    missing = sorted(need - set(lazy.data_vars)) + sorted(set(AXES) - set(lazy.dims))
    if missing:
        raise ValueError(f"{path}: a damaged body map (no {', '.join(missing)})")
    names = [n for n in BODY_VARS if n in lazy.data_vars]
    try:
        ds, unreadable = lazy.load(), None  # the usual case: every chunk can be read
    except Exception:  # a codec's error: read each variable chunk-wise, the fill value where a chunk is damaged
        read = {n: _read(group[n]) for n in names}
        ds = lazy.copy(data={n: read[n][0] if n in read else lazy[n].values for n in lazy.data_vars}).load()
        unreadable = {n: read[n][1] for n in names}
    damage = _damage(path, group, {n: ds[n].values for n in names}, unreadable)
    if damage and _body_chunks(group["status"])[0] != (1, 1, 1):
        what = sorted({w for d in damage.values() for w in d.split(", ")})
        raise ValueError(f"{path}: a damaged body map ({', '.join(what)}): make it again")
    return ds, damage


__all__ = [
    "AXES",
    "BODY_VARS",
    "CHUNKS_ATTR",
    "FAILED_VARS",
    "MAP_FORMAT",
    "MAX_BODIES",
    "MIN_POINTS",
    "MAX_JUNCTIONS",
    "SPEED_SLACK",
    "STATUS",
    "axis_length",
    "check_bodies",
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
