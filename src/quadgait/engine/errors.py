"""The package's one exception type for numerical work that cannot deliver.

Failure policy (the same everywhere): bad input raises ``ValueError`` with a
message that says what was wrong and what is allowed; a computation that
cannot produce what its function promises (a corrector that does not
converge, a continuation that cannot start, a branch switch that finds no
new branch, a gait that cannot be carried to another body) raises
:class:`ContinuationError`. No function returns ``None`` in place of a
result.
"""

from __future__ import annotations


class ContinuationError(RuntimeError):
    """A correction, continuation or branch switch could not deliver its result.

    Parameters
    ----------
    message : str
        What failed and why.
    branch : Branch, optional
        What was computed before the failure (for example the homotopy
        branch of a gait that could not be carried to another body because
        the curve turned back); ``None`` if nothing was.
    """

    def __init__(self, message: str, branch=None):
        super().__init__(message)
        self.branch = branch


class BudgetExceeded(ContinuationError):
    """A budget of work ran out before the result was complete (a :class:`ContinuationError`).

    The budgets are deterministic counts (steps and points of a branch,
    :class:`~quadgait.engine.core.ContinuationOptions`; branches, steps and
    points of an atlas, :class:`~quadgait.atlas.builder.AtlasBudget`), so
    whether one runs out depends only on what was asked; a time limit runs
    out only where a caller set one (:func:`quadgait.engine.core.deadline`).
    Code that catches :class:`ContinuationError` to try something else lets
    this one through: work that ran out of budget is not retried.

    Parameters
    ----------
    message : str
        What ran out, where, and which setting bounds it.
    branch : Branch, optional
        What was computed before it ran out.
    what : str
        The budget: ``"steps"``, ``"points"``, ``"branches"`` or ``"time"``.
    """

    def __init__(self, message: str, branch=None, what: str = ""):
        super().__init__(message, branch)
        self.what = what

    def __reduce__(self):  # across processes: the message and what ran out (not the partial branch)
        return type(self), (str(self), None, self.what)


__all__ = ["BudgetExceeded", "ContinuationError"]
