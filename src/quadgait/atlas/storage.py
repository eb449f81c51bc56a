"""Atlas and junction-path files: the ``.npz`` schema, saving, validated loading, and the cache.

Atlas file (``.npz``, no pickle)
--------------------------------
- ``format``: the file format version (:data:`ATLAS_FORMAT`; files written
  before it existed, by version 0.1, have none and count as format 1);
- ``<label>`` ``(n, 22)``: the points of each family found, in branch order
  (labels of :data:`quadgait.gaits.families.ATLAS_FAMILIES`);
- ``segments_<label>`` ``(k, 2)``: the ``[start, stop)`` rows of each branch piece;
- ``<label>_multipliers`` ``(n, 12)`` complex: the Floquet multipliers of every
  point (:mod:`quadgait.analysis.stability`);
- ``<label>~<pair>`` ``(n, 22)`` (format 4): the family's image under the
  pair exchange ``pair`` (``H``, ``F``, ``LR``; :data:`quadgait.gaits.families.MIRRORS`),
  point for point; checked on load to be exactly that image, and computed
  for older files;
- ``hopping`` ``(n, 22)``: the hopping-in-place points;
- ``junction_labels`` ``(m, 2)`` strings (parent, child); ``junction_names``
  ``(m,)`` (the paper's letters A to G where they apply); ``junction_kinds``
  ``(m,)`` (``"switch"``: a new family branches off; ``"end"``: a family
  ends on a known junction); ``junction_z`` ``(m, 22)``;
- ``stability_labels``, ``stability_kinds`` (``"+1"``, ``"-1"``,
  ``"complex"``), ``stability_z`` ``(k, 22)`` and ``stability_mu`` ``(k,)``:
  the located stability changes, with ``stability_index`` ``(k,)`` (the
  branch point before each, on its branch), ``stability_width`` ``(k,)``
  (the final bracket of its location) and ``stability_located`` ``(k,)``
  (1 if it was corrected onto the branch, 0 if not, -1 not known) from
  format 5 (older files: ``-1``, NaN, and whether the file kept it apart);
  ``unlocated_*`` (format 3) the same for the changes that could not be
  located, with their ``unlocated_reasons``;
- ``special_labels``, ``special_kinds``, ``special_tests``,
  ``special_categories``, ``special_notes`` ``(k,)`` strings and ``special_z``
  ``(k, 22)`` (format 4): every special point of the branches, explained
  (:mod:`quadgait.analysis.special`);
- ``admissibility_labels`` ``(f,)`` and ``admissibility_values`` ``(f, 11)``:
  per family, the numbers of :class:`quadgait.analysis.admissible.Admissibility` in
  its field order. Format 5 writes them whenever the atlas has them (every
  atlas :func:`quadgait.build_atlas` makes, unless asked not to); format 4
  wrote them only if they had been asked for before saving, so a file of
  format 4 or older without them loads with ``Atlas.admissibility`` ``None``
  and a warning on the logger ``quadgait`` (:func:`quadgait.atlas.core.with_admissibility`
  measures it), and the cache (:func:`cached_atlas`) never reads one;
- ``PFx2`` ``(n, 44)`` (format 6): the period-two family of pronking, in
  branch order from the doubled gait at pronking's period doubling
  (:mod:`quadgait.atlas.period_two`, :attr:`quadgait.Atlas.period_two`),
  with ``PFx2_multipliers`` ``(n, 12)`` complex (of the two-stride map) and
  ``PFx2_end`` (why the branch ends, a string); ``period_two_stability_*``
  (``labels``, ``kinds``, ``z`` ``(k, 44)``, ``mu``, ``reasons``, ``index``,
  ``width``, ``located``) its stability changes as ``stability_*`` are kept,
  the unlocated ones with their reason; ``period_two_admissibility_labels``
  and ``period_two_admissibility_values`` as ``admissibility_*``. A file of
  format 5 or older has none of them (the atlas has no period-two family);
  on load the first, middle and last point and every located change are
  checked to solve :func:`quadgait.period_two_residual` (``<= 1e-9``);
- ``params``: the seven parameters in :class:`quadgait.Params` order;
- ``version``: the version of the algorithm that built it
  (:func:`quadgait.atlas.core.build_id`).

Junction-path file: ``format`` (:data:`PATH_FORMAT`), ``parameter``,
``value``, ``dx``, ``z``, ``residual``, ``reached`` and ``version``
(:class:`quadgait.gaits.bodies.JunctionPath`).

Files are written atomically (a temporary file, then a rename) and checked
on load: a missing, truncated, corrupt or pickled file, a wrong shape, NaN
or inf, an unknown key or format is a ``ValueError`` that names the file and
the problem. The cache (:func:`cached_atlas`) rebuilds what does not load.
"""

from __future__ import annotations

import logging
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from .._files import atomic_savez, cache_dir, cached, load_npz
from ..analysis.admissible import N_VALUES, Admissibility
from ..analysis.special import CATEGORIES, Special
from ..analysis.stability import CHANGE_KINDS, StabilityChange
from ..engine.core import Kind
from ..gaits.bodies import JunctionPath
from ..gaits.branching import JunctionKind
from ..gaits.families import ATLAS_FAMILIES, family_of, mirror_key
from ..gaits.primaries import reference_params
from ..gaits.problems import GaitKind
from ..model.params import Params, as_params, is_balanced
from ..stride.orbit import residual
from ..stride.period_two import period_two_residual
from .builder import build_atlas
from .core import PAPER_JUNCTIONS, Atlas, Junction, build_id, mirror_families, with_admissibility
from .period_two import PARENTS as PERIOD_TWO_PARENTS

_log = logging.getLogger("quadgait")
#: Format version written into every atlas file (3 keeps the stability changes that could not be located
#: apart, in ``unlocated_*``; 4 adds the mirror images ``<label>~<pair>`` and the families beyond the nine;
#: 5 writes the admissibility whenever the atlas has it, not only once asked for, and each stability change's
#: ``index`` and ``width``; 6 adds the period-two family ``PFx2``).
ATLAS_FORMAT = 6
#: Format version written into every junction-path file.
PATH_FORMAT = 1
_REQUIRED = ("hopping", "junction_labels", "junction_names", "junction_kinds", "junction_z", "params", "version")
_STABILITY = ("stability_labels", "stability_kinds", "stability_z", "stability_mu")
_UNLOCATED = ("unlocated_labels", "unlocated_kinds", "unlocated_z", "unlocated_mu", "unlocated_reasons")
#: What format 5 keeps of each stability change besides its point (the index of the branch point before it, its
#: location's bracket, and whether it was corrected onto the branch: 1, 0, or -1 for not known).
_WHERE = ("index", "width", "located")
_ADMISSIBLE = ("admissibility_labels", "admissibility_values")
_SPECIAL = ("special_labels", "special_kinds", "special_tests", "special_categories", "special_notes", "special_z")
#: The stability changes of the period-two families (as ``stability_*``, with the reasons of unlocated ones).
_P2_STABILITY = tuple(f"period_two_stability_{k}" for k in ("labels", "kinds", "z", "mu", "reasons"))
_P2_ADMISSIBLE = ("period_two_admissibility_labels", "period_two_admissibility_values")
_PATH_KEYS = ("format", "parameter", "value", "dx", "z", "residual", "reached", "version")


class _Checker:
    """``need(condition, message)`` raising ``ValueError`` with the file's name."""

    def __init__(self, path):
        self.path = path

    def __call__(self, cond, msg):
        if not cond:
            raise ValueError(f"{self.path}: {msg}")


def _format(data, need, current: int, what: str) -> int:
    """The file's format version (1 if it has none), refused if it is not one this code reads."""
    if "format" not in data:
        return 1
    f = data["format"]
    need(f.shape == () and f.dtype.kind in "iu", f"'format' must be an integer, got {f.dtype} {f.shape}")
    need(1 <= int(f) <= current, f"{what} format {int(f)} is not one this quadgait reads (1 to {current})")
    return int(f)


def save_atlas(atlas: Atlas, path) -> Path:
    """Write ``atlas`` to ``path`` (``.npz``) atomically: a temporary file, then a rename."""
    if not isinstance(atlas, Atlas):
        raise TypeError(f"save_atlas needs a quadgait.Atlas, got {type(atlas).__name__}")
    path = Path(path)
    if path.suffix != ".npz":
        raise ValueError(f"atlas file name must end in .npz, got {path}")
    data = {"format": np.array(ATLAS_FORMAT)}
    for lab, pts in atlas.families.items():
        data[lab] = np.asarray(pts, dtype=float)
        data[f"segments_{lab}"] = atlas.segments[lab]
        data[f"{lab}_multipliers"] = np.asarray(atlas.multipliers[lab], dtype=complex)
    for key, pts in atlas.mirrors.items():
        data[key] = np.asarray(pts, dtype=float)
    data["hopping"] = np.asarray(atlas.hopping, dtype=float)
    data["junction_labels"] = atlas.junction_labels
    data["junction_names"] = np.array([j.name for j in atlas.junctions], dtype=str)
    data["junction_kinds"] = np.array([j.kind for j in atlas.junctions], dtype=str)
    data["junction_z"] = atlas.junction_z
    data["stability_labels"] = np.array([c.label for c in atlas.stability], dtype=str)
    data["stability_kinds"] = np.array([c.kind for c in atlas.stability], dtype=str)
    data["stability_z"] = np.array([c.z for c in atlas.stability], dtype=float).reshape(-1, 22)
    data["stability_mu"] = np.array([c.mu for c in atlas.stability], dtype=complex)
    data["stability_index"] = np.array([c.index for c in atlas.stability], dtype=np.int64)
    data["stability_width"] = np.array([c.width for c in atlas.stability], dtype=float)
    data["stability_located"] = np.array([_flag(c.located) for c in atlas.stability], dtype=np.int8)
    unlocated = atlas.unlocated
    data["unlocated_labels"] = np.array([c.label for c in unlocated], dtype=str)
    data["unlocated_kinds"] = np.array([c.kind for c in unlocated], dtype=str)
    data["unlocated_z"] = np.array([c.z for c in unlocated], dtype=float).reshape(-1, 22)
    data["unlocated_mu"] = np.array([c.mu for c in unlocated], dtype=complex)
    data["unlocated_reasons"] = np.array([c.reason for c in unlocated], dtype=str)
    data["unlocated_index"] = np.array([c.index for c in unlocated], dtype=np.int64)
    data["unlocated_width"] = np.array([c.width for c in unlocated], dtype=float)
    data["unlocated_located"] = np.array([_flag(c.located) for c in unlocated], dtype=np.int8)
    for key, attr in zip(_SPECIAL[:5], ("label", "kind", "test", "category", "note"), strict=True):
        data[key] = np.array([getattr(sp, attr) for sp in atlas.special], dtype=str)
    data["special_z"] = np.array([sp.z for sp in atlas.special], dtype=float).reshape(-1, 22)
    if atlas.admissibility is not None:  # None only for an atlas built without it
        rows = atlas.admissibility
        data["admissibility_labels"] = np.array([a.label for a in rows], dtype=str)
        data["admissibility_values"] = np.array([a.values() for a in rows], dtype=float).reshape(-1, N_VALUES)
    data.update(_period_two_data(atlas))
    data["params"] = np.array([getattr(atlas.params, f.name) for f in fields(Params)], dtype=float)
    data["version"] = np.array(atlas.version)
    return atomic_savez(path, data)


def _period_two_data(atlas: Atlas) -> dict:
    """The file's arrays of the period-two families (format 6; none for an atlas without them)."""
    if not atlas.period_two:
        return {}
    data = {}
    for key, pts in atlas.period_two.items():
        data[key] = np.asarray(pts, dtype=float)
        data[f"{key}_multipliers"] = np.asarray(atlas.period_two_multipliers[key], dtype=complex)
        data[f"{key}_end"] = np.array(atlas.period_two_ends.get(key, ""), dtype=str)
    changes = atlas.period_two_stability
    for name, attr in zip(_P2_STABILITY, ("label", "kind", "z", "mu", "reason"), strict=True):
        dtype = {"z": float, "mu": complex}.get(attr, str)
        data[name] = np.array([getattr(c, attr) for c in changes], dtype=dtype)
    data[_P2_STABILITY[2]] = data[_P2_STABILITY[2]].reshape(-1, 44)
    data["period_two_stability_index"] = np.array([c.index for c in changes], dtype=np.int64)
    data["period_two_stability_width"] = np.array([c.width for c in changes], dtype=float)
    data["period_two_stability_located"] = np.array([_flag(c.located) for c in changes], dtype=np.int8)
    if atlas.period_two_admissibility is not None:
        rows = atlas.period_two_admissibility
        data[_P2_ADMISSIBLE[0]] = np.array([a.label for a in rows], dtype=str)
        data[_P2_ADMISSIBLE[1]] = np.array([a.values() for a in rows], dtype=float).reshape(-1, N_VALUES)
    return data


def _families(data, need):
    """The families, their segments and multipliers of an atlas file."""
    fam, seg, mult = {}, {}, {}
    for lab in ATLAS_FAMILIES:
        if lab not in data:
            continue
        a = data[lab]
        ok = a.dtype.kind == "f" and a.ndim == 2 and a.shape[1] == 22
        need(ok, f"{lab} must be a float array (n, 22), got {a.dtype} {a.shape}")
        need(np.isfinite(a).all(), f"{lab} contains NaN or inf")
        s = data.get(f"segments_{lab}")
        need(s is not None, f"missing key 'segments_{lab}'")
        ok = s.dtype.kind in "iu" and s.ndim == 2 and s.shape[1] == 2 and len(s) > 0
        # the pieces cover the rows in order: [0, a), [a, b), ..., [., n)
        ok = ok and s[0, 0] == 0 and s[-1, 1] == len(a) and (s[:, 0] < s[:, 1]).all() and (s[1:, 0] == s[:-1, 1]).all()
        need(ok, f"segments_{lab} must be integer [start, stop) pieces covering the {len(a)} rows of {lab} in order")
        mu = data.get(f"{lab}_multipliers")
        need(mu is not None, f"missing key '{lab}_multipliers'")
        ok = mu.dtype.kind == "c" and mu.shape == (len(a), 12) and np.isfinite(mu).all()
        need(ok, f"{lab}_multipliers must be a finite complex array ({len(a)}, 12)")
        fam[lab], seg[lab], mult[lab] = a, s.astype(np.int64), mu
    need(fam, "no gait family in the file")
    return fam, seg, mult


def _junctions(data, need) -> list:
    jl, jz, jn, jk = (data[k] for k in ("junction_labels", "junction_z", "junction_names", "junction_kinds"))
    need(jz.dtype.kind == "f" and all(a.dtype.kind == "U" for a in (jl, jn, jk)), "junction arrays have wrong types")
    m = len(jz)
    need(jl.shape == (m, 2) and jn.shape == (m,) and jk.shape == (m,), "junction arrays disagree in length")
    need(
        set(jl.ravel().tolist()) <= set(ATLAS_FAMILIES),
        f"unknown family labels in junction_labels: {sorted(set(jl.ravel().tolist()) - set(ATLAS_FAMILIES))}",
    )
    kinds = {k.value for k in JunctionKind}
    need(set(jk.tolist()) <= kinds, f"unknown junction kinds {sorted(set(jk.tolist()) - kinds)}")
    need(
        set(jn.tolist()) <= {"", *PAPER_JUNCTIONS},
        f"unknown junction names {sorted(set(jn.tolist()) - {'', *PAPER_JUNCTIONS})}",
    )
    need(jz.ndim == 2 and jz.shape[1] == 22 and np.isfinite(jz).all(), "junction_z must be a finite (m, 22) array")
    rows = zip(jl, jk, jz, jn, strict=True)
    return [Junction(str(a), str(b), JunctionKind(str(k)), z.copy(), str(n)) for (a, b), k, z, n in rows]


def _changes(data, need, keys, located, width: int = 22, labels=ATLAS_FAMILIES) -> list:
    """The stability changes stored under ``keys`` (labels, kinds, z, mu and, for unlocated ones, reasons), each
    ``z`` of ``width`` numbers (44: a period-two gait), each label one of ``labels``."""
    if not any(k in data for k in keys):
        return []
    need(all(k in data for k in keys), f"needs all of {list(keys)} or none")
    sl, sk, sz, smu = (data[k] for k in keys[:4])
    reasons = data[keys[4]] if len(keys) > 4 else np.full(len(sz), "", dtype=str)
    ns = len(sz)
    prefix = keys[0].rsplit("_", 1)[0]
    ok = sz.dtype.kind == "f" and sz.ndim == 2 and sz.shape[1] == width and np.isfinite(sz).all()
    need(ok, f"{keys[2]} must be a finite float (m, {width}) array")
    need(all(a.shape == (ns,) for a in (sl, sk, smu, reasons)), f"{prefix} arrays disagree in length")
    need(smu.dtype.kind == "c" and np.isfinite(smu).all(), f"{keys[3]} must be finite complex")
    need(set(sk.tolist()) <= set(CHANGE_KINDS), f"unknown stability kinds {sorted(set(sk.tolist()))}")
    need(set(sl.tolist()) <= set(labels), f"unknown family labels in {keys[0]}")
    where = [f"{prefix}_{w}" for w in _WHERE]
    if any(k in data for k in where):  # format 5
        need(all(k in data for k in where), f"needs all of {where} or none")
        index, width, flags = (data[k] for k in where)
        ok = index.dtype.kind in "iu" and width.dtype.kind == "f" and flags.dtype.kind in "iu"
        ok = ok and index.shape == width.shape == flags.shape == (ns,) and set(flags.tolist()) <= {-1, 0, 1}
        need(ok, f"{where[0]} and {where[2]} must be ({ns},) integers ({where[2]}: -1, 0 or 1), {where[1]} floats")
        was = [None if f < 0 else bool(f) for f in flags.tolist()]
    else:  # older files: not known, except that the file kept them apart
        index, width, was = np.full(ns, -1), np.full(ns, np.nan), [located] * ns
    rows = zip(sl, sk, sz, smu, reasons, index, width, was, strict=True)
    return [
        StabilityChange(str(a), str(b), z.copy(), complex(m), int(i), f, float(w), str(r))
        for a, b, z, m, r, i, w, f in rows
    ]


def _flag(located) -> int:
    """``StabilityChange.located`` as stored: 1, 0, or -1 for ``None``."""
    return -1 if located is None else int(bool(located))


def _admissibility(data, need, keys=_ADMISSIBLE, families=ATLAS_FAMILIES):
    """The admissibility rows (stored under ``keys``), or ``None`` if the file has none (an atlas built without,
    or an older file's not measured before it was saved)."""
    if not any(k in data for k in keys):
        return None
    need(all(k in data for k in keys), f"needs all of {list(keys)} or none")
    labels, values = (data[k] for k in keys)
    ok = values.dtype.kind == "f" and values.shape == (len(labels), N_VALUES) and np.isfinite(values).all()
    need(ok, f"{keys[1]} must be a finite float ({len(labels)}, {N_VALUES}) array")
    need(set(labels.tolist()) <= set(families), f"unknown family labels in {keys[0]}")
    return [Admissibility.from_values(str(lab), v) for lab, v in zip(labels, values, strict=True)]


def _period_two(data, need) -> dict:
    """The period-two fields of the atlas (format 6; none in older files), their layout checked."""
    keys = [k for k in PERIOD_TWO_PARENTS if k in data]
    if not keys and not any(k in data for k in (*_P2_STABILITY, *_P2_ADMISSIBLE)):
        return {}
    out = {"period_two": {}, "period_two_multipliers": {}, "period_two_ends": {}}
    for key in keys:
        a, mu, end = data[key], data.get(f"{key}_multipliers"), data.get(f"{key}_end")
        ok = a.dtype.kind == "f" and a.ndim == 2 and a.shape[1] == 44 and len(a) > 0 and np.isfinite(a).all()
        need(ok, f"{key} must be a finite float array (n, 44), n >= 1, got {a.dtype} {a.shape}")
        ok = mu is not None and mu.dtype.kind == "c" and mu.shape == (len(a), 12) and np.isfinite(mu).all()
        need(ok, f"{key}_multipliers must be a finite complex array ({len(a)}, 12)")
        need(end is not None and end.shape == () and end.dtype.kind == "U", f"{key}_end must be a string")
        out["period_two"][key], out["period_two_multipliers"][key], out["period_two_ends"][key] = a, mu, str(end)
    changes = _changes(data, need, _P2_STABILITY, located=True, width=44, labels=keys)
    out["period_two_stability"] = tuple(changes)
    out["period_two_admissibility"] = _admissibility(data, need, _P2_ADMISSIBLE, keys)
    return out


def _check_period_two_sample(atlas: Atlas, need) -> None:
    """The first, middle and last point of every period-two family and its located stability changes solve the
    period-two equations of the file's body."""
    rows = {key: sorted({0, len(pts) // 2, len(pts) - 1}) for key, pts in atlas.period_two.items()}
    sample = [(f"{key}[{k}]", atlas.period_two[key][k]) for key, ks in rows.items() for k in ks]
    changes = enumerate(atlas.period_two_stability)  # an unlocated one is only where to look, not a gait
    sample += [(f"the stability change of {c.label} at {k}", c.z) for k, c in changes if not c.reason]
    _solve(sample, period_two_residual, atlas.params, need, ("a pair of strides", "a period-two gait"))


def _solve(sample, equations, params, need, what_it_is) -> None:
    """Each ``(what, z)`` of ``sample`` solves ``equations`` (a residual) to 1e-9: refused (``need``) if not."""
    shape, gait = what_it_is
    for what, z in sample:
        try:
            r = float(np.abs(equations(z, params)).max())
        except ValueError as exc:
            raise ValueError(f"{what} is not {shape} ({exc})") from None
        need(r <= 1e-9, f"{what} is not {gait} of this body (max|R| = {r:.2e})")


def _special(data, need) -> list:
    """The explained special points (format 4; none in older files)."""
    if not any(k in data for k in _SPECIAL):
        return []
    need(all(k in data for k in _SPECIAL), f"needs all of {list(_SPECIAL)} or none")
    *text, z = (data[k] for k in _SPECIAL)
    ok = z.dtype.kind == "f" and z.ndim == 2 and z.shape[1] == 22 and np.isfinite(z).all()
    need(ok, "special_z must be a finite float (m, 22) array")
    need(all(a.shape == (len(z),) and a.dtype.kind == "U" for a in text), "special arrays disagree in length or type")
    need(set(text[0].tolist()) <= set(ATLAS_FAMILIES), "unknown family labels in special_labels")
    need(
        set(text[3].tolist()) <= set(CATEGORIES),
        f"unknown categories {sorted(set(text[3].tolist()) - set(CATEGORIES))}",
    )
    kinds = {k.value for k in (*Kind, *GaitKind)}
    need(set(text[1].tolist()) <= kinds, f"unknown kinds of special point {sorted(set(text[1].tolist()) - kinds)}")
    return [
        Special(str(a), str(b), str(c), w.copy(), str(d), str(e)) for a, b, c, d, e, w in zip(*text, z, strict=True)
    ]


def _file_params(data, need, path) -> Params:
    pv = data["params"]
    ok = pv.dtype.kind == "f" and pv.shape == (len(fields(Params)),) and np.isfinite(pv).all()
    need(ok, "params must hold the 7 model parameters as numbers")
    try:
        return Params(*[float(v) for v in pv])
    except ValueError as exc:
        raise ValueError(f"{path}: invalid parameters ({exc})") from None


def load_atlas(path, params=None, version: str | None = None) -> Atlas:
    """Read and validate an atlas file written by :func:`save_atlas` (module docstring).

    Besides the layout, a sample of the stored gaits (the first, middle and
    last point of every family and of hopping in place, every junction and
    every located stability change) is checked to be a solution
    (``max |R| <= 1e-9``) of the file's body; a mirror family must be the
    image of its family.

    Raises
    ------
    ValueError
        For a missing, truncated or corrupt file, a wrong shape, type, NaN or
        inf, an unknown key, label or format, points that are not gaits, or
        parameters/version other than those asked for. Nothing else: any
        other problem with the file's contents is reported as a ``ValueError``
        too.
    """
    path = Path(path)
    data = load_npz(path, "atlas file")
    try:
        return _load(path, data, params, version)
    except ValueError:
        raise
    except Exception as exc:  # a file that passes the checks above but still breaks: say so, as a ValueError
        raise ValueError(f"{path}: not a valid atlas file ({type(exc).__name__}: {exc})") from None


def _load(path, data, params, version) -> Atlas:
    need = _Checker(path)
    for k in _REQUIRED:
        need(k in data, f"missing key {k!r}")
    allowed = {"format", *_REQUIRED, *ATLAS_FAMILIES, *_STABILITY, *_UNLOCATED, *_SPECIAL, *_ADMISSIBLE}
    allowed |= {f"{k}_{w}" for k in ("stability", "unlocated") for w in _WHERE}
    allowed |= {f"segments_{lab}" for lab in ATLAS_FAMILIES} | {f"{lab}_multipliers" for lab in ATLAS_FAMILIES}
    allowed |= {mirror_key(lab, pair) for lab in ATLAS_FAMILIES for pair in family_of(lab).mirrors}
    allowed |= {f"{k}{tail}" for k in PERIOD_TWO_PARENTS for tail in ("", "_multipliers", "_end")}
    allowed |= {*_P2_STABILITY, *_P2_ADMISSIBLE, *(f"period_two_stability_{w}" for w in _WHERE)}
    unknown = sorted(set(data) - allowed)
    need(not unknown, f"unknown keys {unknown}")
    file_format = _format(data, need, ATLAS_FORMAT, "atlas")
    fam, seg, mult = _families(data, need)
    hz = data["hopping"]
    ok = hz.dtype.kind == "f" and hz.ndim == 2 and hz.shape[1] == 22 and np.isfinite(hz).all()
    need(ok, "hopping must be a finite float (n, 22) array")
    junctions = _junctions(data, need)
    file_params = _file_params(data, need, path)
    if params is not None and as_params(params) != file_params:
        raise ValueError(f"{path}: built for {file_params}, not {as_params(params)}")
    file_version = str(data["version"])
    if version is not None and file_version != version:
        raise ValueError(f"{path}: written by {file_version}, not {version}")
    stability = _changes(data, need, _STABILITY, located=True)
    unlocated = _changes(data, need, _UNLOCATED, located=False)
    measured = _admissibility(data, need)
    if measured is None and file_format < 5:
        _log.warning(
            "quadgait: %s is an atlas file of format %d without the admissibility (format %d always has it): "
            "its Atlas.admissibility is None; quadgait.atlas.core.with_admissibility measures it",
            path,
            file_format,
            ATLAS_FORMAT,
        )
    atlas = Atlas(
        fam,
        seg,
        hz,
        junctions,
        file_params,
        file_version,
        multipliers=mult,
        stability=stability,
        unlocated=unlocated,
        mirrors=_mirrors(data, fam, need),
        special=_special(data, need),
        admissibility=measured,
        **_period_two(data, need),
    )
    _check_sample(atlas, need)
    _check_period_two_sample(atlas, need)
    return atlas


def _mirrors(data, families, need) -> dict:
    """The mirror images of the families: computed, and compared with the file's where it has them (files
    written before format 4 have none)."""
    mirrors = mirror_families(families)
    for key, pts in mirrors.items():
        if key in data:
            a = data[key]
            ok = a.dtype.kind == "f" and a.shape == pts.shape and np.isfinite(a).all()
            need(ok, f"{key} must be a finite float array {pts.shape}, got {a.dtype} {a.shape}")
            need(np.array_equal(a, pts), f"{key} is not the image of {key.split('~')[0]} under its pair exchange")
    stray = [k for k in data if "~" in k and k not in mirrors]
    need(not stray, f"mirror images of families the file does not have: {stray}")
    return mirrors


def _check_sample(atlas: Atlas, need) -> None:
    """The first, middle and last gait of every family and of hopping in place, every junction and every located
    stability change solve the equations of the file's body (a mirror family is checked to be its family's image)."""
    arrays = {**atlas.families, "hopping": atlas.hopping}
    sample = [
        (f"{lab}[{k}]", pts[k])
        for lab, pts in arrays.items()
        for k in (sorted({0, len(pts) // 2, len(pts) - 1}) if len(pts) else ())
    ]
    sample += [(f"junction {j.name or j.parent + '-' + j.child}", j.z) for j in atlas.junctions]
    sample += [(f"the stability change of {c.label} at {k}", c.z) for k, c in enumerate(atlas.stability)]
    _solve(sample, residual, atlas.params, need, ("a stride", "a gait"))


def _number_tag(v: float) -> str:
    """``v`` in 12 significant digits, or in full (``repr``) where those would name another number too."""
    short = f"{v:.12g}"
    return short if float(short) == v else repr(float(v))


def params_tag(params=None) -> str:
    """The parameters written into a cache file name (``k10_omega220_J2_...``), one name per body.

    Two bodies whose parameters differ in any bit get different names (``lb0.4`` and
    ``lb0.39999999999999997``, as a grid made by ``linspace`` gives), so that neither rebuilds over the other.
    """
    p = as_params(params)
    return "_".join(f"{f.name}{_number_tag(getattr(p, f.name))}" for f in fields(Params))


def cache_path(params=None, admissibility: bool = True) -> Path:
    """Where :func:`cached_atlas` keeps the atlas for ``params`` (with its admissibility, or without).

    The folder is ``$QUADGAIT_CACHE`` if set, else ``~/.cache/quadgait``;
    the file name encodes the file format (:data:`ATLAS_FORMAT`, so that a
    file of an older format is never read as a cached atlas), the parameters
    and, for an atlas without admissibility, ``_without-admissibility``.
    """
    tail = "" if admissibility else "_without-admissibility"
    return cache_dir() / f"atlas_f{ATLAS_FORMAT}_{params_tag(params)}{tail}.npz"


def _without_admissibility(atlas: Atlas) -> Atlas:
    """``atlas`` without its admissibility (the period-two families' included), as one built without it."""
    return replace(atlas, admissibility=None, period_two_admissibility=None)


def _cached(path, p):
    """The atlas cached at ``path`` if it is there and valid, else ``None``."""
    try:
        return load_atlas(path, params=p, version=build_id())
    except (OSError, ValueError):
        return None


def cached_atlas(
    params=None, path=None, rebuild: bool = False, progress: bool = False, admissibility: bool = True
) -> Atlas:
    """The atlas for ``params`` from the cache, built (and saved) when missing, stale or corrupt.

    A cached file is used only if it loads, validates, and was built with
    the same parameters by the same algorithm (:func:`quadgait.atlas.core.build_id`,
    bumped whenever what the builder computes changes).
    With ``admissibility=False`` the atlas has no admissibility
    (``Atlas.admissibility`` is ``None``; measuring it is about a replay per
    point, a minute for some bodies): studies over many bodies ask for that.
    It is kept in a file of its own (:func:`cache_path`), and taken from the
    complete one when that is cached; a complete atlas is measured from the
    one without when only that is cached. Either way the atlas returned is
    the same for the same arguments, whatever the cache held.
    For a body that is not balanced, the balanced body's atlas it starts
    from is taken from the cache when it is there; otherwise the builder
    makes the branches it needs (without multipliers) and does not keep
    them: the result is the same. Processes that ask for the same atlas at
    once build it once: the others wait for it (a lock file next to it).
    """
    p = as_params(params)

    def build():
        if not rebuild and path is None:
            other = _cached(cache_path(p, not admissibility), p)
            if other is not None:  # the same atlas with its admissibility, or without it
                return with_admissibility(other) if admissibility else _without_admissibility(other)
        reference = None
        if not is_balanced(p):
            ref = reference_params(p)
            reference = _cached(cache_path(ref), ref)
            if reference is None:  # if neither is cached (or they are stale), build_atlas seeds from the branches
                reference = _cached(cache_path(ref, False), ref)
        return build_atlas(p, progress=progress, reference=reference, admissibility=admissibility)

    def load(f):
        return load_atlas(f, params=p, version=build_id())

    def save(f, atlas):
        save_atlas(atlas, f)

    where = Path(path) if path is not None else cache_path(p, admissibility)
    return cached(where, load, build, save, "atlas", rebuild)


def save_junction_path(path, jp: JunctionPath) -> Path:
    """Write a junction path atomically (format :data:`PATH_FORMAT`, and the :func:`~quadgait.atlas.core.build_id`)."""
    data = {"format": np.array(PATH_FORMAT), "parameter": np.array(jp.parameter), "version": np.array(build_id())}
    for k in ("value", "dx", "z", "residual", "reached"):
        data[k] = np.asarray(getattr(jp, k), dtype=float)
    return atomic_savez(path, data)


def load_junction_path(path, version: str | None = None) -> JunctionPath:
    """Read and validate a junction-path file (``ValueError`` for a corrupt, stale or unsolved one)."""
    path = Path(path)
    data = load_npz(path, "junction path")
    need = _Checker(path)
    need(set(data) == set(_PATH_KEYS), f"keys {sorted(data)} are not those of a junction path {sorted(_PATH_KEYS)}")
    _format(data, need, PATH_FORMAT, "junction path")
    need(version is None or str(data["version"]) == version, f"written by {data['version']}, not {version}")
    n = len(data["value"])
    need(data["z"].shape == (n, 22) and data["dx"].shape == (n,) and data["residual"].shape == (n,), "bad shapes")
    need(data["reached"].shape == (2,), "reached must hold two numbers")
    need(all(np.isfinite(data[k]).all() for k in ("value", "dx", "z", "residual", "reached")), "NaN or inf")
    need(float(data["residual"].max(initial=0.0)) <= 1e-9, "holds a point with max|R| above 1e-9")
    reached = tuple(float(v) for v in data["reached"])
    return JunctionPath(str(data["parameter"]), data["value"], data["dx"], data["z"], data["residual"], reached)


__all__ = [
    "ATLAS_FORMAT",
    "PATH_FORMAT",
    "cache_path",
    "cached_atlas",
    "load_atlas",
    "load_junction_path",
    "params_tag",
    "save_atlas",
    "save_junction_path",
]
