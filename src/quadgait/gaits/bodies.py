"""Other bodies: a gait carried to another body, and a junction followed in two parameters.

The default body is fore-aft balanced (:func:`quadgait.model.params.is_balanced`):
only there can the quadruped hop in place without pitching, and only there
does the pronking family exist. Gaits of other bodies are reached from a
balanced one by continuation in a body parameter at fixed apex speed
(:func:`continue_parameter`, with :class:`quadgait.gaits.problems.ParameterProblem`);
a junction of two families is followed through the plane (apex speed, body
parameter) by :func:`continue_junction` (two-parameter continuation, with
:class:`quadgait.gaits.problems.JunctionProblem`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine.core import Branch, ContinuationOptions, continuation, join_branches
from ..engine.errors import ContinuationError
from ..model.layout import DX, check_z
from ..model.params import BODY_PARAMETERS, as_params
from ..stride.orbit import residual
from .problems import GAIT_SPEEDS, JunctionProblem, ParameterProblem, check_parameter, test_scale
from .symmetry import SYMMETRIES, polyline_distance, symmetry_of_label

#: The junction's path ends where its apex speed leaves this interval (at rest, or above the gaits' speeds).
JUNCTION_SPEEDS = (0.0, GAIT_SPEEDS[1])


def range_options(a: float, b: float, **kw) -> ContinuationOptions:
    """Options for a continuation in a body parameter between ``a`` and ``b`` (no branch-point detection)."""
    lo, hi = min(a, b), max(a, b)
    base = {"step": 0.02, "step_max": 0.1, "max_points": 400, "detect_bp": False, "p_min": lo, "p_max": hi}
    base.update(kw)
    return ContinuationOptions(**base)


@dataclass
class ParameterPath:
    """A gait carried to another body by :func:`continue_parameter`.

    Attributes
    ----------
    z : ndarray (22,)
        The gait of the target body.
    name : str
        The body parameter that was changed.
    value : float
        Its target value.
    branch : Branch or None
        The homotopy branch (its points are ``Z`` vectors, its
        ``coords[:, -1]`` the parameter values); ``None`` if the target is
        the start.
    """

    z: np.ndarray
    name: str
    value: float
    branch: Branch | None


def continue_parameter(z, params, name: str, value: float, symmetry: str = "both", options=None) -> ParameterPath:
    """Carry the gait ``z`` of body ``params`` over to the body with ``name = value``, at fixed apex speed.

    Parameters
    ----------
    z : array_like (22,)
        A gait of ``params`` (in ``Fix(G)`` of ``symmetry``).
    params : Params
    name : str
        The parameter to change (:data:`quadgait.model.params.BODY_PARAMETERS`).
    value : float
        Its target value.
    symmetry : str
        The gait's symmetry group (:data:`quadgait.gaits.symmetry.SYMMETRIES`).
    options : ContinuationOptions, optional

    Returns
    -------
    ParameterPath

    Raises
    ------
    ContinuationError
        If the curve turns back before reaching ``value`` (a fold in the
        parameter: at that speed the gait does not exist on the target
        body); the error's ``branch`` is the homotopy branch as far as it went.
    """
    p = as_params(params)
    check_parameter(name)
    value = float(value)
    start = float(getattr(p, name))
    lo, hi = BODY_PARAMETERS[name]
    if not (np.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"target {name} = {value!r} is outside the allowed range [{lo}, {hi}]")
    z = check_z(z)
    if value == start:
        return ParameterPath(z.copy(), name, value, None)
    prob = ParameterProblem(p, name, symmetry, z[DX])
    u0 = prob.start(z)
    direction = np.zeros(len(u0))
    direction[-1] = np.sign(value - start)
    br = continuation(prob, u0, direction, options or range_options(start, value, stop_at_fold=True, step_max=0.25))
    reached = br.coords[-1, -1]
    if abs(reached - value) > 1e-12:
        low, high = br.coords[:, -1].min(), br.coords[:, -1].max()
        raise ContinuationError(
            f"the gait at apex speed {z[DX]:.4f} could not be carried to {name} = {value:g}: "
            f"the curve turns back (it covers {name} in [{low:.4g}, {high:.4g}])",
            branch=br,
        )
    return ParameterPath(br.points[-1].copy(), name, value, br)


@dataclass
class JunctionPath:
    """A junction followed through the plane (body parameter, apex speed) by :func:`continue_junction`.

    Attributes
    ----------
    parameter : str
        The body parameter.
    value : ndarray (n,)
        Its values along the path.
    dx : ndarray (n,)
        The junction's apex speed there.
    z : ndarray (n, 22)
        The junction gaits, in order along the path (which need not be
        monotonic in the parameter: it can turn back).
    residual : ndarray (n,)
        ``max |R|`` measured at each stored gait, at its own body.
    reached : (float, float)
        The interval of the parameter covered.
    """

    parameter: str
    value: np.ndarray
    dx: np.ndarray
    z: np.ndarray
    residual: np.ndarray
    reached: tuple

    def distance(self, value: float, dx: float) -> float:
        """Distance from the point ``(value, dx)`` to the path (a polyline in the plane of parameter and speed)."""
        return polyline_distance(np.array([value, dx], dtype=float), np.column_stack([self.value, self.dx]))


def _junction_stop(points, labels):
    """End a junction path where its apex speed leaves :data:`JUNCTION_SPEEDS`."""
    dx = float(points[-1][DX])
    if not JUNCTION_SPEEDS[0] <= dx <= JUNCTION_SPEEDS[1]:
        return f"apex speed {dx:.3f} left {JUNCTION_SPEEDS}"
    return None


def continue_junction(z, params, name: str, bounds, symmetry: str = "both", test: str = "hind", options=None):
    """Follow a junction of the gait families in the plane (apex speed, ``name``), both ways from ``params``.

    ``z`` is a junction (a zero of test function ``test`` on a branch of
    symmetry ``symmetry``, as stored in ``Atlas.junctions``).
    The junction is continued with :class:`quadgait.gaits.problems.JunctionProblem`
    from the body's own value of ``name`` down to ``bounds[0]`` and up to
    ``bounds[1]``.

    Returns
    -------
    JunctionPath
    """
    p = as_params(params)
    check_parameter(name)
    lo, hi = (float(b) for b in bounds)
    v0 = float(getattr(p, name))
    if not lo <= v0 <= hi:
        raise ValueError(f"bounds {bounds!r} must contain the body's own {name} = {v0}")
    u0 = JunctionProblem(p, name, symmetry, test).start(z)
    prob = JunctionProblem(p, name, symmetry, test, scale=test_scale(p, name, symmetry, test, u0))
    pieces = from_own_value(prob, u0, v0, (lo, hi), options or range_options(lo, hi), _junction_stop)
    path = join_branches(*pieces)
    values = path.coords[:, -1].copy()
    res = np.array([np.abs(residual(w, prob.at(v))).max() for w, v in zip(path.points, values, strict=True)])
    reached = (float(values.min()), float(values.max()))
    return JunctionPath(name, values, path.points[:, DX].copy(), path.points, res, reached)


def from_own_value(prob, u0, v0: float, bounds, options, stop=None, before=None) -> list:
    """The branches of a problem in ``(u, p)`` from ``u0`` (at the body's own value ``v0`` of ``p``) down to
    ``bounds[0]`` and up to ``bounds[1]``, in that order; a bound equal to ``v0`` has none. ``before()`` is called
    before each run (to reset what a problem keeps between its evaluations)."""
    pieces = []
    for sense, bound in ((-1.0, bounds[0]), (1.0, bounds[1])):
        if bound == v0:
            continue
        direction = np.zeros(len(u0))
        direction[-1] = sense
        if before is not None:
            before()
        pieces.append(continuation(prob, u0, direction, options, stop=stop))
    return pieces


def junction_slope(z, params, name: str, symmetry: str = "both", test: str = "hind") -> float:
    """How fast a junction's apex speed moves with the body parameter ``name``: ``d(dx)/d(name)`` at ``params``.

    The slope of the junction's path (:func:`continue_junction`) at its
    start, from the tangent of :class:`quadgait.gaits.problems.JunctionProblem`
    there: one Jacobian, no continuation. ``z``, ``symmetry`` and ``test``
    as for :func:`continue_junction`.
    """
    p = as_params(params)
    check_parameter(name)
    u0 = JunctionProblem(p, name, symmetry, test).start(z)
    prob = JunctionProblem(p, name, symmetry, test, scale=test_scale(p, name, symmetry, test, u0))
    _, J = prob.evaluate(u0)
    t = prob.tangent(u0, J)
    if abs(t[-1]) < 1e-12:
        raise ContinuationError(f"the junction's path turns in {name} here (its slope is infinite)")
    return float(t[DX] / t[-1])


def junction_test(parent: str, child: str) -> tuple:
    """``(symmetry, test)`` with which a junction between families ``parent`` and ``child`` is followed.

    The test function is that of the pair exchange the child family breaks
    (``"hind"`` for ``H*`` off a bounding family or a gallop off ``F*``,
    ``"front"`` for ``F*`` off bounding or a gallop off ``H*``). Junction A
    (pronking to bounding) is the multiple point where the hind test
    vanishes too, so it is followed with that one.
    """
    ps, cs = symmetry_of_label(parent), symmetry_of_label(child)
    lost = set(SYMMETRIES[ps]) - set(SYMMETRIES[cs])
    if lost == {"H"}:
        return ps, "hind"
    if lost == {"F"}:
        return ps, "front"
    if parent == "PF":
        return ps, "hind"
    raise ValueError(f"no pair-exchange test follows the junction {parent}-{child}")


__all__ = [
    "JUNCTION_SPEEDS",
    "JunctionPath",
    "ParameterPath",
    "continue_junction",
    "continue_parameter",
    "from_own_value",
    "junction_slope",
    "junction_test",
    "range_options",
]
