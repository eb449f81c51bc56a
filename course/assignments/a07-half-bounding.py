# %% [raw]
# # COURSE
# title: Where a family turns back
# chapters: 7 (half-bounding) and 5 (folds)
# goal: Find a fold of a gait family from its computed points, refine it between them, and explain what a fold means for continuation.
# prerequisites: Chapters 5 and 7; polynomial fitting with NumPy.
# minutes: 45
# seconds: 3
# atlases: [{omega2: 22.0}]

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a07-half-bounding
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Where a family turns back
#
# The gathered half-bound HG is born at junction B on BG and first runs
# towards lower speeds, then turns back: it has a **fold** in apex speed.
# This assignment takes a body with a stiffer swing spring than the book's,
# $\omega^2 = 22$ (the book's body has 20). `hg` holds the points of its HG
# family in order along the family, one `Z` per row (apex speed in column
# 0); building that body's atlas takes a few seconds the first time.

# %%
import numpy as np

import quadgait as qg

body = qg.Params(omega2=22.0)
hg = qg.cached_atlas(body).families["HG"]

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 2
# forbid: none
# why: "the answer is read off the handed-out points with NumPy; no package function returns it"

# %% [markdown]
# **The slowest point.** Find `fold_speed`, the smallest apex speed among
# the HG points, and the index `i_fold` of that point.

# %% [raw]
# # BEGIN SOLUTION

# %%
i_fold = int(np.argmin(hg[:, 0]))  # SOLUTION
fold_speed = hg[i_fold, 0]  # SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: fold_speed must be the apex speed of HG point i_fold.
""" # END TEST CONFIG
assert abs(fold_speed - hg[i_fold, 0]) < 1e-12

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: fold_speed is not the smallest apex speed on HG.
""" # END TEST CONFIG
want = REF["fold_HG"]
assert abs(fold_speed - want) < 1e-9

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 3
# forbid: [qg.cached_atlas, qg.build_atlas, qg.load_atlas, cache]

# %% [markdown]
# **Between the points.** The true fold lies between computed points. Fit a
# parabola to the apex speed of the three points around `i_fold`, as a
# function of the arclength $s$ between them (the distance in $Z$), and take
# its vertex: `fold_refined`.

# %% [raw]
# # BEGIN SOLUTION

# %%
# BEGIN SOLUTION
three = hg[i_fold - 1 : i_fold + 2]
s = np.cumsum(np.r_[0, np.linalg.norm(np.diff(three, axis=0), axis=1)])
a, b, c = np.polyfit(s, three[:, 0], 2)
fold_refined = c - b**2 / (4 * a)
# END SOLUTION
print(fold_speed, fold_refined)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: fold_refined must be a number within 0.05 of fold_speed.
""" # END TEST CONFIG
assert abs(float(fold_refined) - fold_speed) < 0.05

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 3
failure_message: fold_refined is not the vertex of a parabola through the three points around the slowest one (it should be a little below fold_speed).
""" # END TEST CONFIG
want = REF["fold_HG_refined"]
assert abs(fold_refined - want) < 1e-6 and fold_refined <= fold_speed + 1e-12

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q3
# manual: true
# points: 3

# %% [markdown]
# **What a fold does.** Print the apex-speed steps between successive points
# around the fold (`np.diff(hg[i_fold - 3 : i_fold + 4, 0])`). What happens to
# the speed component of the family's tangent at the fold, why can a
# continuation in speed alone not pass it, and how does the arclength
# continuation get round it?

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** The steps change sign at the fold: the speed component of
# the tangent goes through zero there (the family is vertical in a plot
# against speed). A continuation that fixes the speed and solves for the rest
# would need the Jacobian with the speed column removed to be invertible, and
# at a fold it is singular: two gaits of the family merge and disappear as
# the speed decreases. The arclength condition parametrises the family by its
# length instead, which keeps growing through the fold, so the bordered
# system stays regular and the continuation turns round.
#
# **Rubric**
# - 1 point: the speed steps change sign; the tangent's speed component is zero at the fold.
# - 1 point: fixing speed fails there (singular reduced Jacobian; two solutions merge and vanish).
# - 1 point: arclength (pseudo-arclength) parametrisation passes the fold because the arclength keeps increasing.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
