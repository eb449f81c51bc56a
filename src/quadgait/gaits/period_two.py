"""Period-two gaits for the continuation engine: their problem, and the switch at a period doubling.

- :class:`PeriodTwoProblem`: the period-two equations
  (:func:`quadgait.stride.period_two.period_two_residual`) with each stride
  restricted to the same symmetry subspace ``Fix(G)`` as
  :class:`quadgait.gaits.problems.GaitProblem` restricts one stride; its
  engine parameter ``p`` is the apex speed of stride 1, ``z[0]``.
- :func:`doubling_direction`: at a period doubling of a period-one gait,
  the direction in which the period-two branch leaves the doubled gait.
- :func:`period_two_branch`: the switch onto that branch and its continuation;
  :func:`branch_from_doubling`: the same branch as the atlas stores it (from the doubled gait on, the slower
  stride first, ending where stride 1's apex speed reaches 0).

The switch
----------
At a gait ``z*`` a multiplier of the return map passes through -1. The
doubled gait ``[z*, z*]`` solves the period-two equations; a perturbation
``[w, -w]`` of it (stride 2 the opposite of stride 1) keeps them solved to
first order exactly when the one-stride equations with the periodicity
block read antiperiodic, ``ds(T) = -ds(0)``: their Jacobian is the
one-stride Jacobian with 2 added on the diagonal of the periodicity block,
and ``w`` is its null vector. (Along the doubled branch ``[z, z]`` the
perturbation ``[w, w]`` is the period-one tangent instead.) The doubled
branch lies in the hyperplane ``[w, -w] . (u - u*) = 0``, so a point
predicted at ``u* + eps [w, -w]`` and corrected in the hyperplane through
it orthogonal to ``[w, -w]`` cannot fall back onto the doubled branch: it
lands on the period-two branch, at amplitude ``eps``. The stride exchange
``[z1, z2] -> [z2, z1]`` maps the branch to itself, so one sense of ``w``
gives all of it (the other gives the same gaits with their strides swapped).
"""

from __future__ import annotations

import numpy as np

from ..engine.core import Problem, continuation, prepend_point
from ..engine.corrector import correct, null_vector
from ..engine.errors import ContinuationError
from ..model.layout import APEX, DX
from ..model.params import as_params
from ..stride.orbit import jacobian
from ..stride.period_two import HALF, N2, doubled, period_two_residual_and_jacobian
from .families import classify
from .problems import GaitProblem, gait_options
from .symmetry import fixed_basis


class PeriodTwoProblem(Problem):
    """The period-two equations with each stride in ``Fix(G)``, for :func:`quadgait.engine.core.continuation`.

    Coordinates ``u = [B^T z1, B^T z2]`` with ``B`` = :func:`quadgait.gaits.symmetry.fixed_basis` of
    ``symmetry`` (``k`` columns, so ``u`` has ``2k`` entries); equations ``F(u) = B2^T R(B2 u)`` with
    ``B2`` the block diagonal of two ``B``. The engine's parameter is stride 1's apex speed ``u[0] = z[0]``.
    No test functions: branch points of period-two branches are not watched here.
    """

    def __init__(self, params=None, symmetry: str = "both"):
        self.params = as_params(params)
        self.symmetry = symmetry
        self.one = GaitProblem(self.params, symmetry)
        B = fixed_basis(symmetry)
        self.k = B.shape[1]
        self.B2 = np.zeros((N2, 2 * self.k))
        self.B2[:HALF, : self.k] = B
        self.B2[HALF:, self.k :] = B

    def embed(self, u):
        return self.B2 @ np.asarray(u, dtype=float)

    def reduce(self, z):
        """Coordinates of the period-two vector ``z`` (44,) (projected onto ``Fix(G)`` stride by stride)."""
        return self.B2.T @ np.asarray(z, dtype=float)

    def parameter(self, u):
        """Stride 1's apex speed ``dx``."""
        return float(u[DX])

    def full(self, u):
        """Residual (44,) and Jacobian (44, 44) at ``B2 u`` (NaN where a stride is invalid)."""
        try:
            return period_two_residual_and_jacobian(self.embed(u), self.params)
        except ValueError:  # a Newton step to T <= 0: the corrector sees NaN and backs off
            return np.full(N2, np.nan), np.full((N2, N2), np.nan)

    def evaluation(self, u):
        """The restricted residual and Jacobian and, as their context, the full Jacobian (44, 44)."""
        R, J = self.full(u)
        with np.errstate(invalid="ignore"):
            return self.B2.T @ R, self.B2.T @ J @ self.B2, J

    def evaluate(self, u):
        return self.evaluation(u)[:2]

    def test_functions(self, u, J, t, context=None):
        """None (an empty array): this problem watches no branch points."""
        return np.zeros(0)

    def label(self, u):
        """The two strides' labels, ``"PF|PF"`` (:func:`quadgait.classify` of each)."""
        z = self.embed(u)
        return f"{classify(z[:HALF], check=False)}|{classify(z[HALF:], check=False)}"

    def point_data(self, u, context=None):
        """The full Jacobian (44, 44) at an accepted point (for the multipliers of the two-stride map)."""
        return self.full(u)[1] if context is None else context

    def same_chart(self, u, v) -> bool:
        """Whether no touchdown crosses the apex in either stride (as
        :class:`~quadgait.gaits.problems.GaitProblem` decides for one)."""
        k = self.k
        return self.one.same_chart(u[:k], v[:k]) and self.one.same_chart(u[k:], v[k:])


def doubling_direction(z, params=None, symmetry: str = "both"):
    """The null vector ``w`` (22,) of the antiperiodic one-stride equations at ``z``, in ``Fix(G)``.

    Returns ``(w, ratio)``: ``w`` a unit vector of ``Fix(G)`` (in the layout of ``Z``), and the smallest
    singular value of the restricted antiperiodic Jacobian over its largest, which is 0 at a period doubling
    (a multiplier -1) and is a measure of how close ``z`` is to one.
    """
    A = jacobian(z, params).copy()
    n = APEX.stop
    A[np.arange(n), np.arange(n)] += 2.0  # end state + start state: the periodicity block read antiperiodic
    B = fixed_basis(symmetry)
    Ar = B.T @ A @ B
    s = np.linalg.svd(Ar, compute_uv=False)
    w = B @ null_vector(Ar)
    return w / np.linalg.norm(w), float(s[-1] / s[0])


def switch_at_doubling(z, params=None, symmetry: str = "both", eps: float = 1e-2, max_ratio: float = 1e-6):
    """The first point ``u1`` of the period-two branch born at the period doubling ``z``, and its direction.

    Predicted at ``[z, z] + eps [w, -w] / sqrt(2)`` (:func:`doubling_direction`) in the coordinates of
    :class:`PeriodTwoProblem`, corrected in the hyperplane through it orthogonal to ``[w, -w]``. Returns
    ``(problem, u1, d)``, ``d`` the unit direction ``[w, -w] / sqrt(2)`` in those coordinates.

    Raises
    ------
    quadgait.engine.errors.ContinuationError
        If ``z`` is not a period doubling (its antiperiodic Jacobian is regular beyond ``max_ratio``) or the
        correction does not converge.
    """
    prob = PeriodTwoProblem(params, symmetry)
    w, ratio = doubling_direction(z, prob.params, symmetry)
    if ratio > max_ratio:
        raise ContinuationError(f"switch_at_doubling: no multiplier -1 at this gait (singular-value ratio {ratio:.1e})")
    wr = prob.one.reduce(w)
    d = np.concatenate([wr, -wr]) / np.sqrt(2.0)
    opts = gait_options()
    u_pred = prob.reduce(np.concatenate([z, z])) + eps * d
    c = correct(prob.evaluation, u_pred, d, opts.tol, opts.max_iterations)
    if not c.converged:
        raise ContinuationError(f"switch_at_doubling: the first point does not converge ({c.reason})")
    return prob, c.u, d


def period_two_branch(z, params=None, symmetry: str = "both", eps: float = 1e-2, options=None):
    """The period-two branch born at the period doubling ``z``, continued away from it.

    Parameters
    ----------
    z : array_like (22,)
        A period-one gait where a multiplier is -1 (a located change of kind ``"-1"``,
        :attr:`quadgait.Atlas.stability`).
    params : Params, optional
    symmetry : str
        The subspace of each stride (the period-one family's, ``"both"`` for pronking).
    eps : float
        Amplitude of the first point (distance from ``[z, z]`` in the problem's coordinates).
    options : ContinuationOptions, optional
        Default :func:`quadgait.gaits.problems.gait_options` with 60 points.

    Returns
    -------
    Branch
        Its ``points`` are period-two vectors (n, 44); its ``data`` the full Jacobians (44, 44).
    """
    prob, u1, d = switch_at_doubling(z, params, symmetry, eps)
    opts = options or gait_options(max_points=60, detect_bp=False)
    return continuation(prob, u1, d, opts)


def branch_from_doubling(z, params=None, symmetry: str = "both", eps: float = 1e-2, options=None):
    """The period-two branch born at the period doubling ``z``, stored from the doubling on, slower stride first.

    As :func:`period_two_branch`, with two differences that make it the branch an atlas stores
    (:mod:`quadgait.atlas.period_two`): its first point is the doubled gait ``[z, z]`` itself (the branch
    starts at the doubling, then goes on at amplitude ``eps``), and its strides are ordered so that stride 1
    is the slower one (the stride exchange maps the branch to itself). Stride 1's apex speed, the engine's
    parameter, then falls monotonically from the doubling, and ``options.p_min = 0`` ends the branch exactly
    where stride 1 stops going forward.

    Parameters
    ----------
    z : array_like (22,)
        A period-one gait where a multiplier is -1.
    params : Params, optional
    symmetry : str
    eps : float
    options : ContinuationOptions, optional
        Default :func:`quadgait.gaits.problems.gait_options` with 60 points and ``p_min = 0``.

    Returns
    -------
    Branch
        Points (n, 44), the first ``[z, z]``; ``data`` the full Jacobians (44, 44).

    Raises
    ------
    quadgait.engine.errors.ContinuationError
        If ``z`` is not a period doubling or the branch cannot be started (:func:`switch_at_doubling`).
    """
    prob, u1, d = switch_at_doubling(z, params, symmetry, eps)
    k = prob.k
    if u1[DX] > u1[k + DX]:  # stride 2 is the slower: exchange the strides ([w, -w] becomes [-w, w] = -d)
        u1, d = np.concatenate([u1[k:], u1[:k]]), -d
    opts = options or gait_options(max_points=60, detect_bp=False, p_min=0.0)
    branch = continuation(prob, u1, d, opts)
    return prepend_point(branch, prob, prob.reduce(doubled(z)))


def stride_difference(z2) -> float:
    """How far the two strides of a period-two vector are apart: ``max |z[:22] - z[22:]|`` over the apex state
    and the period (event times left out: they count modulo ``T``)."""
    z2 = np.asarray(z2, dtype=float)
    keep = [*range(APEX.stop), HALF - 1]
    return float(np.abs(z2[:HALF][keep] - z2[HALF:][keep]).max())


__all__ = [
    "PeriodTwoProblem",
    "branch_from_doubling",
    "doubling_direction",
    "period_two_branch",
    "stride_difference",
    "switch_at_doubling",
]
