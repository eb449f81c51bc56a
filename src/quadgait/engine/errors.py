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


__all__ = ["ContinuationError"]
