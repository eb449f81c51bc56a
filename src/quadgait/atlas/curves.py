"""Bifurcation curves over the body: special points of the gait families followed in a body parameter.

An atlas locates its special points on one body: folds, branch points, and
where a Floquet multiplier crosses the unit circle. :func:`bifurcation_curves`
follows each of them as a curve through the plane (body parameter, apex
speed), by two-parameter continuation with the generic engine
(:func:`quadgait.engine.core.continuation`), both ways from the body's own
value of the parameter. Each curve point is a gait ``Z`` of its body that
solves two sets of equations, the restricted gait equations in ``Fix(G)``
of its family (:class:`quadgait.gaits.problems.GaitProblem`) and one
defining equation of the special point, in the unknowns ``(u, p)``:

=============  =================================================================================
kind           defining equation
=============  =================================================================================
``fold``       ``v[dx] / |v| = 0``, ``v`` the family's tangent at fixed body: the solution of the
               restricted Jacobian (its redundant ``y`` row removed) bordered by the tangent at the
               last accepted point (:class:`CurveProblem`). The zero set does not depend on the
               bordering row, only the scale of the equation does.
``pd``         ``Re(mu) + 1 = 0``, ``mu`` the non-trivial multiplier nearest to -1
               (:func:`quadgait.analysis.stability.map_jacobian`); it must stay real.
``stability``  ``|mu| - 1 = 0``, ``mu`` the non-trivial multiplier of a complex pair nearest to the
               unit circle (a torus); the pair must stay complex.
``bp``         the pair-difference test function of the branch point (``"hind"`` or ``"front"``,
               :class:`quadgait.gaits.problems.JunctionProblem`, as :func:`quadgait.gaits.bodies.continue_junction`).
=============  =================================================================================

The multipliers are the eigenvalues of the return map's Jacobian (12 x 12):
one is 1 on every gait (the family direction) and is left out. The
eigenvalue tests are of order one and smooth wherever the crossing
multiplier is simple, as it is at a period doubling or a torus; there the
determinant ``det(M + I)`` or a bialternate product would mix in every other
multiplier, whose products span many decades along a curve.

What is not followed, and why, is listed in :attr:`BifurcationCurves.skipped`:

- a multiplier through +1 is always at a fold or a branch point of its family
  (:mod:`quadgait.analysis.special` says which): its curve is that point's;
- a branch point of the symmetric test ``"sym"`` lies inside ``Fix(G)``,
  where the restricted equations are singular: a junction is followed from
  the pair test of its parent (the same point), a crossing of two families is
  not a codimension-one point of either;
- points of pronking, and junction A, exist only on balanced bodies
  (:func:`quadgait.model.params.is_balanced`): in ``lb`` they are followed along
  the balanced line (``balanced=True``: ``kr = (1 - lb) / lb`` at every
  ``lb``), in ``kr`` not at all; ``J``, ``k`` and ``omega2`` keep the balance;
- points at apex speed 0 (hopping in place), where every curve ends at once;
- a point that lies on the curve of one followed before it (:func:`on_curve`: two folds of one body that
  one fold curve joins).

A curve ends at the range's bounds, where its apex speed leaves
:data:`quadgait.gaits.bodies.JUNCTION_SPEEDS`, where the corrector fails (as a rule where two events of the
stride meet, and the equations change form: :attr:`BifurcationCurve.ends` names them), where its steps collapse
(:data:`CRAWL`), or after :data:`MAX_POINTS` points each way.

File format
-----------
:func:`save_curves` writes an ``.npz`` file (no pickles), read back with
:func:`load_curves`, which checks it:

- ``format`` ``"quadgait-curves"``, ``format_version`` (:data:`FORMAT_VERSION`),
  ``parameter``, ``balanced``, ``params``
  (the body's seven parameters in :class:`quadgait.Params` order)
  and ``version`` (:func:`quadgait.atlas.core.build_id`);
- ``kind``, ``family``, ``label``, ``test``, ``end_first``, ``end_last`` (one
  string per curve, in order: what was followed and why the curve ended at its
  first and at its last point) and ``special`` (the index of the point in
  ``atlas.special``);
- ``curve_0``, ``curve_1``, ... : one array per curve, shape ``(n, 25)``,
  columns ``[parameter, apex speed, residual, Z (22)]``: column 0 the
  parameter's value, column 1 the apex speed, column 2 the largest residual
  of the point's defining equations, then the gait; ``kr`` on the balanced
  line is ``(1 - lb) / lb`` of column 0;
- ``skipped_family``, ``skipped_kind``, ``skipped_label``, ``skipped_reason``: the points not followed.
"""

from __future__ import annotations

import dataclasses
import enum
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

import numpy as np

from .. import _interrupt
from .._checks import jobs as check_jobs
from .._files import atomic_savez, load_npz
from .._progress import counter
from ..analysis.special import Category, diagnose
from ..analysis.stability import map_jacobian, multipliers, nontrivial
from ..engine.core import EndReason, Kind, join_branches
from ..engine.corrector import correct
from ..engine.errors import ContinuationError
from ..gaits.bodies import JUNCTION_SPEEDS, from_own_value, range_options
from ..gaits.problems import GaitKind, JunctionProblem, _InParameter, check_parameter
from ..gaits.symmetry import polyline_distance, symmetry_of_label
from ..model.layout import DX, Y
from ..model.params import BODY_PARAMETERS, Params, balanced_kr
from ..stride.orbit import residual_and_jacobian
from .core import Atlas, build_id


class CurveKind(enum.StrEnum):
    """The kinds of special point :func:`bifurcation_curves` follows (equal to their strings:
    ``CurveKind.PD == "pd"``, as the API and the files spell them)."""

    FOLD = "fold"  #: A fold of the family.
    PD = "pd"  #: A multiplier through -1.
    BP = "bp"  #: A branch point where two families meet (a junction).
    STABILITY = "stability"  #: A complex pair through the unit circle (a torus).


#: The kinds of special point :func:`bifurcation_curves` follows, as strings.
CURVE_KINDS = tuple(k.value for k in CurveKind)
#: The format of a curves file (:func:`save_curves`); bumped when its layout changes.
FORMAT_VERSION = 1
#: Every stored curve point solves its defining equations to this (:attr:`BifurcationCurve.residual`).
CURVE_TOL = 1e-9
#: The columns of a curve's array in a file before the gait ``Z``.
COLUMNS = ("parameter", "dx", "residual")
_MAGIC = "quadgait-curves"


#: The gradient of a defining equation is computed again when the point has moved farther than this (in ``(u, p)``).
REUSE = 1e-2


class _ReusedGradient:
    """The added row of a bordered problem with its gradient by forward differences, computed once per step.

    The gradient (``len(u) + 1`` Jacobians) is the costly part of an
    evaluation; it enters only the Newton matrix, so the corrector keeps it
    while its iterates stay within :data:`REUSE` of where it was computed
    and still converges to the exact equations (linearly instead of
    quadratically). A non-finite value or gradient makes the whole row NaN:
    the corrector backs off.
    """

    _grad = None
    reuse = REUSE  #: Set to 0 to compute the gradient at every evaluation (as when a start is corrected).

    def value(self, J) -> float:
        raise NotImplementedError

    def _extra(self, u, J):
        n = len(u)
        tau0 = self.value(J)
        if self._grad is None or np.linalg.norm(u - self._grad[0]) > self.reuse:
            grad = np.empty(n)
            for i in range(n):
                e = np.zeros(n)
                e[i] = self.h
                grad[i] = (self.tau(u + e) - tau0) / self.h
            self._grad = (np.array(u, dtype=float), grad)
        grad = self._grad[1]
        if not (np.isfinite(tau0) and np.all(np.isfinite(grad))):
            return np.nan, np.zeros(n)
        return tau0, grad

    def reset(self):
        """Forget the kept gradient, and a fold's bordering row (before a new run: each way starts afresh)."""
        self._grad = None
        self.border = None


class CurveProblem(_ReusedGradient, _InParameter):
    """A special point of a gait family followed in a body parameter: the restricted gait equations plus one.

    Parameters
    ----------
    params : Params
        The body the curve starts on.
    name : str
        The body parameter (:data:`quadgait.model.params.BODY_PARAMETERS`).
    symmetry : str
        The family's symmetry group.
    kind : str
        ``"fold"``, ``"pd"`` or ``"stability"`` (module docstring); branch
        points use :class:`quadgait.gaits.problems.JunctionProblem`.
    balanced : bool
        With ``name = "lb"``: ``kr`` follows as ``(1 - lb) / lb``.
    """

    def __init__(self, params, name: str, symmetry: str, kind: str, balanced: bool = False, h: float = 1e-6):
        super().__init__(params, name, symmetry, h)
        self.kind = kind
        self.balanced = balanced
        self.border = None  # the fold's bordering row: the tangent at the last accepted point

    def at(self, value: float) -> Params:
        if self.balanced:
            return dataclasses.replace(self.params, lb=float(value), kr=balanced_kr(float(value)))
        return super().at(value)

    def value(self, J) -> float:
        """The defining equation's value from the full Jacobian ``J`` (22, 22) of the gait; NaN where it has none."""
        if not np.all(np.isfinite(J)):
            return np.nan
        try:
            return self._value(J)
        except np.linalg.LinAlgError:  # a singular event block: no return map there
            return np.nan

    def _value(self, J) -> float:
        if self.kind == CurveKind.FOLD:
            rows = np.delete(self.B.T @ J @ self.B, Y, axis=0)
            border = self.border if self.border is not None else np.linalg.svd(rows)[2][-1]
            rhs = np.zeros(len(border))
            rhs[-1] = 1.0
            v = np.linalg.solve(np.vstack([rows, border]), rhs)
            return float(v[DX] / np.linalg.norm(v))
        m = nontrivial(multipliers(map_jacobian(J)))
        if self.kind == CurveKind.PD:
            mu = m[int(np.argmin(np.abs(m + 1.0)))]
            return float(mu.real + 1.0) if abs(mu.imag) < 1e-8 else np.nan
        pair = m[m.imag > 1e-8]
        if not len(pair):
            return np.nan
        return float(np.abs(pair[int(np.argmin(np.abs(np.abs(pair) - 1.0)))]) - 1.0)

    def tau(self, u) -> float:
        """The defining equation (:meth:`value`) at ``(u, p)`` (NaN where the gait is invalid)."""
        g = self._full(u, derivative=False)
        return np.nan if g is None else self.value(g[1])

    def point_data(self, u, context=None):
        """At an accepted point: the fold's bordering row becomes the family's tangent there."""
        if self.kind == CurveKind.FOLD:
            g = self._full(u, derivative=False)
            if g is not None:
                rows = np.delete(self.B.T @ g[1] @ self.B, Y, axis=0)
                t = np.linalg.svd(rows)[2][-1]
                self.border = t if self.border is None or t @ self.border >= 0 else -t
        return None


class CurveJunctionProblem(_ReusedGradient, JunctionProblem):
    """:class:`quadgait.gaits.problems.JunctionProblem` with its gradient kept per step, and (``balanced``) in ``lb``
    along the balanced line (``kr = (1 - lb) / lb``)."""

    def __init__(self, params, name, symmetry, test, scale=1.0, balanced=False, h=1e-6):
        super().__init__(params, name, symmetry, test, scale, h)
        self.balanced = balanced

    def at(self, value: float) -> Params:
        if self.balanced:
            return dataclasses.replace(self.params, lb=float(value), kr=balanced_kr(float(value)))
        return super().at(value)

    def value(self, J) -> float:
        return self.gait.block_test(J, self.test) / self.scale

    def point_data(self, u, context=None):
        """Nothing is kept with a point of a junction curve (its test function has no state to carry)."""
        return None


@dataclasses.dataclass(frozen=True)
class Start:
    """A special point of an atlas to follow (:func:`starts`), or one that is not followed (its ``reason``)."""

    index: int  #: Its index in ``atlas.special``.
    family: str  #: The family it lies on.
    kind: str  #: One of :data:`CURVE_KINDS`.
    label: str  #: What it is, as shown (``"fold of BG at 4.192"``, ``"junction B (hind)"``).
    test: str  #: The test of a branch point (``"hind"``/``"front"``), the change of a multiplier (``"-1"``, ...).
    z: np.ndarray  #: The gait (22,) at the special point.
    reason: str = ""  #: Why it is not followed (empty if it is).


@dataclasses.dataclass(frozen=True)
class BifurcationCurve:
    """A special point followed through the plane (body parameter, apex speed) by :func:`bifurcation_curves`.

    Attributes
    ----------
    family, kind, label, test
        The special point followed (:class:`Start`); ``kind`` one of :data:`CURVE_KINDS`.
    special : int
        Its index in the atlas's ``special`` points (``-1`` if read from a file written without one).
    parameter : str
        The body parameter.
    balanced : bool
        Whether ``kr`` followed ``lb`` along the balanced line.
    value : ndarray (n,)
        The parameter's values, in order along the curve (which may turn back in the parameter).
    dx : ndarray (n,)
        The apex speeds.
    z : ndarray (n, 22)
        The gaits at the curve's points, each of its own body (:meth:`body`).
    residual : ndarray (n,)
        The largest residual of each point's defining equations (the gait equations at its body and the
        special point's equation), measured; at most :data:`CURVE_TOL`.
    ends : (str, str)
        Why the curve ended at its first point and at its last.
    """

    family: str
    kind: str
    label: str
    test: str
    special: int
    parameter: str
    balanced: bool
    value: np.ndarray
    dx: np.ndarray
    z: np.ndarray
    residual: np.ndarray
    ends: tuple

    @property
    def reached(self) -> tuple:
        """The interval of the parameter the curve covers."""
        return float(self.value.min()), float(self.value.max())

    def body(self, params: Params, i: int) -> Params:
        """The body of point ``i``, from the body ``params`` the curves started on."""
        v = float(self.value[i])
        if self.balanced:
            return dataclasses.replace(params, lb=v, kr=balanced_kr(v))
        return dataclasses.replace(params, **{self.parameter: v})

    def dx_at(self, value: float) -> np.ndarray:
        """The curve's apex speeds where it passes ``value`` of the parameter (linear between points; may be empty)."""
        v, d = self.value, self.dx
        out = []
        for i in range(len(v) - 1):
            if (v[i] - value) * (v[i + 1] - value) <= 0 and v[i] != v[i + 1]:
                s = (value - v[i]) / (v[i + 1] - v[i])
                out.append(d[i] + s * (d[i + 1] - d[i]))
        return np.unique(np.round(out, 12))


@dataclasses.dataclass(frozen=True)
class BifurcationCurves:
    """What :func:`bifurcation_curves` returns: the curves, and the special points it did not follow.

    Iterating over it, ``len`` and indexing go over :attr:`curves`.
    """

    parameter: str  #: The body parameter.
    balanced: bool  #: Whether ``kr`` followed ``lb`` along the balanced line.
    params: Params  #: The body the curves start on.
    curves: tuple  #: The :class:`BifurcationCurve` objects.
    skipped: tuple  #: The :class:`Start` points not followed, each with its ``reason``.
    #: What computed them (:func:`quadgait.atlas.core.build_id`): curves of another version of the algorithm may
    #: differ, as a shipped map of one does.
    version: str = dataclasses.field(default_factory=build_id)

    def __iter__(self):
        return iter(self.curves)

    def __len__(self):
        return len(self.curves)

    def __getitem__(self, i):
        return self.curves[i]

    def of(self, kind: str | None = None, family: str | None = None) -> list:
        """The curves of ``kind`` and/or ``family``."""
        return [c for c in self.curves if kind in (None, c.kind) and family in (None, c.family)]


#: Special points nearer than this to apex speed 0 are at hopping in place, where every curve ends at once.
AT_REST = 1e-3
_PAIR_TESTS = ("hind", "front")
#: Points of a curve each way from its start, at most.
MAX_POINTS = 150
#: The corrector's tolerance on ``max |F|`` by kind (1e-10 by default). The fold's equation, a component of a
#: tangent found by a linear solve, carries rounding noise of about 1e-10 itself: its points are corrected to
#: 5e-10, still below :data:`CURVE_TOL`.
TOLERANCE = {CurveKind.FOLD: 5e-10}
#: Newton steps allowed to correct a special point of the atlas onto its defining equations.
START_ITERATIONS = 30


def _bp_start(i: int, s, where: str) -> Start:
    """The branch point ``s`` of an atlas as a :class:`Start`: followed if it is a junction of a pair test."""
    cat = s.category
    name = s.note.split(",")[0].split(":")[0] if cat in (Category.JUNCTION, Category.MULTIPLE_POINT) else s.test
    start = Start(i, s.label, CurveKind.BP, f"{name} on {where} ({s.test})", s.test, s.z)
    if cat is Category.MULTIPLE_POINT:
        start = dataclasses.replace(start, label=f"junction A on {where} ({s.test})")
        return start if s.test == "hind" else dataclasses.replace(start, reason="junction A: followed by its hind test")
    if s.test not in _PAIR_TESTS:
        why = (
            "the families cross: not a codimension-one point of either"
            if cat is Category.CROSSING
            else "a branch point inside Fix(G), where the restricted equations are singular; the junction is "
            "followed by the pair test of the family it branches off"
        )
        return dataclasses.replace(start, reason=why)
    return start if cat is Category.JUNCTION else dataclasses.replace(start, reason=f"{cat}: {s.note}")


def _start_of(i: int, s) -> Start | None:
    """What the atlas's special point ``s`` (index ``i``) is to :func:`bifurcation_curves`, or ``None`` (an end)."""
    kind, cat, where = s.kind, s.category, f"{s.label} at {s.dx:.4f}"
    if kind is Kind.FOLD:
        return Start(i, s.label, CurveKind.FOLD, f"fold of {where}", "", s.z)
    if kind is Kind.BP:
        return _bp_start(i, s, where)
    if kind is not GaitKind.STABILITY:
        return None
    if s.test == "-1":
        start = Start(i, s.label, CurveKind.PD, f"period doubling of {where}", s.test, s.z)
    else:
        start = Start(i, s.label, CurveKind.STABILITY, f"{s.test} multiplier of {where}", s.test, s.z)
    if s.test == "+1":
        return dataclasses.replace(start, reason=f"a multiplier through +1 {cat}: its curve is that point's")
    if cat not in (Category.PERIOD_DOUBLING, Category.TORUS):
        return dataclasses.replace(start, reason=f"{cat}: {s.note}")
    return start


def starts(atlas, parameter: str, balanced: bool = False, kinds=CURVE_KINDS) -> list:
    """The special points of ``atlas`` of ``kinds`` that :func:`bifurcation_curves` follows in ``parameter``, and those
    it does not, each with its reason (:class:`Start`), in the order of ``atlas.special``."""
    out = []
    for i, s in enumerate(atlas.special):
        st = _start_of(i, s)
        if st is None or st.kind not in kinds:
            continue
        if abs(s.dx) < AT_REST and "+1" not in st.test:
            st = dataclasses.replace(st, reason="at apex speed 0 (hopping in place), where its curve ends at once")
        balanced_only = st.family == "PF" or st.label.startswith("junction A")
        if not st.reason and balanced_only and parameter in ("lb", "kr") and not balanced:
            st = dataclasses.replace(
                st, reason="exists on balanced bodies only: followed in lb along the balanced line (balanced=True)"
            )
        out.append(st)
    return out


def _problem(params, parameter: str, balanced: bool, st: Start):
    """The continuation problem of the curve of ``st`` and its starting coordinates."""
    sym = symmetry_of_label(st.family)
    if st.kind != CurveKind.BP:
        prob = CurveProblem(params, parameter, sym, st.kind, balanced)
        return prob, prob.start(st.z)
    first = CurveJunctionProblem(params, parameter, sym, st.test, balanced=balanced)
    u0 = first.start(st.z)
    scale = 100.0 * float(np.linalg.norm(first.tau_gradient(u0))) or 1.0  # as quadgait.gaits.problems.test_scale
    return CurveJunctionProblem(params, parameter, sym, st.test, scale, balanced), u0


#: A curve ends when its last :data:`CRAWL` ``[0]`` points together moved less than ``CRAWL[1]`` in ``Z``: the
#: corrector keeps failing there (two events of the stride meet, as a rule) and the steps have collapsed.
CRAWL = (20, 2e-3)


def _stop(points, labels):
    """End a curve where its apex speed leaves :data:`quadgait.gaits.bodies.JUNCTION_SPEEDS`, or where it crawls
    (:data:`CRAWL`)."""
    dx = float(points[-1][DX])
    if not JUNCTION_SPEEDS[0] <= dx <= JUNCTION_SPEEDS[1]:
        return f"apex speed {dx:.3f} left [{JUNCTION_SPEEDS[0]:g}, {JUNCTION_SPEEDS[1]:g}]"
    n, length = CRAWL
    if len(points) > n and np.linalg.norm(np.asarray(points[-1]) - np.asarray(points[-1 - n])) < length:
        cause = diagnose(points[-1])
        return f"the steps collapsed ({n} points within {length:g})" + (f" where {cause}" if cause else "")
    return None


def _why(branch) -> str:
    """Why ``branch`` ended, with the events that meet there when the corrector failed."""
    text = branch.end_reason
    if branch.end.reason is EndReason.STEP_MIN:
        cause = diagnose(branch.points[-1])
        text += f" where {cause}" if cause else "; no two events meet there"
    return text


def _measured(prob, path) -> np.ndarray:
    """The largest residual of each point's defining equations: the gait's at its body, and the special point's."""
    out = []
    for u, z in zip(path.coords, path.points, strict=True):
        R = residual_and_jacobian(z, prob.at(float(u[-1])))[0]
        out.append(max(float(np.abs(R).max()), abs(float(prob.tau(u)))))
    return np.array(out)


def curve_options(kind: str, lo: float, hi: float):
    """The continuation options of a curve of ``kind`` over ``[lo, hi]``: those of
    :func:`quadgait.gaits.bodies.range_options`, longer steps, at most :data:`MAX_POINTS` points each way, and the
    corrector's tolerance :data:`TOLERANCE` of the kind."""
    return range_options(lo, hi, step_max=0.3, max_points=MAX_POINTS, tol=TOLERANCE.get(kind, 1e-10))


def follow(params, parameter: str, balanced: bool, start: Start, bounds) -> BifurcationCurve:
    """The curve of the special point ``start`` in ``parameter`` over ``bounds``, both ways from the body's own value.

    Raises
    ------
    ContinuationError
        If the special point cannot be corrected onto its defining equations.
    """
    v0 = float(getattr(params, parameter))
    lo, hi = bounds
    prob, u0 = _problem(params, parameter, balanced, start)
    opts = curve_options(start.kind, lo, hi)
    prob.reuse = 0.0  # full Newton steps: the atlas locates its points to about 1e-8 only
    fixed = np.zeros(len(u0))
    fixed[-1] = 1.0  # corrected at the body's own value of the parameter
    c = correct(prob.evaluate, u0, fixed, opts.tol, START_ITERATIONS)
    prob.reuse = REUSE
    if not c.converged:
        raise ContinuationError(
            f"the special point does not solve its equations (max|R| = {c.residual:.1e}, {c.reason})"
        )
    u0 = c.u
    pieces = from_own_value(prob, u0, v0, (lo, hi), opts, _stop, prob.reset)
    if len(pieces) == 2:
        path, ends = join_branches(*pieces), (_why(pieces[0]), _why(pieces[1]))
    else:  # the range ends at the body's own value: the curve starts there
        path, ends = pieces[0], ("the body's own value, an end of the range", _why(pieces[0]))
    res = _measured(prob, path)
    keep = res <= CURVE_TOL  # every stored point solves its equations (the corrector's tolerance is 1e-10)
    return BifurcationCurve(
        start.family,
        start.kind,
        start.label,
        start.test,
        start.index,
        parameter,
        balanced,
        path.coords[keep, -1].copy(),
        path.points[keep, DX].copy(),
        path.points[keep].copy(),
        res[keep],
        ends,
    )


def _follow_or_skip(params, parameter, balanced, start, bounds):
    """:func:`follow`, or ``start`` with the reason it could not be followed."""
    try:
        return follow(params, parameter, balanced, start, bounds)
    except (ContinuationError, np.linalg.LinAlgError) as exc:
        return dataclasses.replace(start, reason=f"not followed: {exc}")


def check_curve_arguments(atlas, parameter, start, stop, kinds, balanced=False) -> tuple:
    """``(parameter, (start, stop), kinds)`` checked for :func:`bifurcation_curves` (``ValueError``, one line)."""
    if not isinstance(atlas, Atlas):
        raise ValueError(f"atlas must be a quadgait.Atlas, got {type(atlas).__name__}")
    if not isinstance(parameter, str):
        raise ValueError(f"parameter must be a string, one of {', '.join(BODY_PARAMETERS)}")
    check_parameter(parameter)
    if isinstance(kinds, str) or not all(isinstance(k, str) for k in kinds) or not len(kinds):
        raise ValueError(f"kinds must be a non-empty sequence of {', '.join(CURVE_KINDS)}, got {kinds!r}")
    bad = [k for k in kinds if k not in CURVE_KINDS]
    if bad:
        raise ValueError(f"unknown kind {bad[0]!r} of special point; allowed: {', '.join(CURVE_KINDS)}")
    try:
        lo, hi = float(start), float(stop)
    except (TypeError, ValueError):
        raise ValueError(f"start and stop must be numbers, got {start!r} and {stop!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
        raise ValueError(f"the range of {parameter} must have start < stop (finite), got {lo:g}:{hi:g}")
    a, b = BODY_PARAMETERS[parameter]
    if lo < a or hi > b:
        raise ValueError(f"the range {lo:g}:{hi:g} of {parameter} leaves its allowed range [{a:g}, {b:g}]")
    v0 = float(getattr(atlas.params, parameter))
    if not lo <= v0 <= hi:
        raise ValueError(
            f"the range {lo:g}:{hi:g} must contain the atlas's own {parameter} = {v0:g} (curves start there)"
        )
    if balanced and parameter != "lb":
        raise ValueError(f"balanced=True follows lb along the balanced line; got parameter {parameter!r}")
    if balanced and abs(atlas.params.kr - balanced_kr(atlas.params.lb)) > 1e-12:
        raise ValueError("balanced=True needs an atlas of a balanced body (kr = (1 - lb) / lb)")
    return parameter, (lo, hi), tuple(dict.fromkeys(kinds))


def _spread(todo: list) -> list:
    """``todo`` with the points of one kind and family apart: the first of each group, then the second, ...; so
    that the curve of one is finished before the next is started, which may lie on it (:func:`on_curve`)."""
    seen = {}
    rank = []
    for s in todo:
        key = (s.kind, s.family, s.test)
        rank.append(seen.get(key, 0))
        seen[key] = rank[-1] + 1
    return [s for _, _, s in sorted(zip(rank, range(len(todo)), todo, strict=True), key=lambda t: t[:2])]


def bifurcation_curves(
    atlas, parameter: str, start: float, stop: float, kinds=CURVE_KINDS, *, balanced=False, jobs=1, progress=False
) -> BifurcationCurves:
    """Follow the special points of ``atlas`` in the body parameter ``parameter`` from ``start`` to ``stop``.

    Parameters
    ----------
    atlas : Atlas
        The atlas whose special points start the curves (``atlas.special``), e.g. :func:`quadgait.build_atlas`'s.
    parameter : str
        ``"J"``, ``"lb"``, ``"kr"``, ``"k"`` or ``"omega2"``.
    start, stop : float
        The range of the parameter, ``start < stop``; it must contain the atlas's own value, where every curve
        starts and from where it is followed both ways.
    kinds : sequence of str
        Which special points: ``"fold"``, ``"pd"`` (a multiplier through -1), ``"bp"`` (branch points where
        two families meet) and ``"stability"`` (a complex pair through the unit circle; a real multiplier
        crosses at folds, branch points and period doublings, whose curves these are).
    balanced : bool
        With ``parameter = "lb"``: follow along the balanced line, ``kr = (1 - lb) / lb``, where the
        points of pronking and junction A exist (off it they do not, and they are skipped).
    jobs : int
        Processes to follow the curves in (one curve per task).
    progress : bool
        A progress bar over the curves.

    Returns
    -------
    BifurcationCurves
        The curves (:class:`BifurcationCurve`, in the order of ``atlas.special``) and the points not
        followed, each with its reason.

    Raises
    ------
    ValueError
        On a bad argument, in one line, before any work.
    """
    parameter, bounds, kinds = check_curve_arguments(atlas, parameter, start, stop, kinds, balanced)
    jobs = check_jobs(jobs)
    found = starts(atlas, parameter, bool(balanced), kinds)
    todo = _spread([s for s in found if not s.reason])
    args = [(atlas.params, parameter, bool(balanced), s, bounds) for s in todo]
    bar = counter(progress, total=len(todo), desc=f"curves in {parameter}", unit="curve")
    try:
        results = _run(args, jobs, bar)
    finally:
        bar.close()
    curves = sorted((r for r in results if isinstance(r, BifurcationCurve)), key=lambda c: c.special)
    skipped = [s for s in found if s.reason] + [r for r in results if isinstance(r, Start)]
    skipped.sort(key=lambda s: s.index)
    return BifurcationCurves(parameter, bool(balanced), atlas.params, tuple(curves), tuple(skipped))


#: A special point within this distance (in the plane of parameter and ``Z``) of a finished curve of its kind
#: and family lies on that curve: it is not followed again (two folds of one body joined by their curve).
ON_CURVE = 5e-3


def on_curve(start: Start, v0: float, curves) -> BifurcationCurve | None:
    """The curve among ``curves`` that passes through ``start`` (at the parameter's value ``v0``), or ``None``."""
    p = np.append(v0, start.z)
    for c in curves:
        if isinstance(c, BifurcationCurve) and (c.kind, c.family, c.test) == (start.kind, start.family, start.test):
            if polyline_distance(p, np.column_stack([c.value, c.z])) < ON_CURVE:
                return c
    return None


def _run(args, jobs: int, bar) -> list:
    """:func:`_follow_or_skip` of every argument tuple, in order, in ``jobs`` processes; a start that lies on a
    curve already finished (:func:`on_curve`) is not followed again but returned with that reason.

    A start waits until the curves of its kind and family before it have finished, so the result does not
    depend on the number of processes or on which curve finishes first.
    """
    out = [None] * len(args)
    queue = list(range(len(args)))
    group = [(a[3].kind, a[3].family, a[3].test) for a in args]

    def next_task(busy=()):
        for k in list(queue):
            if group[k] in busy:
                continue
            queue.remove(k)
            params, parameter, _, start, _ = args[k]
            c = on_curve(start, float(getattr(params, parameter)), out)
            if c is None:
                return k
            out[k] = dataclasses.replace(start, reason=f"on the curve of the {c.label}")
            bar.update()
        return None

    if jobs == 1:
        while (k := next_task()) is not None:
            out[k] = _follow_or_skip(*args[k])
            _interrupt.check()
            bar.update()
        return out
    ex = ProcessPoolExecutor(max_workers=jobs, initializer=_interrupt.ignore_in_worker)
    running = {}
    try:
        while True:
            while len(running) < jobs and (k := next_task({group[i] for i in running.values()})) is not None:
                running[ex.submit(_follow_or_skip, *args[k])] = k
            if not running:
                return out
            finished, _ = wait(running, timeout=0.2, return_when=FIRST_COMPLETED)
            _interrupt.check()  # Ctrl-C under the command line's deferred handler
            for f in finished:
                out[running.pop(f)] = f.result()
                bar.update()
    finally:
        if running:  # interrupted or failed: the curves in flight are not waited for
            for proc in list((getattr(ex, "_processes", None) or {}).values()):
                proc.terminate()
        ex.shutdown(wait=True, cancel_futures=True)


_STRINGS = ("kind", "family", "label", "test", "end_first", "end_last")
_SKIPPED = ("family", "kind", "label", "reason")


def save_curves(curves: BifurcationCurves, path):
    """Write ``curves`` to the ``.npz`` file ``path`` atomically (module docstring: the format).

    Returns
    -------
    pathlib.Path
    """
    if not isinstance(curves, BifurcationCurves):
        raise ValueError(f"curves must be a BifurcationCurves, got {type(curves).__name__}")
    cs = curves.curves
    data = {
        "format": np.array(_MAGIC),
        "format_version": np.array(FORMAT_VERSION),
        "version": np.array(curves.version),
        "parameter": np.array(curves.parameter),
        "balanced": np.array(curves.balanced),
        "params": np.array([getattr(curves.params, f.name) for f in dataclasses.fields(Params)], dtype=float),
        "special": np.array([c.special for c in cs], dtype=int),
    }
    for key in _STRINGS:
        data[key] = np.array([_field(c, key) for c in cs], dtype=str).reshape(len(cs))
    for i, c in enumerate(cs):
        data[f"curve_{i}"] = np.column_stack([c.value, c.dx, c.residual, c.z])
    for key in _SKIPPED:
        data[f"skipped_{key}"] = np.array([getattr(s, key) for s in curves.skipped], dtype=str).reshape(-1)
    return atomic_savez(path, data)


def _field(c: BifurcationCurve, key: str) -> str:
    if key == "end_first":
        return c.ends[0]
    if key == "end_last":
        return c.ends[1]
    return getattr(c, key)


def _text(d: dict, key: str, path) -> str:
    a = d.get(key)
    if a is None or a.shape != () or a.dtype.kind != "U":
        raise ValueError(f"{path}: not a quadgait curves file (no {key!r} string)")
    return str(a)


def load_curves(path) -> BifurcationCurves:
    """Read a file written by :func:`save_curves`, checked: a file of another kind, of another format version or
    with an inconsistent or damaged array is refused (``ValueError``, one line naming the file)."""
    d = load_npz(path, "curves file")
    if d.get("format") is None or d["format"].shape != () or str(d["format"]) != _MAGIC:
        raise ValueError(f"{path}: not a quadgait curves file (no format key {_MAGIC!r})")
    version = d.get("format_version")
    if version is None or version.shape != () or int(version) != FORMAT_VERSION:
        raise ValueError(f"{path}: curves file format {version!r} is not {FORMAT_VERSION}")
    parameter = _text(d, "parameter", path)
    if parameter not in BODY_PARAMETERS:
        raise ValueError(f"{path}: unknown parameter {parameter!r}")
    pv = d.get("params")
    try:
        if pv is None or pv.shape != (len(dataclasses.fields(Params)),) or pv.dtype.kind != "f":
            raise ValueError("params must hold the 7 model parameters as numbers")
        params = Params(*[float(v) for v in pv])
    except ValueError as exc:
        raise ValueError(f"{path}: the body is not readable ({exc})") from None
    strings = {k: d.get(k) for k in _STRINGS}
    m = len(strings["kind"]) if strings["kind"] is not None else -1
    if any(a is None or a.dtype.kind != "U" or a.shape != (m,) for a in strings.values()):
        raise ValueError(f"{path}: the curves' names are missing or not one string per curve")
    special = d.get("special")
    if special is None or special.shape != (m,) or special.dtype.kind not in "iu":
        raise ValueError(f"{path}: 'special' must hold one integer per curve")
    balanced = bool(d.get("balanced", np.array(False)))
    curves = [_curve(d, i, path, strings, int(special[i]), parameter, balanced) for i in range(m)]
    if any(k.startswith("curve_") and k not in {f"curve_{i}" for i in range(m)} for k in d):
        raise ValueError(f"{path}: more curve arrays than named curves")
    skipped = _skipped(d, path)
    return BifurcationCurves(parameter, balanced, params, tuple(curves), skipped, _text(d, "version", path))


def _curve(d, i, path, strings, special, parameter, balanced) -> BifurcationCurve:
    a = d.get(f"curve_{i}")
    width = len(COLUMNS) + 22
    if a is None or a.ndim != 2 or a.shape[1] != width or not len(a) or a.dtype.kind != "f":
        raise ValueError(f"{path}: curve_{i} must be a float array of shape (n, {width}) with n >= 1")
    if not np.all(np.isfinite(a)) or np.any(a[:, 2] > CURVE_TOL) or np.any(a[:, 1] != a[:, 3 + DX]):
        raise ValueError(f"{path}: curve_{i} is damaged (a non-finite value, a residual above 1e-9 or a wrong speed)")
    kind = str(strings["kind"][i])
    if kind not in CURVE_KINDS:
        raise ValueError(f"{path}: curve_{i} has unknown kind {kind!r}")
    s = {k: str(strings[k][i]) for k in _STRINGS}
    ends = (s["end_first"], s["end_last"])
    return BifurcationCurve(
        s["family"],
        kind,
        s["label"],
        s["test"],
        special,
        parameter,
        balanced,
        a[:, 0],
        a[:, 1],
        a[:, 3:],
        a[:, 2],
        ends,
    )


def _skipped(d, path) -> tuple:
    cols = [d.get(f"skipped_{k}") for k in _SKIPPED]
    if any(c is None or c.ndim != 1 or c.dtype.kind not in "U" or len(c) != len(cols[0]) for c in cols):
        raise ValueError(f"{path}: the skipped points are missing or damaged")
    return tuple(Start(-1, f, k, lab, "", np.full(22, np.nan), r) for f, k, lab, r in zip(*cols, strict=True))


__all__ = [
    "AT_REST",
    "BifurcationCurve",
    "BifurcationCurves",
    "COLUMNS",
    "CRAWL",
    "CURVE_KINDS",
    "CURVE_TOL",
    "CurveKind",
    "CurveJunctionProblem",
    "CurveProblem",
    "FORMAT_VERSION",
    "MAX_POINTS",
    "ON_CURVE",
    "REUSE",
    "START_ITERATIONS",
    "Start",
    "TOLERANCE",
    "bifurcation_curves",
    "check_curve_arguments",
    "curve_options",
    "follow",
    "load_curves",
    "on_curve",
    "save_curves",
    "starts",
]
