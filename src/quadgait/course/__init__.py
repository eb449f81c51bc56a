"""Grading the course's assignments: a class's notebooks in, a gradebook and feedback out.

Each submission runs in a sandbox of its own (:mod:`.sandbox`): a Jupyter
kernel that cannot read the hidden tests, the reference values, the
autograder, the other submissions or the gradebook, cannot start a process,
and ends with every process of its sandbox when its grading ends. The
grader (this process) sends it the cells one at a time, each with its own
time limit (:mod:`.kernel`), reads the student's variables and calls the
student's functions on hidden cases through a narrow channel of plain data
(:mod:`.wire`), and decides every test itself, outside the sandbox. A
monitor armed in the kernel before the first cell (:mod:`.monitor`)
records calls of the package functions a question's answer must not call;
a static reading of the student's cells (:mod:`.scan`) flags the
constructs that could hide such a call.

Modules: :mod:`.wire` (plain data), :mod:`.seccomp` (the process filter),
:mod:`.monitor`, :mod:`.instrument` and :mod:`.boot` (what runs inside the sandbox),
:mod:`.sandbox` (bubblewrap), :mod:`.watch` (inotify), :mod:`.kernel` (the
grader's side of one kernel), :mod:`.scan` (the static reading),
:mod:`.spec` (an assignment's autograder), :mod:`.runner` (one submission),
:mod:`.gradebook` (a class), :mod:`.teacher` (the teacher's files: deadline,
collected times, hand-graded points, roster), :mod:`.packet` (the TA's
pages of answers to grade by hand) and :mod:`.personal` (a body of its own
for every student, and the references that depend on it). It imports the
rest of the package for the model's ``Params`` (plain data), the cache
folders and, in :mod:`.personal`, the functions that compute a student's
references.

May import: every subpackage below it (:mod:`quadgait.atlas` and what it
builds on) and the package's helpers; the assignments' notebooks use the
whole package.
"""
