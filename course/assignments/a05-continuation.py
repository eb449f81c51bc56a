# %% [raw]
# # COURSE
# title: Fixed secant steps against adaptive steps
# chapters: 5 (continuation)
# goal: Implement the paper's continuation (secant predictor, pseudo-arclength corrector, fixed step) and compare its cost with the adaptive continuation of the package.
# prerequisites: Chapter 5 (reduced coordinates of a symmetric family, the corrector); chapter 4.
# minutes: 60
# seconds: 6

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a05-continuation
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Fixed secant steps against adaptive steps
#
# The paper follows a family with a fixed step $d$: predict along the secant
# through the last two points, then correct with Newton's method on the
# residual plus the pseudo-arclength condition. Work in the **reduced
# coordinates** of pronking (chapter 5): `prob = GaitProblem(symmetry="both")`
# keeps only the coordinates that pronking's symmetries leave free;
# `u = prob.reduce(z)` maps a `Z` to them, `prob.parameter(u)` is the apex
# speed, and `correct(prob.evaluate, u_pred, direction)` is the corrector
# (its result's `.u` is the corrected point, `.converged` says whether it
# converged). The step $d$ is measured in these coordinates, so the number of
# points depends on them: with the full 22 coordinates it would differ.

# %%
import numpy as np

import quadgait as qg
from quadgait.engine.corrector import correct
from quadgait.gaits.problems import GaitProblem

prob = GaitProblem(symmetry="both")

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 5
# forbid: [qg.continuation]

# %% [markdown]
# **The secant continuation.** Write `secant_points(d, start, stop)` that
# starts at `u0 = prob.reduce(qg.find_pronking(start))`, takes its first step
# along `prob.forward_tangent(u0)`, then steps along the unit secant, each
# prediction at distance `d` and corrected, and stops at the first point whose
# apex speed is at least `stop`. It returns the list of points, `u0` and that
# last one included. Do not use `qg.continuation`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def secant_points(d, start, stop):
    # BEGIN SOLUTION
    u0 = prob.reduce(qg.find_pronking(start))
    t = prob.forward_tangent(u0)
    points = [u0, correct(prob.evaluate, u0 + d * t, t).u]
    while prob.parameter(points[-1]) < stop:
        secant = (points[-1] - points[-2]) / np.linalg.norm(points[-1] - points[-2])
        points.append(correct(prob.evaluate, points[-1] + d * secant, secant).u)
    return points
    # END SOLUTION


n_secant = len(secant_points(0.1, 1.0, 8.0))
print(n_secant)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: secant_points(0.5, 1.0, 2.0) must return a list of points that starts at speed 1 and ends at speed 2 or more.
""" # END TEST CONFIG
pts_ = secant_points(0.5, 1.0, 2.0)
assert abs(prob.parameter(pts_[0]) - 1) < 1e-9 and prob.parameter(pts_[-1]) >= 2 and prob.parameter(pts_[-2]) < 2

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: n_secant (d = 0.1 from speed 1 to 8) is not the number of points of the fixed secant continuation.
""" # END TEST CONFIG
want = REF["n_secant"]
assert n_secant == want

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 3
failure_message: secant_points gives the wrong number of points for another step and range (d = 0.2 from 1 to 5).
""" # END TEST CONFIG
want = REF["n_secant_02"]
assert len(secant_points(0.2, 1.0, 5.0)) == want

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# manual: true
# points: 3

# %% [markdown]
# **Fixed against adaptive.** Run the adaptive continuation over the same
# range, `qg.continuation(prob, u0, t, qg.ContinuationOptions(p_max=8.0))`,
# and count its points. Which needs fewer, and why? What would go wrong with
# a fixed step much larger than 0.1 near a fold or a branch point?

# %%
u0 = prob.reduce(qg.find_pronking(1.0))
adaptive = qg.continuation(prob, u0, prob.forward_tangent(u0), qg.ContinuationOptions(p_max=8.0))
print(len(adaptive.points), "adaptive points against", n_secant)

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** The adaptive continuation needs less than half as many
# points: pronking is nearly straight in these coordinates, and the adaptive
# rule lengthens the step while the corrector converges in few iterations,
# whereas the fixed step pays 0.1 everywhere. A large fixed step would skip
# past a fold (the corrector may land on the other side or fail) and jump
# over branch points without noticing the sign change of a test function,
# or land on another branch where two cross.
#
# **Rubric**
# - 1 point: the counts, with the adaptive one smaller.
# - 1 point: why: the step grows where the family is smooth and straight (few corrector iterations), shrinks only where needed.
# - 1 point: the risk of large fixed steps: missing folds or branch points, converging onto another branch, or corrector failure.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
