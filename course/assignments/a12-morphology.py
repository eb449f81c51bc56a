# %% [raw]
# # COURSE
# title: Move the centre of mass
# chapters: 12 (morphology) and 9 (the atlas)
# goal: Find the condition for fore-aft balance, build the atlas of another body, and judge how the gait picture depends on body proportions.
# prerequisites: Chapters 9 and 12; torques about the centre of mass.
# minutes: 90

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
# midway. With $l_b = 0.45$ the hip is closer to the COM than the shoulder:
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


print(balanced_kr_of(0.45))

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

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 0
failure_message: "Zero for this question: balanced_kr_of calls the package's balanced_kr; the assignment is to derive it."
""" # END TEST CONFIG
from quadgait import params as _params
from quadgait.assignments import calls_any
assert not calls_any([_params.balanced_kr], balanced_kr_of, 0.45)

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 2

# %% [markdown]
# **The atlas of the new body.** Build the atlas of the body with
# $l_b = 0.45$ and the balancing $k_r$
# (`qg.build_atlas(qg.Params(lb=0.45, kr=...), progress=False)`, a few
# seconds) and list its families, sorted: `families_045`.

# %% [raw]
# # BEGIN SOLUTION

# %%
moved = qg.build_atlas(qg.Params(lb=0.45, kr=balanced_kr_of(0.45)), progress=False)
families_045 = sorted(moved.families)  # SOLUTION
default = qg.cached_atlas()
for j in moved.junctions:
    print(j.name, j.parent, "->", j.child, round(float(j.z[0]), 3))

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
# where it was to the continuation's accuracy: pronking does not pitch, and
# with balanced torques the stance of all four legs together is the same
# vertical bounce, so the swing modes that become critical there are
# unchanged. Several rows carry the letter A because every family born at
# the multiple point A ends there; they all have the same speed. The
# junctions on the pitching families (B to G) move by a few hundredths to a
# tenth in speed, because the fore-aft asymmetry of lever arms and
# stiffnesses changes how the torso pitches in bounding and which pair's
# split becomes critical first. Most quadrupeds carry their COM forward,
# nearer the shoulders (dogs and horses about 60 % of body weight on the
# forelimbs): in the model's terms $l_b > 0.5$. A next computation: follow
# each junction continuously in $l_b$ (the junction paths of chapter 12) and
# relate their slopes to the pitch amplitude of the parent family.
#
# **Rubric**
# - 1 point: all nine families survive (or an accurate statement from the student's atlas).
# - 1 point: A does not move, with the reason (no pitch on pronking; balanced torques).
# - 1 point: the junctions B to G move, with amounts and directions read from the two atlases.
# - 1 point: notices and explains the repeated letters (families ending at the multiple point A, same speed).
# - 1 point: correct statement on real animals (COM forward, more weight on the forelimbs, lb > 0.5 here).
# - 1 point: a concrete, feasible next computation that could test the explanation.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
