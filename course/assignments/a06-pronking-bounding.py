# %% [raw]
# # COURSE
# title: Duty factors and the first junction
# chapters: 5 (continuation, branch points) and 6 (pronking and bounding)
# goal: Read a gait's footfall from its event times, and follow a junction when a body parameter changes.
# prerequisites: Chapters 5 and 6.
# minutes: 60
# seconds: 5

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a06-pronking-bounding
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Duty factors and the first junction
#
# A leg's **duty factor** is the fraction of the stride it spends on the
# ground: $((\mathrm{lo} - \mathrm{td}) \bmod T)/T$, with its touchdown and
# lift-off times from `Z` (entries 13 to 20: `td_LH, lo_LH, td_LF, lo_LF,
# td_RH, lo_RH, td_RF, lo_RF`) and the period $T$ = `Z[21]`. The modulo
# matters: a leg that is on the ground at $t = 0$ lifts off before it touches
# down.

# %%
import numpy as np

import quadgait as qg
from quadgait.gaits.problems import GaitProblem

atlas = qg.cached_atlas()  # all gait families of the default body (built once, then cached)

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 4
# forbid: [qg.footfall, quadgait.gaits.families.fine_label, quadgait.gaits.families.footfall_sequence]

# %% [markdown]
# **Duty factors.** Write `duty_factor(z, leg)`, the duty factor of leg
# `leg` (0 to 3 for LH, LF, RH, RF). Then compute `duty_BG`, the duty factor
# of the left hind leg of the BG gait closest to apex speed 6
# (`atlas.point("BG", 6.0)`), and compare it with pronking's at the same
# speed.

# %% [raw]
# # BEGIN SOLUTION

# %%
def duty_factor(z, leg):
    # BEGIN SOLUTION
    td, lo, T = z[13 + 2 * leg], z[14 + 2 * leg], z[21]
    return float(np.mod(lo - td, T) / T)
    # END SOLUTION


duty_BG = duty_factor(atlas.point("BG", 6.0), 0)
print(duty_BG, duty_factor(atlas.point("PF", 6.0), 0))

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: duty_factor must return a number between 0 and 1.
""" # END TEST CONFIG
assert 0 < duty_factor(atlas.point("BG", 6.0), 0) < 1

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: duty_BG is not the left hind duty factor of BG near speed 6.
""" # END TEST CONFIG
want = REF["duty_BG"]
assert abs(duty_BG - want) < 1e-6

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: duty_factor is wrong on footfalls whose stance wraps across t = 0 (use the modulo).
""" # END TEST CONFIG
ok_ = []
for td_, lo_, T_, want_ in REF["duty_cases"]:
    z_ = np.zeros(22)
    z_[[13, 15, 17, 19]], z_[[14, 16, 18, 20]], z_[21] = td_, lo_, T_
    ok_.append(close([duty_factor(z_, i) for i in range(4)], want_, 1e-9))
assert all(ok_)

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 3
# forbid: [quadgait.gaits.branching.first_pronking_branch_point, qg.cached_atlas, qg.build_atlas, qg.load_atlas, cache]

# %% [markdown]
# **The junction against the torso inertia.** Write `junction_a(p)`, the
# apex speed of the first branch point on pronking for the body `p` (a
# `qg.Params`): continue pronking from speed 3 with `GaitProblem(p, "both")`
# (start from `qg.find_pronking(3.0, params=p)`) and `qg.continuation`,
# stopping at the first branch point
# (`qg.ContinuationOptions(p_max=8.0, stop_at_bp=True)`; the branch's
# `of_kind("bp")` lists them). Then compute `junction_A` for stiffer legs,
# $k = [[k=12.5]]$: `junction_A = junction_a(qg.Params(k=[[k=12.5]]))`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def junction_a(p):
    # BEGIN SOLUTION
    prob = GaitProblem(p, "both")
    u0 = prob.reduce(qg.find_pronking(3.0, params=p))
    options = qg.ContinuationOptions(p_max=8.0, stop_at_bp=True)
    branch = qg.continuation(prob, u0, prob.forward_tangent(u0), options)
    return float(branch.of_kind("bp")[0].z[0])
    # END SOLUTION


junction_A = junction_a(qg.Params(k=[[k=12.5]]))
print(junction_A)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: junction_A must be an apex speed between 3 and 8.
""" # END TEST CONFIG
assert 3 < float(junction_A) < 8

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: junction_A is not the first branch point on pronking for k = 12.5.
""" # END TEST CONFIG
want = REF["junction_A_k125"]
assert abs(junction_A - want) < 1e-5

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 1
failure_message: junction_a is wrong for another body (a stiffer swing spring, omega2 = 25).
""" # END TEST CONFIG
want = REF["junction_A_w25"]
assert abs(junction_a(qg.Params(omega2=25.0)) - want) < 1e-5

# %%
""" # BEGIN TEST CONFIG
hidden: true
personal: true
points: 0
failure_message: junction_A is not junction A of your own body's k (the number your notebook gives).
""" # END TEST CONFIG
assert abs(junction_A - REF["junction_A_k125"]) < 1e-5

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
# **Why?** Compare `junction_A` with the junction A of the default body (in
# `atlas.junctions`), and compute `junction_a` for a torso of another pitch
# inertia, $J = [[J=1.5]]$, too. Which of the two changes moves junction A? Explain
# why, and say whether you expect the junctions on the bounding families to
# move with $J$.

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** Stiffer legs move A to a lower speed; the pitch inertia
# does not move it at all (to the continuation's accuracy). On pronking the
# torso does not pitch ($\varphi = \dot\varphi = 0$ throughout the stride),
# so $J$ multiplies a zero acceleration and drops out of the pronking family
# and of its Jacobian in the directions that decide this branch point, where
# the legs' swing becomes critical together; the leg stiffness sets the
# stance itself (its duration and the legs' sweep), so it moves A. On the
# bounding families the torso pitches, the torque balance
# $J\ddot\varphi = \dots$ involves $J$, and their junctions do move.
#
# **Rubric**
# - 1 point: observes that A moves with k (to lower speed for stiffer legs) and not with J.
# - 1 point: the reason: pronking has no pitch motion, so J does not enter its dynamics, while k shapes the stance.
# - 1 point: predicts that the junctions on pitching (bounding) families move with J, with the reason.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
