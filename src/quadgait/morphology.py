"""Other bodies: gaits continued in a body parameter, and junctions followed in two parameters.

The default body is fore-aft balanced: with the COM at ``lb`` and the
stiffness ratio ``kr``, equal compressions of all four legs give the torso
no net pitch torque when ``lb * kr = 1 - lb`` (:func:`is_balanced`). Only a
balanced body can hop in place without pitching, and only there does the
pronking family exist; :func:`quadgait.build_atlas` starts from hopping in
place on such bodies. On any other body the atlas starts from gaits of the
balanced body with the same ``lb``, carried over to the target body by
continuation in ``kr`` at fixed apex speed (:func:`continue_parameter`).

Two problems for the continuation engine (:mod:`quadgait.continuation`):

- :class:`ParameterProblem`: the gait equations restricted to a symmetry
  subspace, plus ``dx = dx0``, in the unknowns ``(u, p)`` with ``p`` one
  field of :class:`quadgait.Params`. Its solutions are a curve along which
  the body parameter changes at fixed apex speed. The curve can turn back
  (a fold in ``p``): at that body the gait no longer exists at that speed.
- :class:`JunctionProblem`: the gait equations plus "test function = 0"
  (:mod:`quadgait.branching`: ``"hind"`` or ``"front"``, the determinant
  of a pair-difference block), in the unknowns ``(u, p)``. Its solutions
  are the path of a junction through the plane (apex speed, ``p``): a
  two-parameter continuation of the junction (:func:`continue_junction`).

Derivatives in ``p`` are central differences of the exact residual, those
of the test function in ``u`` forward differences of the exact Jacobian;
the corrector still converges to ``max |R| <= 1e-10`` because only its
Newton matrix is approximate.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .branching import GaitProblem
from .continuation import ContinuationOptions, Problem, continuation
from .gaits import classify
from .params import Params, as_params
from .stride import check_z, residual, residual_and_jacobian

#: Body parameters that can be continued (fields of Params, and the range allowed for each).
PARAMETERS = {"lb": (0.05, 0.95), "kr": (0.05, 20.0), "J": (0.05, 50.0), "k": (1.0, 200.0), "omega2": (1.0, 400.0)}


def balanced_kr(lb: float) -> float:
    """The stiffness ratio that balances a body with COM position ``lb``: ``kr = (1 - lb) / lb``."""
    if not 0.0 < lb < 1.0:
        raise ValueError(f"lb must satisfy 0 < lb < 1, got {lb!r}")
    return (1.0 - lb) / lb


def is_balanced(params=None, tol: float = 1e-12) -> bool:
    """Whether equal compressions of all legs give no pitch torque (``lb * kr = 1 - lb``)."""
    p = as_params(params)
    return abs(p.lb * p.kr - (1.0 - p.lb)) <= tol


def _check_name(name: str):
    if name not in PARAMETERS:
        raise ValueError(f"cannot continue in {name!r}; allowed parameters: {', '.join(PARAMETERS)}")


def _with(params: Params, name: str, value: float) -> Params:
    return dataclasses.replace(params, **{name: float(value)})


class _InParameter(Problem):
    """Shared part: unknowns ``(u, p)`` with ``u`` in ``Fix(G)``; the speed watched is ``p``."""

    def __init__(self, params, name: str, symmetry: str, h: float = 1e-6):
        _check_name(name)
        self.params = as_params(params)
        self.name = name
        self.h = h
        self.gait = GaitProblem(self.params, symmetry)
        self.B = self.gait.B

    def at(self, value: float) -> Params:
        """The body with the continued parameter set to ``value``."""
        return _with(self.params, self.name, value)

    def embed(self, u):
        return self.B @ np.asarray(u, dtype=float)[:-1]

    def start(self, z, value=None) -> np.ndarray:
        """Coordinates ``(u, p)`` of the gait ``z`` at parameter ``value`` (default: the body's own)."""
        v = getattr(self.params, self.name) if value is None else value
        return np.append(self.B.T @ check_z(z), float(v))

    def speed(self, u):
        return float(u[-1])

    def speed_gradient(self, u):
        g = np.zeros(len(u))
        g[-1] = 1.0
        return g

    def label(self, u):
        return classify(self.embed(u))

    def _full(self, u, derivative=True):
        """Residual, full Jacobian and (if asked) derivative in ``p`` of the gait ``(u, p)``; ``None`` if invalid."""
        lam = float(u[-1])
        lo, hi = PARAMETERS[self.name]
        if not lo <= lam <= hi:
            return None
        z = self.embed(u)
        try:
            R, J = residual_and_jacobian(z, self.at(lam))
            if not derivative:
                return R, J, None
            dR = (residual(z, self.at(lam + self.h)) - residual(z, self.at(lam - self.h))) / (2 * self.h)
        except ValueError:
            return None
        return R, J, dR

    def _gait(self, u):
        """Restricted residual, Jacobian in ``u``, derivative in ``p`` and full Jacobian (``None`` if invalid)."""
        g = self._full(u)
        if g is None:
            return None
        R, J, dR = g
        return self.B.T @ R, self.B.T @ J @ self.B, self.B.T @ dR, J

    def _extra(self, u, J):
        """The added equation: its value and its gradient in ``(u, p)`` (``J`` is the full Jacobian)."""
        raise NotImplementedError

    def evaluate(self, u):
        """The restricted gait equations bordered by the added equation (NaN where ``Z`` is invalid)."""
        n = len(u)
        g = self._gait(u)
        if g is None:
            return np.full(n, np.nan), np.full((n, n), np.nan)
        F, Ju, dF, J = g
        value, row = self._extra(u, J)
        return np.append(F, value), np.vstack([np.hstack([Ju, dF[:, None]]), row])


class ParameterProblem(_InParameter):
    """A gait continued in the body parameter ``name`` at fixed apex speed ``dx0``.

    Unknowns ``(u, p)``: ``u`` the coordinates of ``Z`` in ``Fix(G)`` of
    ``symmetry`` (:func:`quadgait.branching.fixed_basis`), ``p`` the value of
    ``name``. Equations: the restricted gait equations at the body with that
    value, and ``dx - dx0 = 0``. :meth:`speed` is ``p``, so the options'
    ``speed_min``/``speed_max`` bound the parameter.
    """

    def __init__(self, params, name: str, symmetry: str, dx0: float, h: float = 1e-6):
        super().__init__(params, name, symmetry, h)
        self.dx0 = float(dx0)

    def _extra(self, u, J):
        row = np.zeros(len(u))
        row[0] = 1.0
        return u[0] - self.dx0, row


class JunctionProblem(_InParameter):
    """A junction (a zero of a pair-difference test function) followed in apex speed and ``name``.

    Unknowns ``(u, p)`` as in :class:`ParameterProblem`; equations: the
    restricted gait equations and the test function ``test`` (``"hind"``
    or ``"front"``, the determinant of that pair's difference block of the
    full Jacobian, :meth:`quadgait.branching.GaitProblem.test_functions`),
    divided by its scale at the start so the row is of order one.
    """

    def __init__(self, params, name: str, symmetry: str, test: str, h: float = 1e-6):
        super().__init__(params, name, symmetry, h)
        if test not in self.gait.blocks:
            allowed = list(self.gait.blocks)
            raise ValueError(f"test {test!r} is not defined on symmetry {symmetry!r}; allowed: {allowed}")
        self.test = test
        self.C = self.gait.blocks[test]
        self.scale = 1.0
        #: The junction's path ends where its apex speed leaves this interval.
        self.speed_range = (0.0, 10.5)

    def _test(self, J) -> float:
        """The scaled test function from the full Jacobian ``J``."""
        return float(np.linalg.det(self.C.T @ J @ self.C)) / self.scale

    def _tau(self, u):
        g = self._full(u, derivative=False)
        return np.nan if g is None else self._test(g[1])

    def set_scale(self, u):
        """Scale the test row at ``u`` (call once before continuing).

        The row is divided by 100 times the length of its gradient, so that
        the corrector's tolerance of 1e-10 locates the junction to about
        1e-8 in ``u``, well above the rounding noise of the determinant.
        """
        self.scale = 1.0
        grad = self._tau_gradient(u)
        self.scale = 100.0 * float(np.linalg.norm(grad)) or 1.0

    def stop(self, u, label, labels):
        dx = float(u[0])
        if not self.speed_range[0] <= dx <= self.speed_range[1]:
            return f"apex speed {dx:.3f} left {self.speed_range}"
        return None

    def _tau_gradient(self, u, tau0=None):
        """Forward differences of the test function (only the Newton matrix uses them)."""
        u = np.asarray(u, dtype=float)
        tau0 = self._tau(u) if tau0 is None else tau0
        grad = np.empty(len(u))
        for i in range(len(u)):
            e = np.zeros(len(u))
            e[i] = self.h
            grad[i] = (self._tau(u + e) - tau0) / self.h
        return grad

    def _extra(self, u, J):
        tau = self._test(J)
        return tau, self._tau_gradient(u, tau)


def _range_options(a: float, b: float, **kw) -> ContinuationOptions:
    lo, hi = min(a, b), max(a, b)
    base = {"step": 0.02, "step_max": 0.1, "max_points": 400, "detect_bp": False, "speed_min": lo, "speed_max": hi}
    base.update(kw)
    return ContinuationOptions(**base)


def continue_parameter(z, params, name: str, value: float, symmetry: str = "both", options=None):
    """Carry the gait ``z`` of body ``params`` over to the body with ``name = value``, at fixed apex speed.

    Parameters
    ----------
    z : array_like (22,)
        A gait of ``params`` (in ``Fix(G)`` of ``symmetry``).
    params : Params
    name : str
        The parameter to change (:data:`PARAMETERS`).
    value : float
        Its target value.
    symmetry : str
        The gait's symmetry group (:data:`quadgait.branching.SYMMETRIES`).
    options : ContinuationOptions, optional

    Returns
    -------
    (z_new, branch) : the gait at the target body (``None`` if the curve
    turned back before reaching ``value``: a fold in the parameter) and the
    homotopy :class:`quadgait.Branch` (its points are ``Z`` vectors; its
    ``coords[:, -1]`` the parameter values).
    """
    p = as_params(params)
    _check_name(name)
    value = float(value)
    start = float(getattr(p, name))
    lo, hi = PARAMETERS[name]
    if not (np.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"target {name} = {value!r} is outside the allowed range [{lo}, {hi}]")
    z = check_z(z)
    if value == start:
        return z.copy(), None
    prob = ParameterProblem(p, name, symmetry, z[0])
    u0 = prob.start(z)
    direction = np.zeros(len(u0))
    direction[-1] = np.sign(value - start)
    br = continuation(prob, u0, direction, options or _range_options(start, value))
    if abs(br.coords[-1, -1] - value) > 1e-12:
        return None, br
    return br.points[-1].copy(), br


def continue_junction(z, params, name: str, bounds, symmetry: str = "both", test: str = "hind", options=None):
    """Follow a junction of the gait families in the plane (apex speed, ``name``), both ways from ``params``.

    ``z`` is a junction (a zero of test function ``test`` on a branch of
    symmetry ``symmetry``, as stored in :attr:`quadgait.Atlas.junctions`).
    The junction is continued with :class:`JunctionProblem` from the body's
    own value of ``name`` down to ``bounds[0]`` and up to ``bounds[1]``.

    Returns
    -------
    dict
        ``"value"`` (n,) the parameter, ``"dx"`` (n,) the junction's apex
        speed, ``"z"`` (n, 22) the junction gaits, in order along the path
        (which need not be monotonic in the parameter: it can turn back),
        ``"residual"`` (n,) ``max |R|`` measured at each stored gait, and
        ``"reached"`` (the interval of the parameter covered).
    """
    p = as_params(params)
    _check_name(name)
    lo, hi = (float(b) for b in bounds)
    v0 = float(getattr(p, name))
    if not lo <= v0 <= hi:
        raise ValueError(f"bounds {bounds!r} must contain the body's own {name} = {v0}")
    prob = JunctionProblem(p, name, symmetry, test)
    u0 = prob.start(z)
    prob.set_scale(u0)
    pieces = []
    for sense, bound in ((-1.0, lo), (1.0, hi)):
        if bound == v0:
            continue
        direction = np.zeros(len(u0))
        direction[-1] = sense
        pieces.append(continuation(prob, u0, direction, options or _range_options(lo, hi)))
    # one curve in order: the first piece reversed, then the second without its (shared) start
    coords = pieces[0].coords[::-1]
    pts = pieces[0].points[::-1]
    if len(pieces) == 2:
        coords = np.vstack([coords, pieces[1].coords[1:]])
        pts = np.vstack([pts, pieces[1].points[1:]])
    res = np.array([np.abs(residual(w, prob.at(v))).max() for w, v in zip(pts, coords[:, -1], strict=True)])
    return {
        "value": coords[:, -1].copy(),
        "dx": pts[:, 0].copy(),
        "z": pts,
        "residual": res,
        "reached": (float(coords[:, -1].min()), float(coords[:, -1].max())),
    }


def junction_test(parent: str, child: str) -> tuple:
    """``(symmetry, test)`` with which a junction between families ``parent`` and ``child`` is followed.

    The test function is that of the pair exchange the child family breaks
    (``"hind"`` for ``H*`` off a bounding family or a gallop off ``F*``,
    ``"front"`` for ``F*`` off bounding or a gallop off ``H*``). Junction A
    (pronking to bounding) is the multiple point where the hind test
    vanishes too, so it is followed with that one.
    """
    from .branching import SYMMETRIES, symmetry_of_label

    ps, cs = symmetry_of_label(parent), symmetry_of_label(child)
    lost = set(SYMMETRIES[ps]) - set(SYMMETRIES[cs])
    if lost == {"H"}:
        return ps, "hind"
    if lost == {"F"}:
        return ps, "front"
    if parent == "PF":
        return ps, "hind"
    raise ValueError(f"no pair-exchange test follows the junction {parent}-{child}")


_PATH_KEYS = ("value", "dx", "z", "residual", "reached", "version")


def junction_path(name: str, parameter: str, bounds, params=None, cache: bool = True) -> dict:
    """The path of the atlas junction ``name`` (``"A"`` to ``"G"``) against a body parameter, cached.

    The junction is taken from :func:`quadgait.cached_atlas` of ``params``
    and followed with :func:`continue_junction` over ``bounds``. The result
    (same keys as :func:`continue_junction`) is kept in the cache folder
    next to the atlases, validated on load and rebuilt when the code that
    made it has changed (:func:`quadgait.atlas.build_id`).
    """
    from ._files import atomic_savez, cache_dir, load_npz
    from .atlas import build_id, cached_atlas, params_tag

    p = as_params(params)
    _check_name(parameter)
    lo, hi = (float(b) for b in bounds)
    atlas = cached_atlas(p)
    found = sorted((j for j in atlas.junctions if j.name == name), key=lambda j: j.kind != "switch")
    if not found:
        names = sorted({j.name for j in atlas.junctions if j.name})
        raise ValueError(f"no junction {name!r} in the atlas of {p}; it has {', '.join(names)}")
    j = found[0]
    path = cache_dir() / f"junction_{name}_{parameter}{lo:.6g}-{hi:.6g}_{params_tag(p)}.npz"
    version = build_id()
    if cache and path.exists():
        try:
            data = load_npz(path, "junction path")
            n = len(data["value"])
            ok = set(data) == set(_PATH_KEYS) and str(data["version"]) == version
            ok = ok and data["z"].shape == (n, 22) and data["dx"].shape == (n,) and data["residual"].shape == (n,)
            ok = ok and all(np.isfinite(data[k]).all() for k in ("value", "dx", "z", "residual"))
            ok = ok and float(data["residual"].max()) <= 1e-9
            if ok:
                out = {k: data[k] for k in ("value", "dx", "z", "residual")}
                out["reached"] = tuple(float(v) for v in data["reached"])
                return out
        except (ValueError, KeyError):
            pass  # corrupt or stale: recompute
    symmetry, test = junction_test(j.parent, j.child)
    out = continue_junction(j.z, p, parameter, (lo, hi), symmetry=symmetry, test=test)
    if cache:
        data = {k: np.asarray(out[k]) for k in ("value", "dx", "z", "residual", "reached")}
        data["version"] = np.array(version)
        atomic_savez(path, data)
    return out


def path_distance(path: dict, value: float, dx: float) -> float:
    """Distance from the point ``(value, dx)`` to a junction path (a polyline in the plane of parameter and speed)."""
    from .branching import polyline_distance

    return polyline_distance(np.array([value, dx], dtype=float), np.column_stack([path["value"], path["dx"]]))


#: The default morphology sweep: COM position at kr = 1, and stiffness ratio at lb = 0.5.
SWEEP_LB = (0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65)
SWEEP_KR = (0.5, 0.75, 1.0, 1.5, 2.0)


def sweep_bodies(lbs=SWEEP_LB, krs=SWEEP_KR, base=None) -> list:
    """The bodies of a morphology sweep: ``lb`` varied at the base's ``kr``, then ``kr`` at its ``lb`` (no repeats)."""
    b = as_params(base)
    return list(dict.fromkeys([_with(b, "lb", v) for v in lbs] + [_with(b, "kr", v) for v in krs]))


def _cached(p):
    from .atlas import cached_atlas

    return cached_atlas(p)


def morphology_sweep(bodies=None, jobs: int = 1, progress: bool = False) -> list:
    """The atlas of every body of a sweep (default :func:`sweep_bodies`), from the cache or built and cached.

    Bodies are built in ``jobs`` processes. Each atlas is kept by
    :func:`quadgait.cached_atlas`, so a second call only loads files.
    Returns the atlases in the order of ``bodies``.
    """
    bodies = sweep_bodies() if bodies is None else [as_params(b) for b in bodies]
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    from concurrent.futures import ProcessPoolExecutor
    from contextlib import nullcontext

    with ProcessPoolExecutor(max_workers=jobs) if jobs > 1 else nullcontext() as ex:
        it = ex.map(_cached, bodies) if ex is not None else map(_cached, bodies)
        if progress:
            from tqdm.auto import tqdm

            it = tqdm(it, total=len(bodies), desc="bodies", unit="atlas")
        return list(it)


def family_ranges(atlas, min_points: int = 2) -> dict:
    """``label -> (dx min, dx max, stable points, points)`` per family of ``atlas`` with at least ``min_points``."""
    out = {}
    for lab, pts in atlas.families.items():
        if len(pts) >= min_points:
            st = int(atlas.stable(lab).sum()) if atlas.multipliers else 0
            out[lab] = (float(pts[:, 0].min()), float(pts[:, 0].max()), st, len(pts))
    return out


__all__ = [
    "PARAMETERS",
    "SWEEP_KR",
    "SWEEP_LB",
    "family_ranges",
    "morphology_sweep",
    "sweep_bodies",
    "JunctionProblem",
    "ParameterProblem",
    "balanced_kr",
    "continue_junction",
    "continue_parameter",
    "is_balanced",
    "junction_path",
    "junction_test",
    "path_distance",
]
