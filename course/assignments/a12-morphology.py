# %% [raw]
# # COURSE
# title: Move the centre of mass
# chapters: 12 (morphology) and 9 (the atlas)
# goal: Find the condition for fore-aft balance, build the atlas of another body, and judge how the gait picture depends on body proportions.
# prerequisites: Chapters 9 and 12; torques about the centre of mass.
# minutes: 90
# seconds: 8

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a12-morphology
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Move the centre of mass
#
# The hip is $l_b L$ behind the centre of mass (COM) and the shoulder
# $(1-l_b)L$ ahead of it. The default body has $l_b = 0.5$: the COM is
# midway. With $l_b = [[lb=0.45]]$ the hip is closer to the COM than the shoulder:
# the COM has moved **back**, towards the hind legs. Hopping in place (all
# legs vertical, no pitch) exists only if the two pairs' torques about the
# COM cancel.

# %%
import numpy as np

import quadgait as qg

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 4
# forbid: [qg.balanced_kr, qg.is_balanced, quadgait.gaits.primaries.reference_params]

# %% [markdown]
# **Balance.** A hind leg has stiffness $2k\,k_r/(1+k_r)$, a front leg
# $2k/(1+k_r)$. Write `balanced_kr_of(lb)`, the stiffness ratio $k_r$ for
# which the hind and front torques about the COM cancel when all legs are
# vertical and equally compressed. Do not use the package's `balanced_kr`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def balanced_kr_of(lb):
    # BEGIN SOLUTION
    # lb * k_hind = (1 - lb) * k_front, and k_hind / k_front = kr
    return (1 - lb) / lb
    # END SOLUTION


print(balanced_kr_of([[lb=0.45]]))

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: the default body (lb = 0.5) is balanced with kr = 1.
""" # END TEST CONFIG
assert abs(balanced_kr_of(0.5) - 1) < 1e-12

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 4
failure_message: balanced_kr_of is wrong away from lb = 0.5 (which pair must be stiffer when the COM moves back?).
""" # END TEST CONFIG
assert all(abs(balanced_kr_of(lb_) - want_) < 1e-9 for lb_, want_ in REF["kr_cases"])

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [markdown]
# The atlas of the body with $l_b = [[lb=0.45]]$ and the stiffness ratio your
# `balanced_kr_of` gives (a few seconds), and the book's atlas beside it:

# %%
moved = qg.build_atlas(qg.Params(lb=[[lb=0.45]], kr=balanced_kr_of([[lb=0.45]])), progress=False)
default = qg.cached_atlas()
for j in moved.junctions:
    print(j.name, j.parent, "->", j.child, round(float(j.z[0]), 3))

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 2
# forbid: none
# why: "the question reads the atlas that the cell above builds with the package"

# %% [markdown]
# **The families of the new body.** List the families of `moved`, sorted:
# `families_045`.

# %% [raw]
# # BEGIN SOLUTION

# %%
families_045 = sorted(moved.families)  # SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: families_045 must be a sorted list of gait labels.
""" # END TEST CONFIG
assert list(families_045) == sorted(families_045) and set(families_045) <= set(qg.FAMILIES)

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: families_045 is not the list of families of the lb = 0.45 body.
""" # END TEST CONFIG
assert list(families_045) == REF["families_045"]

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q3
# manual: true
# points: 6

# %% [markdown]
# **Open question: what moves, and why.** Compare the junctions of the two
# atlases (`moved.junctions` and `default.junctions`; a letter may appear on
# several rows, one per family that meets there). Which junctions move, by
# how much and in which direction, and which do not? Explain the pattern
# from the model: what changes in the hind and front legs' roles when the
# COM moves back and the hind legs become stiffer? Where do real
# quadrupeds carry their COM, and what would you compute next to test an
# explanation of your own?

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** All nine families survive. Junction A on pronking stays
# at 4.434 to the continuation's accuracy: pronking does not pitch, and
# with balanced torques the four legs still bounce together, so nothing that
# decides A has changed. The letter A appears on several rows because every
# half-bound family is reached through B to E and ends on the multiple point
# A, all at the same speed. The junctions on the pitching families move by
# tenths, and in a pattern: on the gathered side they move to higher speed
# (B from 4.51 to 5.33, D from 5.65 to 6.09, F from 5.91 to 6.13), on the
# extended side to lower speed (E from 4.83 to 4.47, C from 6.05 to 5.69, G
# from 6.14 to 5.94), and a second BG-HG junction appears near speed 10.
# One explanation, to be tested: moving the COM back shortens the hind lever arm and stiffens the hind
# legs, so in bounding the hind stance pitches the torso less and the front
# stance more; the gathered and extended bounds, whose pitch motions are
# opposite, are pushed in opposite directions, and so are the speeds at
# which their leg pairs' symmetric stance becomes unstable and splits. Real
# quadrupeds carry their COM forward, nearer the shoulders (dogs and horses
# put about 60 % of their weight on the forelimbs): $l_b > 0.5$ in this
# model. A test of the explanation: follow each junction continuously in
# $l_b$ (the junction paths of chapter 12) on both sides of 0.5 and check
# that gathered and extended junctions move in opposite directions, and
# compare with the pitch amplitude of BG and BE at the junction.
#
# **Rubric**
# - 1 point: all nine families survive (or an accurate statement from the student's atlas).
# - 1 point: A does not move, with the reason (no pitch on pronking; balanced torques).
# - 1 point: the junctions B to G move by tenths, gathered ones (B, D, F) up and extended ones (C, E, G) down, read from the two atlases.
# - 1 point: notices and explains the repeated letters (families ending at the multiple point A, same speed; the second B).
# - 1 point: correct statement on real animals (COM forward, more weight on the forelimbs, lb > 0.5 here).
# - 1 point: a concrete, feasible next computation that could test the explanation.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
