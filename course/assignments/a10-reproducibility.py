# %% [raw]
# # COURSE
# title: Where the swinging feet go
# chapters: 10 (reproducibility) and 3 (one stride)
# goal: Measure the ground clearance of the swinging feet from a simulated stride, and explain what it says about the model's published gaits.
# prerequisites: Chapters 3 and 10; NumPy masking.
# minutes: 45
# seconds: 3
# grader_setup: |
#   import numpy as np
#   import quadgait as qg
#   atlas = qg.cached_atlas()

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a10-reproducibility
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Where the swinging feet go
#
# A swinging leg keeps its rest length and does not interact with the
# ground, so its foot may pass below ground level. `qg.simulate(z,
# samples=800)` returns a trajectory whose `foot` array has shape
# `(samples, 4, 2)` (the $x, y$ of each foot, legs LH, LF, RH, RF), whose
# `contacts` array `(samples, 4)` says which legs are on the ground, and whose
# `t` and `T` give the sample times and the period.

# %%
import numpy as np

import quadgait as qg

atlas = qg.cached_atlas()

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 5
# forbid: [qg.clearance, qg.early_crossings, quadgait.analysis.admissible.measure]

# %% [markdown]
# **The lowest swinging foot.** Write `lowest_swing_foot(z)`: the smallest
# height of a foot that is not on the ground, over one stride simulated with
# 800 samples. Compute `clearance_8` for pronking at apex speed 8
# (`qg.find_pronking(8.0)`). Do not use `qg.clearance`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def lowest_swing_foot(z):
    # BEGIN SOLUTION
    tr = qg.simulate(z, samples=800)
    heights = np.where(tr.contacts, np.inf, tr.foot[..., 1])
    return float(heights.min())
    # END SOLUTION


clearance_8 = lowest_swing_foot(qg.find_pronking(8.0))
print(clearance_8)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: lowest_swing_foot must return a number below the rest height of a hip (1.5).
""" # END TEST CONFIG
assert float(lowest_swing_foot(qg.find_pronking(2.0))) < 1.5

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: clearance_8 is not the lowest swinging foot on pronking at speed 8 (exclude the feet on the ground; a foot below the ground has a negative height).
""" # END TEST CONFIG
want = REF["clearance_8"]
assert abs(clearance_8 - want) < 1e-6

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 3
failure_message: lowest_swing_foot is wrong on a bounding gait.
""" # END TEST CONFIG
want = REF["clearance_BG6"]
assert abs(lowest_swing_foot(atlas.point("BG", 6.0)) - want) < 1e-6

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
# **What a negative clearance means.** Find when in the stride and which
# foot is lowest. What does a negative clearance mean for a simulation that
# would start a stance at the first ground contact of any foot, and how does
# the book replay the published gaits instead? Is the model wrong?

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** On pronking at speed 8 the lowest foot is the left hind
# one (all four swing alike) at the apex, $t = 0$ or $T$: in mid-flight the
# legs swing through the vertical under the hips while the hips are less
# than one leg length above the ground, so the feet pass 0.12 below it. A simulation that starts a stance at the first ground
# contact would make that leg touch down early, in the middle of its swing,
# and produce another motion altogether: it cannot reproduce the published
# gaits. The book's replay allows each leg one touchdown per stride, after
# its foot has come back above the ground. The model is not wrong but
# idealised: real animals flex (retract) the swinging leg, which the
# constant-length massless leg stands for.
#
# **Rubric**
# - 1 point: the lowest foot and when (at the apex, legs vertical under hips lower than one leg length), found from the simulation.
# - 1 point: a first-contact rule would trigger an early touchdown and change the gait; the replay allows one touchdown per leg per stride after the foot rises again.
# - 1 point: the model idealises leg retraction, as animals flex their legs; the gaits are solutions of the model.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
