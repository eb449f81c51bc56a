"""The problems that the continuation engine follows: equations only.

- :class:`GaitProblem`: the periodic-orbit equations restricted to a
  symmetry subspace ``Fix(G)`` (:mod:`quadgait.gaits.symmetry`); its engine
  parameter ``p`` is the **apex speed** ``dx``; its test functions mark the
  branch points where families meet.
- :class:`ParameterProblem`: the gait equations plus ``dx = dx0``, in the
  unknowns ``(u, p)`` with ``p`` one body parameter (a field of
  :class:`quadgait.Params`); its solutions are a gait carried to other bodies
  at fixed apex speed, and the engine's ``p`` is that body parameter.
- :class:`JunctionProblem`: the gait equations plus "test function = 0", in
  the unknowns ``(u, p)``: a junction followed through the plane (apex
  speed, body parameter).

Test functions of the gait problem
----------------------------------
- ``"sym"``: ``det`` of the Jacobian restricted to ``Fix(G)``, with the
  y-periodicity row removed and bordered by the tangent. Energy conservation
  ties the periodicity rows together with the energy gradient at the apex as
  coefficients; the coefficient of ``y`` is ``M g`` plus spring terms and
  never vanishes for an apex in flight, so that row is the redundant one.
  The bordered matrix is regular at regular points and at folds and changes
  sign at a simple branch point inside ``Fix(G)`` (pronking to bounding).
- ``"hind"`` (when ``S_H`` is in ``G``): ``det`` of the 4 x 4 hind-difference
  block. It vanishes where a branch that breaks the hind pair's symmetry
  bifurcates (bounding to ``H*``, ``F*`` to gallop).
- ``"front"`` (when ``S_F`` is in ``G``): the same for the front pair
  (bounding to ``F*``, ``H*`` to gallop).

Each changes sign at its own kind of branch point only, so the three are
clean, separate indicators; determinants of small blocks are cheap.

Which tests a family has depends on the pair exchanges left in its group:

- pronking and bounding (``both``): ``sym``, ``hind``, ``front``;
- ``F*`` (``hind``: the hind pair together) and ``H*`` (``front``): ``sym``
  and the test of the pair still together. The split pair has no block of
  its own: its differences are coordinates of ``Fix(G)`` there;
- gallops (``none``: no exchange left): ``sym`` only. ``Fix(G)`` is the whole
  space, so the Jacobian has no blocks and the bordered determinant of the
  full Jacobian is the only test. Its zeros are where another branch crosses
  a gallop branch; on the default body, the pace ``GP`` crosses the gallops
  at apex speed 4.94 (:mod:`quadgait.analysis.special` lists it as a crossing).

At the multiple point A all three tests of pronking vanish together; its
branches come from :mod:`quadgait.gaits.multiple`, not from a single test.

Derivatives in the body parameter are central differences of the exact
residual, those of the junction test function forward differences of the
exact Jacobian; the corrector still converges to ``max |R| <= 1e-10``
because only its Newton matrix is approximate.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np

from ..engine.core import ContinuationOptions, Kind, Problem
from ..model.layout import DX, PERIOD, Y, apex_offsets, check_z
from ..model.params import BODY_PARAMETERS, Params, as_params
from ..stride.orbit import residual, residual_and_jacobian
from .families import classify
from .symmetry import SYMMETRIES, fixed_basis, symmetry_basis

#: The bounds of apex speed ``(p_min, p_max)`` of a gait continuation by default (:func:`gait_options`).
GAIT_SPEEDS = (-0.5, 10.5)


def gait_options(**changes) -> ContinuationOptions:
    """:class:`quadgait.ContinuationOptions` for a gait problem: apex speed in :data:`GAIT_SPEEDS` by default,
    the engine's other defaults; ``changes`` set any field (none is overridden)."""
    return ContinuationOptions(**{"p_min": GAIT_SPEEDS[0], "p_max": GAIT_SPEEDS[1], **changes})


class GaitKind(enum.StrEnum):
    """Kinds of special point of gait branches beyond the engine's :class:`quadgait.engine.core.Kind` (equal to their
    strings); every point is a :class:`quadgait.engine.core.SpecialPoint`."""

    STABILITY = "stability"  #: A Floquet multiplier crossing the unit circle (:func:`.stability.mark_changes`).
    SECTION = (
        "section"  #: Touchdowns crossing the apex, continued through (:func:`quadgait.gaits.branching.across_apex`).
    )


@dataclasses.dataclass(frozen=True)
class SectionCrossing:
    """What a :attr:`GaitKind.SECTION` point knows (its :attr:`~quadgait.engine.core.SpecialPoint.detail`)."""

    events: str  #: The touchdowns that cross the apex there (``"td_LH td_RH"``).
    into: str  #: Where those legs are at ``t = 0`` beyond the crossing, ``"stance"`` or ``"flight"``.

    @property
    def info(self) -> dict:
        """The fields, for :attr:`quadgait.engine.core.SpecialPoint.info`."""
        return {"events": self.events, "into": self.into}


def point_kind(value) -> enum.Enum:
    """The kind of special point of a gait branch named ``value``: a :class:`quadgait.engine.core.Kind` or a
    :class:`GaitKind` (from either, or from its string, as read from a file).

    Raises
    ------
    ValueError
        If ``value`` names no kind.
    """
    for kinds in (Kind, GaitKind):
        if value in kinds.__members__.values():
            return kinds(value)
    allowed = ", ".join(k.value for k in (*Kind, *GaitKind))
    raise ValueError(f"unknown kind of special point {value!r}; allowed: {allowed}")


class GaitProblem(Problem):
    """The periodic-orbit problem restricted to ``Fix(G)``, for :func:`quadgait.engine.core.continuation`.

    Coordinates ``u = B^T z`` with ``B`` = :func:`quadgait.gaits.symmetry.fixed_basis`;
    equations ``F(u) = B^T R(B u)`` (rows outside ``Fix(G)`` vanish
    identically there). The engine's parameter ``p`` is the apex speed
    ``dx = z[0] = u[0]``.

    The problem holds its equations and nothing else: :meth:`evaluation`
    returns the full Jacobian with the restricted equations, and the engine
    hands it back to :meth:`test_functions` and :meth:`point_data` for the
    same point.
    """

    def __init__(self, params=None, symmetry: str = "both"):
        self.params = as_params(params)
        self.symmetry = symmetry
        self.B = fixed_basis(symmetry)
        basis = symmetry_basis()
        g = SYMMETRIES[symmetry]
        self.blocks = {}
        if "H" in g:
            self.blocks["hind"] = basis["hdiff"]
        if "F" in g:
            self.blocks["front"] = basis["fdiff"]
        self.test_names = ("sym", *self.blocks)

    # -- coordinates
    def embed(self, u):
        return self.B @ np.asarray(u, dtype=float)

    def reduce(self, z):
        """Coordinates of ``z`` (projected onto ``Fix(G)``)."""
        return self.B.T @ np.asarray(z, dtype=float)

    def parameter(self, u):
        """The apex speed ``dx``."""
        return float(u[DX])

    def forward_tangent(self, u):
        """Unit tangent of the family at ``u``, oriented towards higher apex speed."""
        _, JF = self.evaluate(u)
        t = self.tangent(u, JF)
        return t if t[DX] > 0 else -t

    # -- equations
    def full(self, u):
        """Residual (22,) and full Jacobian (22, 22) at the point ``B u`` (NaN where ``Z`` is invalid)."""
        try:
            return residual_and_jacobian(self.embed(u), self.params)
        except ValueError:  # e.g. a Newton step to T <= 0: the corrector sees NaN and backs off
            return np.full(22, np.nan), np.full((22, 22), np.nan)

    def evaluation(self, u):
        """The restricted residual and Jacobian (:meth:`evaluate`) and, as their context, the full Jacobian (22, 22)."""
        R, J = self.full(u)
        with np.errstate(invalid="ignore"):  # NaN (an invalid Z) passes through to the corrector, which backs off
            return self.B.T @ R, self.B.T @ J @ self.B, J

    def evaluate(self, u):
        return self.evaluation(u)[:2]

    def test_functions(self, u, JF, t, context=None):
        """``sym`` and the pair-difference tests; ``context`` is the full Jacobian at ``u`` (computed if ``None``)."""
        rows = np.delete(JF, Y, axis=0)  # drop the redundant y-periodicity row
        vals = [np.linalg.det(np.vstack([rows, t]))]
        J = self.full(u)[1] if context is None else context
        for C in self.blocks.values():
            vals.append(np.linalg.det(C.T @ J @ C))
        return np.array(vals, dtype=float)

    def block_test(self, J, test: str) -> float:
        """The pair-difference test function ``test`` (``"hind"``/``"front"``) from the full Jacobian ``J``."""
        C = self.blocks[test]
        return float(np.linalg.det(C.T @ J @ C))

    def label(self, u):
        return classify(self.embed(u), check=False)  # the engine labels corrected points only

    def point_data(self, u, context=None):
        """The full Jacobian (22, 22) at an accepted point (``context``, the corrector's last evaluation; computed
        if ``None``): its Floquet multipliers need nothing else (:func:`quadgait.analysis.stability.map_jacobian`)."""
        return self.full(u)[1] if context is None else context

    def same_chart(self, u, v) -> bool:
        """Whether no touchdown crosses the apex between ``u`` and ``v``.

        A leg's rate at ``t = 0`` is its swing rate on one side of such a
        crossing and the rate its stance sets on the other: the unknown
        jumps there. A step across it is refused;
        :func:`quadgait.gaits.branching.gait_continuation` crosses on purpose.
        """
        a, b = self.embed(u), self.embed(v)
        (da, _), (db, _) = apex_offsets(a), apex_offsets(b)
        return not np.any((np.sign(da) != np.sign(db)) & (np.abs(da) + np.abs(db) < 0.5 * a[PERIOD]))


def check_parameter(name: str) -> str:
    """``name`` if it is a body parameter that can be continued (:data:`quadgait.model.params.BODY_PARAMETERS`)."""
    if name not in BODY_PARAMETERS:
        raise ValueError(f"cannot continue in {name!r}; allowed parameters: {', '.join(BODY_PARAMETERS)}")
    return name


def with_value(params: Params, name: str, value: float) -> Params:
    """``params`` with the field ``name`` set to ``value``."""
    return dataclasses.replace(params, **{name: float(value)})


class _InParameter(Problem):
    """Shared part: unknowns ``(u, p)`` with ``u`` in ``Fix(G)``; the engine's parameter is ``p``."""

    def __init__(self, params, name: str, symmetry: str, h: float = 1e-6):
        self.params = as_params(params)
        self.name = check_parameter(name)
        self.h = h
        self.gait = GaitProblem(self.params, symmetry)
        self.B = self.gait.B

    def at(self, value: float) -> Params:
        """The body with the continued parameter set to ``value``."""
        return with_value(self.params, self.name, value)

    def embed(self, u):
        return self.B @ np.asarray(u, dtype=float)[:-1]

    def start(self, z, value=None) -> np.ndarray:
        """Coordinates ``(u, p)`` of the gait ``z`` at parameter ``value`` (default: the body's own)."""
        v = getattr(self.params, self.name) if value is None else value
        return np.append(self.B.T @ check_z(z), float(v))

    def parameter(self, u):
        """The body parameter ``p`` (the last coordinate)."""
        return float(u[-1])

    def parameter_gradient(self, u):
        g = np.zeros(len(u))
        g[-1] = 1.0
        return g

    def label(self, u):
        return classify(self.embed(u), check=False)  # the engine labels corrected points only

    def _full(self, u, derivative=True):
        """Residual, full Jacobian and (if asked) derivative in ``p`` of the gait ``(u, p)``; ``None`` if invalid."""
        lam = float(u[-1])
        lo, hi = BODY_PARAMETERS[self.name]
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

    def _extra(self, u, J):
        """The added equation: its value and its gradient in ``(u, p)`` (``J`` is the full Jacobian)."""
        raise NotImplementedError

    def evaluate(self, u):
        """The restricted gait equations bordered by the added equation (NaN where ``Z`` is invalid)."""
        n = len(u)
        g = self._full(u)
        if g is None:
            return np.full(n, np.nan), np.full((n, n), np.nan)
        R, J, dR = g
        B = self.B
        value, row = self._extra(u, J)
        return np.append(B.T @ R, value), np.vstack([np.hstack([B.T @ J @ B, (B.T @ dR)[:, None]]), row])


class ParameterProblem(_InParameter):
    """A gait continued in the body parameter ``name`` at fixed apex speed ``dx0``.

    Unknowns ``(u, p)``: ``u`` the coordinates of ``Z`` in ``Fix(G)`` of
    ``symmetry`` (:func:`quadgait.gaits.symmetry.fixed_basis`), ``p`` the value of
    ``name``. Equations: the restricted gait equations at the body with that
    value, and ``dx - dx0 = 0``. The engine's ``p`` is the body parameter,
    so the options' ``p_min``/``p_max`` bound it.
    """

    def __init__(self, params, name: str, symmetry: str, dx0: float, h: float = 1e-6):
        super().__init__(params, name, symmetry, h)
        self.dx0 = float(dx0)

    def _extra(self, u, J):
        row = np.zeros(len(u))
        row[DX] = 1.0
        return u[DX] - self.dx0, row


class JunctionProblem(_InParameter):
    """A junction (a zero of a pair-difference test function) followed in apex speed and ``name``.

    Unknowns ``(u, p)`` as in :class:`ParameterProblem`; equations: the
    restricted gait equations and the test function ``test`` (``"hind"``
    or ``"front"``, the determinant of that pair's difference block of the
    full Jacobian, :meth:`GaitProblem.block_test`), divided by ``scale`` so
    that the row is of order one (:func:`test_scale`).
    """

    def __init__(self, params, name: str, symmetry: str, test: str, scale: float = 1.0, h: float = 1e-6):
        super().__init__(params, name, symmetry, h)
        if test not in self.gait.blocks:
            allowed = list(self.gait.blocks)
            raise ValueError(f"test {test!r} is not defined on symmetry {symmetry!r}; allowed: {allowed}")
        self.test = test
        self.scale = scale

    def tau(self, u) -> float:
        """The scaled test function at ``(u, p)`` (NaN where the gait is invalid)."""
        g = self._full(u, derivative=False)
        return np.nan if g is None else self.gait.block_test(g[1], self.test) / self.scale

    def tau_gradient(self, u, tau0=None):
        """Forward differences of :meth:`tau` (only the Newton matrix uses them)."""
        u = np.asarray(u, dtype=float)
        tau0 = self.tau(u) if tau0 is None else tau0
        grad = np.empty(len(u))
        for i in range(len(u)):
            e = np.zeros(len(u))
            e[i] = self.h
            grad[i] = (self.tau(u + e) - tau0) / self.h
        return grad

    def _extra(self, u, J):
        tau = self.gait.block_test(J, self.test) / self.scale
        return tau, self.tau_gradient(u, tau)


def test_scale(params, name: str, symmetry: str, test: str, u) -> float:
    """The scale of :class:`JunctionProblem`'s test row at ``u``: 100 times the length of its gradient.

    With it the corrector's tolerance of 1e-10 locates the junction to about
    1e-8 in ``u``, well above the rounding noise of the determinant.
    """
    grad = JunctionProblem(params, name, symmetry, test).tau_gradient(u)
    return 100.0 * float(np.linalg.norm(grad)) or 1.0


__all__ = [
    "GAIT_SPEEDS",
    "GaitKind",
    "GaitProblem",
    "JunctionProblem",
    "SectionCrossing",
    "ParameterProblem",
    "check_parameter",
    "gait_options",
    "point_kind",
    "test_scale",
    "with_value",
]
