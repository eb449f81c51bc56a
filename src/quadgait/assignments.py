"""The course's grading, under its earlier name: :mod:`quadgait.course` has it now.

``quadgait.assignments.grade`` and ``grade_notebook`` are
:func:`quadgait.course.gradebook.grade` and
:func:`quadgait.course.gradebook.grade_notebook`. ``calls_any``, the
package-call check that ran in the student's own kernel, is gone: each
question declares the package functions its answer must not call, and the
monitor of :mod:`quadgait.course.monitor` records their calls where the
student's code cannot switch it off.
"""

from .course.gradebook import DEFAULT_AUTOGRADER, TIMEOUT, grade, grade_notebook

__all__ = ["DEFAULT_AUTOGRADER", "TIMEOUT", "grade", "grade_notebook"]
