"""Floquet multipliers of a gait: the linearised apex-to-apex return map.

The return map takes the state at one apex (the Poincare section ``dy = 0``,
crossed from above) to the state at the next, with the touchdowns and
lift-offs found from the motion: a touchdown when a swinging foot reaches
the ground, a lift-off when a stance leg is back at rest length (its foot at
ground height, spring force zero), the next apex when ``dy`` returns to 0.
Those are exactly the event conditions ``R[13:22]`` of the periodic-orbit
problem, so at a gait the map's Jacobian follows from the exact Jacobian of
:func:`quadgait.jacobian`:

with ``Z = (s0, tau)`` (13 apex states, 9 event times and ``T``) and

``J = [[A - I, B], [C, D]]``, ``A = ds(T)/ds0``, ``B = ds(T)/dtau``,
``C = dE/ds0``, ``D = dE/dtau`` (``E`` the 9 event conditions),

the implicit-function theorem gives ``dtau/ds0 = -D^{-1} C`` and the map's
Jacobian ``M = A - B D^{-1} C``. The Jacobian already contains the
variational equations, the jump of the sensitivities at every touchdown and
the derivatives with respect to the event times, so eliminating the event
times is the saltation-matrix construction written in one step. Restricted
to the section (the ``dy`` row and column removed), ``M`` is 12 x 12 and its
eigenvalues are the multipliers. One of them is 1: the direction along the
family (energy is conserved, so a perturbation of energy neither grows nor
decays).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace

import numpy as np

from ..engine.core import Kind, SpecialPoint
from ..engine.corrector import correct, secant_search
from ..engine.errors import ContinuationError
from ..gaits.families import check_residual, classify
from ..gaits.problems import GaitKind, GaitProblem, gait_options
from ..model.layout import APEX, DPHI, DX, DY, PERIOD, PHI, ZIDX, Y, check_z
from ..model.params import as_params
from ..stride.eventdriven import replay
from ..stride.orbit import residual, residual_and_jacobian

#: Apex-state entries of ``Z`` on the section (all but ``dy``, which is 0 there).
SECTION = tuple(i for i in range(APEX.stop) if i != DY)
_S0 = list(range(APEX.stop))
_TAU = list(range(APEX.stop, PERIOD + 1))


class ChangeKind(enum.StrEnum):
    """Kinds of stability change (:attr:`StabilityChange.kind`; equal to their strings, ``ChangeKind.PLUS == "+1"``)."""

    PLUS = "+1"  #: A real multiplier through +1 (as at a branch point or a fold).
    MINUS = "-1"  #: A real multiplier through -1 (period doubling).
    COMPLEX = "complex"  #: A complex pair through the unit circle (torus).


#: The values of :class:`ChangeKind` (a real multiplier through +1 or -1, or a complex pair).
CHANGE_KINDS = tuple(k.value for k in ChangeKind)


def return_map_jacobian(z, params=None) -> np.ndarray:
    """Jacobian (12, 12) of the apex-to-apex return map on the section, at the gait ``z``.

    Rows and columns in the order of :data:`SECTION` (``dx, y, phi, dphi``
    and the four legs' angles and rates).
    """
    z = check_z(z)
    R, J = residual_and_jacobian(z, as_params(params))
    check_residual(R)  # the map's fixed point is a gait: elsewhere its linearisation means nothing
    return map_jacobian(J)


def map_jacobian(J) -> np.ndarray:
    """The return-map Jacobian on the section from the full Jacobian (22, 22) of the gait equations."""
    A = J[APEX][:, _S0] + np.eye(APEX.stop)
    B = J[APEX][:, _TAU]
    C = J[APEX.stop :][:, _S0]
    D = J[APEX.stop :][:, _TAU]
    M = A - B @ np.linalg.solve(D, C)
    idx = list(SECTION)
    return M[np.ix_(idx, idx)]


def floquet(z, params=None) -> np.ndarray:
    """Floquet multipliers of the gait ``z`` (complex, shape (12,), sorted by decreasing modulus).

    One multiplier is 1 up to rounding (the family direction); the gait is
    stable if all others lie inside the unit circle (:func:`quadgait.analysis.stability.is_stable`).
    """
    return multipliers(return_map_jacobian(z, params))


def floquet_many(points, params=None, jacobians=None) -> np.ndarray:
    """:func:`floquet` of every gait in ``points``, shape (n, 12).

    ``jacobians``: the full Jacobians at those points if they are known
    already (a continuation of gaits keeps them, ``Branch.data``), which
    saves computing them again; the result is the same.
    """
    if jacobians is None:
        return np.array([floquet(z, params) for z in points]).reshape(-1, 12)
    return np.array([multipliers(map_jacobian(J)) for J in jacobians]).reshape(-1, 12)


def multipliers(M) -> np.ndarray:
    """Eigenvalues of a return-map Jacobian, sorted by decreasing modulus."""
    mult = np.linalg.eigvals(M)
    return mult[np.argsort(-np.abs(mult), kind="stable")]


def nontrivial(multipliers) -> np.ndarray:
    """The multipliers without the one closest to 1 (the family direction)."""
    m = np.asarray(multipliers)
    return np.delete(m, int(np.argmin(np.abs(m - 1.0))))


def is_stable(multipliers, tol: float = 1e-9) -> bool:
    """Whether all non-trivial multipliers lie strictly inside the unit circle (by ``tol``)."""
    return bool(np.all(np.abs(nontrivial(multipliers)) < 1.0 - tol))


def _on_section(z, state):
    """``z`` with its section coordinates replaced by ``state`` (the gait's own if ``None``) and ``dy = 0``."""
    z = check_z(z).copy()
    if state is not None:
        z[list(SECTION)] = state
    z[DY] = 0.0
    return z


def return_map(z, params=None, state=None, tol: float = 1e-12, max_iter: int = 20):
    """The apex-to-apex return map near the gait ``z``, with the events found from the motion.

    ``state`` holds the 12 section coordinates (:data:`SECTION`; default:
    the gait's own). The event times and the time of the next apex are
    found by Newton's method on the event conditions ``R[13:22]`` (foot at
    the ground at each touchdown and lift-off, ``dy = 0`` at the end),
    starting from those of ``z``; the returned state is the apex state at
    that time. Meant for small perturbations of a gait (it keeps the gait's
    order of events), for example to check :func:`return_map_jacobian` by
    differences.
    """
    p = as_params(params)
    z = _on_section(z, state)

    def events(tau):  # the event conditions R[13:22] and their Jacobian in the event times and T
        w = z.copy()
        w[_TAU] = tau
        R, J = residual_and_jacobian(w, p)
        return R[APEX.stop :], J[APEX.stop :][:, _TAU]

    c = correct(events, z[_TAU], None, tol, max_iter)
    if not c.converged:
        raise ContinuationError(f"return_map: event conditions not met (max |E| = {c.residual:.1e}, {c.reason})")
    z[_TAU] = c.u
    end = residual(z, p)[APEX] + z[APEX]  # the state at the next apex
    return end[list(SECTION)]


def replay_map(z, params=None, state=None) -> np.ndarray:
    """The apex-to-apex return map computed by the event-driven replay (:func:`quadgait.replay`).

    ``state`` holds the 12 section coordinates (:data:`SECTION`; default:
    the gait's own); ``z`` supplies which legs are on the ground at the
    apex. One stride is replayed with the ``"one-touchdown"`` rule, every
    event found by root finding; the result is the section state at the
    next apex. This is the map whose linearisation :func:`floquet` computes;
    the tests compare the two by central differences.
    """
    traj = replay(_on_section(z, state), params, strides=1, rule="one-touchdown")
    return traj.state[-1][ZIDX][list(SECTION)]


def difference_jacobian(f, s0, h: float = 1e-5) -> np.ndarray:
    """Central differences ``(f(s0 + h e_j) - f(s0 - h e_j)) / 2h`` of a map of the section, column by column."""
    s0 = np.asarray(s0, dtype=float)
    cols = []
    for j in range(len(s0)):
        e = np.zeros(len(s0))
        e[j] = h
        cols.append((np.asarray(f(s0 + e)) - np.asarray(f(s0 - e))) / (2 * h))
    return np.array(cols).T


def replay_map_jacobian(z, params=None, h: float = 1e-5) -> np.ndarray:
    """The return-map Jacobian by central differences of :func:`replay_map` (slow: a check of :func:`floquet`)."""
    z = check_z(z)
    return difference_jacobian(lambda s: replay_map(z, params, s), z[list(SECTION)], h)


@dataclass(frozen=True)
class StabilityChange:
    """A multiplier crossing the unit circle between two points of a branch (frozen).

    On the branch it is the :attr:`~quadgait.engine.core.SpecialPoint.detail` of a special point of kind
    :attr:`quadgait.gaits.problems.GaitKind.STABILITY` (:func:`mark_changes`): the same object the atlas lists.
    """

    label: str  #: The family on the side of the point before it along the branch.
    kind: ChangeKind  #: Through +1 (as at a branch point or a fold), -1 (period doubling), or a complex pair (torus).
    z: np.ndarray  #: The gait (22,) where the crossing multiplier's modulus is 1 (44 numbers for a period-two gait).
    mu: complex  #: That multiplier.
    index: int = -1  #: Index of the branch point before the change (-1 if not known, as for one read from a file).
    #: ``True`` if ``z`` was corrected onto the branch (:func:`locate_change`), ``False`` if it is interpolated
    #: between two points, ``None`` if not known.
    located: bool | None = None
    width: float = float("nan")  #: The final bracket of the location, in arclength (``nan`` if not located).
    #: For a change that the atlas keeps apart (:attr:`quadgait.Atlas.unlocated`): why it is not a located change.
    reason: str = ""

    def __post_init__(self):
        object.__setattr__(self, "kind", ChangeKind(self.kind))

    @property
    def dx(self) -> float:
        """Apex speed of the change."""
        return float(self.z[DX])

    @property
    def info(self) -> dict:
        """``{"change": kind, "mu": mu}``, for :attr:`quadgait.engine.core.SpecialPoint.info`."""
        return {"change": self.kind, "mu": self.mu}


def _crossing(a, b, tol):
    """The multipliers ``(ma, mb)`` of ``a`` and ``b`` that cross the unit circle, matched by nearness, or ``None``."""
    outside_a = np.abs(a) > 1 + tol
    outside_b = np.abs(b) > 1 + tol
    if outside_a.sum() == outside_b.sum():
        return None
    # match each multiplier of b to the nearest unmatched one of a; the crossing one changes sides
    free = list(range(len(a)))
    flips = []
    for j in np.argsort(np.abs(np.abs(b) - 1)):
        i = min(free, key=lambda i: abs(a[i] - b[j]))
        free.remove(i)
        if outside_a[i] != outside_b[j]:
            flips.append((abs(abs(b[j]) - 1), i, j))
    if not flips:
        return None
    _, i, j = min(flips)
    return a[i], b[j]


def stability_changes(
    points, params=None, multipliers=None, symmetry: str | None = None, labels=None, tol=1e-9, locate=None
):
    """Where multipliers cross the unit circle between consecutive points of a branch.

    Parameters
    ----------
    points : ndarray (n, 22)
        Gaits in branch order (or the points of another problem's branch, with ``multipliers``, ``labels`` and
        ``locate`` given: :func:`quadgait.atlas.period_two.period_two_changes`).
    params : Params, optional
        The body.
    multipliers : ndarray (n, 12), optional
        Their multipliers (computed with :func:`floquet` if omitted).
    symmetry : str, optional
        The branch's symmetry group (:data:`quadgait.gaits.symmetry.SYMMETRIES`).
        When given, every change is located on the branch
        (:func:`locate_change`); otherwise it is interpolated linearly.
    labels : list of str, optional
        The family of each point (classified if omitted).
    tol : float
        A multiplier counts as outside the unit circle when ``|mu| > 1 + tol``.
    locate : callable, optional
        ``locate(change, z_a, z_b, mu_a) -> StabilityChange``, used instead of :func:`locate_change` (and
        whatever ``symmetry`` is) to locate each change between its two points.

    Returns
    -------
    list of StabilityChange
    """
    p = as_params(params)
    points = np.asarray(points, dtype=float)
    if multipliers is None:
        multipliers = np.array([floquet(z, p) for z in points])
    out = []
    for k in range(len(points) - 1):
        found = _crossing(nontrivial(multipliers[k]), nontrivial(multipliers[k + 1]), tol)
        if found is None:
            continue
        ma, mb = found
        if abs(mb.imag) > 1e-8 or abs(ma.imag) > 1e-8:
            kind = ChangeKind.COMPLEX
        else:
            kind = ChangeKind.PLUS if mb.real > 0 else ChangeKind.MINUS
        fa, fb = abs(ma) - 1, abs(mb) - 1
        s = float(np.clip(fa / (fa - fb) if fa != fb else 0.5, 0.0, 1.0))
        z = (1 - s) * points[k] + s * points[k + 1]
        label = labels[k] if labels is not None else classify(points[k], params=p)
        change = StabilityChange(label, kind, z, complex(mb), index=k, located=False)
        if locate is not None:
            change = locate(change, points[k], points[k + 1], ma)
        elif symmetry is not None:
            change = locate_change(change, p, points[k], points[k + 1], ma, symmetry)
        out.append(change)
    return out


def _chord(prob, z_a, z_b):
    """``(on_chord, length)``: ``on_chord(s)`` corrects ``(1 - s) z_a + s z_b`` onto the branch of ``prob`` in the
    hyperplane orthogonal to the chord (the :class:`~quadgait.engine.corrector.Correction`, ``None`` if it does
    not converge), with the tolerance and Newton steps of the gait continuation (:func:`gait_options`);
    ``length`` is the chord's, in the problem's coordinates."""
    ua = prob.reduce(z_a)
    chord = prob.reduce(z_b) - ua
    length = float(np.linalg.norm(chord))
    t = chord / length
    opts = gait_options()

    def on_chord(s):
        c = correct(prob.evaluation, ua + s * chord, t, opts.tol, opts.max_iterations, prob.project)
        return c if c.converged else None

    return on_chord, length


def locate_change(change: StabilityChange, params, z_a, z_b, mu_a, symmetry: str = "both", tol: float = 1e-6):
    """Locate a stability change between the gaits ``z_a`` and ``z_b`` of one branch.

    Points between them are ``(1 - s) z_a + s z_b`` corrected onto the
    branch (inside ``Fix(G)`` of ``symmetry``) in the hyperplane orthogonal
    to the chord. The multiplier that crosses is followed from ``mu_a`` (the
    nearest one at each new point) and ``s`` is narrowed by the safeguarded
    secant search (:func:`quadgait.engine.corrector.secant_search`) on ``|mu| - 1``
    until the bracket is below ``tol`` in ``s``. Returns the change with the
    located ``z`` and ``mu``, ``located=True`` and ``width``; if a point
    cannot be corrected, ``change`` is returned as it was. The same search on
    any problem's branch is :func:`locate_on`.
    """
    prob = GaitProblem(as_params(params), symmetry)
    return locate_on(prob, lambda J: multipliers(map_jacobian(J)), change, z_a, z_b, mu_a, tol)


def locate_on(prob, spectrum, change: StabilityChange, z_a, z_b, mu_a, tol: float = 1e-6):
    """:func:`locate_change` on the branch of any problem ``prob`` whose evaluation's context is a Jacobian.

    ``prob`` has ``reduce``, ``embed``, ``evaluation`` and ``project`` (a
    :class:`quadgait.gaits.problems.GaitProblem`, or
    :class:`quadgait.gaits.period_two.PeriodTwoProblem` for period-two gaits); ``spectrum(J)`` gives the
    multipliers at a point from the context ``J`` of its evaluation there. If a point next to the change
    cannot be corrected (as at a branch point of the problem, where a multiplier +1 makes its Jacobian
    singular), ``change`` is returned as it was.
    """
    on_chord, length = _chord(prob, z_a, z_b)

    def at(s, prev):
        c = on_chord(s)
        if c is None:
            return None
        m = nontrivial(spectrum(c.context))  # the context: the full Jacobian of the corrector's last evaluation
        mu = m[int(np.argmin(np.abs(m - prev)))]
        return prob.embed(c.u), mu, abs(mu) - 1.0

    first = at(1.0, change.mu)
    if first is None or np.sign(abs(mu_a) - 1.0) == np.sign(first[2]):
        return change
    prev = [change.mu]

    def f(s):
        r = at(s, prev[0])
        if r is None:
            return None
        prev[0] = r[1]
        return r[2], r

    def done(b, v):
        return b.hi - b.lo <= tol or abs(v) < 1e-9

    b = secant_search(f, 0.0, 1.0, abs(mu_a) - 1.0, first[2], done, 0.02, width=tol)
    if b.failed:
        return change
    z, mu, _ = b.last if b.last is not None else first
    return StabilityChange(change.label, change.kind, z, complex(mu), change.index, True, (b.hi - b.lo) * length)


def locate_fold(params, z_a, z_b, symmetry: str = "both", tol: float = 1e-6):
    """The fold of a gait branch between its points ``z_a`` and ``z_b`` (on either side of it), or ``None``.

    Points between them are corrected onto the branch as in
    :func:`locate_change`; the fold is where the apex-speed component of the
    branch's tangent (oriented along the chord) changes sign, narrowed by
    :func:`quadgait.engine.corrector.secant_search` to ``tol`` in the chord parameter.
    The engine marks a fold at the last point before it; this is the fold
    itself, where a multiplier passes +1.
    """
    prob = GaitProblem(as_params(params), symmetry)
    on_chord, _ = _chord(prob, z_a, z_b)
    t = prob.reduce(z_b) - prob.reduce(z_a)  # the chord's direction, to orient the tangent along it

    def f(s):
        c = on_chord(s)
        if c is None:
            return None
        tan = prob.tangent(c.u, c.J)
        return float(tan[DX] * np.sign(tan @ t)), prob.embed(c.u)

    ends = f(0.0), f(1.0)
    if None in ends or ends[0][0] * ends[1][0] > 0:
        return None
    b = secant_search(f, 0.0, 1.0, ends[0][0], ends[1][0], lambda b, v: b.hi - b.lo <= tol, 0.02, width=tol)
    return None if b.failed or b.last is None else b.last


def locate_folds(branch, params, symmetry: str = "both"):
    """A new branch, ``branch`` with every fold moved from the point before it to the located fold
    (:func:`locate_fold`); ``branch`` itself is not changed.

    Parameters
    ----------
    branch : Branch
        A gait branch (:class:`quadgait.engine.core.Branch`), continued in the subspace ``symmetry``.
    params : Params or None
    symmetry : str

    Returns
    -------
    Branch
        A copy of ``branch`` (``dataclasses.replace``) whose folds have ``located`` set, ``True`` or
        ``False``, and, where located, ``z`` and ``u`` at the fold; a fold at the last point is kept as it is.
    int
        How many folds were located.
    """
    prob = GaitProblem(as_params(params), symmetry)
    n, points = 0, []
    for sp in branch.special_points:
        if sp.kind is not Kind.FOLD or sp.index + 1 >= len(branch.points):
            points.append(sp)
            continue
        z = None
        for i in (sp.index, sp.index - 1, sp.index + 1):  # the turn lies next to the point marked
            if z is None and 0 <= i < len(branch.points) - 1:
                z = locate_fold(params, branch.points[i], branch.points[i + 1], symmetry)
        points.append(replace(sp, located=False) if z is None else replace(sp, located=True, z=z, u=prob.reduce(z)))
        n += int(z is not None)
    return replace(branch, special_points=tuple(points)), n


#: A located change is kept when its multiplier is this close to the unit circle (else two multipliers met there).
ON_CIRCLE = 1e-4


def unlocated_reason(change: StabilityChange, params=None, equations=residual) -> str:
    """Why ``change`` is not a located stability change (empty if it is).

    A located change is a gait (``max |R| <= 1e-9``, corrected onto its branch)
    where the crossing multiplier lies on the unit circle (within
    :data:`ON_CIRCLE`). ``equations(z, params)``: the residual it must solve
    (:func:`quadgait.residual`; :func:`quadgait.period_two_residual` for a period-two gait).
    """
    if not change.located:
        return "not corrected onto the branch: a blend of the two points around it"
    r = float(np.abs(equations(change.z, params)).max())
    if not r <= 1e-9:
        return f"not a gait (max|R| = {r:.1e})"
    if abs(abs(change.mu) - 1.0) > ON_CIRCLE:
        return f"the crossing multiplier has |mu| = {abs(change.mu):.4f} there, not 1 (two multipliers meet)"
    return ""


def mark_changes(branch, params, symmetry: str, multipliers):
    """Locate the stability changes of a gait branch: a new branch with them among its special points (kind
    :attr:`quadgait.gaits.problems.GaitKind.STABILITY`), and the changes; ``branch`` itself is not changed.

    Parameters
    ----------
    branch : Branch
        A gait branch (:class:`quadgait.engine.core.Branch`), continued in the subspace ``symmetry``.
    params : Params or None
    symmetry : str
    multipliers : array_like
        The Floquet multipliers of the branch's points (:func:`floquet_many`).

    Returns
    -------
    Branch
        A copy of ``branch`` (``dataclasses.replace``) with a special point for every change, the special
        points sorted by index (an end after the others at its index).
    list of StabilityChange
        The changes (:func:`stability_changes`), in branch order, each with its ``reason`` if it is not a
        located one (:func:`unlocated_reason`); each is the ``detail`` of its special point.
    """
    p = as_params(params)
    prob = GaitProblem(p, symmetry)
    found = stability_changes(branch.points, p, multipliers, symmetry=symmetry, labels=branch.labels)
    found = [replace(c, reason=unlocated_reason(c, p)) for c in found]
    marks = [
        SpecialPoint(GaitKind.STABILITY, c.index, prob.reduce(c.z), c.z, located=c.located, label=c.label, detail=c)
        for c in found
    ]
    points = sorted([*branch.special_points, *marks], key=lambda sp: (sp.index, sp.kind is Kind.END))
    return replace(branch, special_points=tuple(points)), found


def nudged_replay(z, params=None, eps: float = 1e-3, strides: int = 4):
    """:func:`quadgait.replay` of ``strides`` strides from the gait ``z``, its apex pitch rate nudged by ``eps``."""
    w = check_z(z).copy()
    w[DPHI] += eps
    return replay(w, params, strides=strides)


def apex_deviations(z, params=None, eps: float = 1e-6, strides: int = 8) -> np.ndarray:
    """How far the apex state drifts from the gait ``z``, stride by stride, after a nudge of ``eps`` to its pitch rate.

    Each stride is replayed from the apex state the previous one ended in
    (:func:`quadgait.replay`); the deviation after each is the largest
    difference of ``dx, y, phi, dphi`` from the gait's. A stable gait's
    deviations shrink like its largest non-trivial multiplier's powers, an
    unstable gait's grow.

    Returns
    -------
    ndarray (strides,)
    """
    z = check_z(z)
    watched = [DX, Y, PHI, DPHI]
    cur = z.copy()
    cur[DPHI] += eps
    out = []
    for _ in range(strides):
        nxt = cur.copy()
        nxt[APEX] = replay(cur, params).state[-1][ZIDX]
        out.append(np.abs(nxt[watched] - z[watched]).max())
        cur = nxt
    return np.array(out)


__all__ = [
    "CHANGE_KINDS",
    "ChangeKind",
    "SECTION",
    "ON_CIRCLE",
    "StabilityChange",
    "apex_deviations",
    "difference_jacobian",
    "floquet",
    "floquet_many",
    "is_stable",
    "locate_change",
    "locate_fold",
    "locate_folds",
    "locate_on",
    "map_jacobian",
    "mark_changes",
    "multipliers",
    "nontrivial",
    "nudged_replay",
    "replay_map",
    "replay_map_jacobian",
    "return_map",
    "return_map_jacobian",
    "stability_changes",
    "unlocated_reason",
]
