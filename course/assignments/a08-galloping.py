# %% [raw]
# # COURSE
# title: Transverse and rotary gallops
# chapters: 8 (galloping)
# goal: Turn event times into a footfall sequence, classify gallops as biologists do (Hildebrand's transverse and rotary gallops), and reason about mirror images of a gait.
# prerequisites: Chapter 8; sorting with NumPy.
# minutes: 75
# seconds: 3
# grader_setup: |
#   import numpy as np
#   import quadgait as qg
#   LEGS = ["LH", "LF", "RH", "RF"]
#   atlas = qg.cached_atlas()

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a08-galloping
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Transverse and rotary gallops
#
# In a gallop neither pair of legs lands together. Biologists (Hildebrand)
# tell gallops apart by the order of the footfalls: going round the stride,
# the two hind feet land one after the other, then the two front feet. In a
# **transverse** gallop the first front foot to land is on the same side as
# the first hind foot (left hind, right hind, left fore, right fore: the
# footfalls cross the body); in a **rotary** gallop it is on the other side
# (left hind, right hind, right fore, left fore: they go round). The legs are
# always in the order LH, LF, RH, RF, and their touchdown times are
# `Z[13], Z[15], Z[17], Z[19]`, modulo the period `Z[21]`.

# %%
import numpy as np

import quadgait as qg

LEGS = ["LH", "LF", "RH", "RF"]
atlas = qg.cached_atlas()

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 3
# forbid: [quadgait.gaits.families.footfall_sequence, quadgait.gaits.families.fine_label, quadgait.atlas.core.Atlas.fine_labels]

# %% [markdown]
# **The footfall sequence.** Write `footfall_order(td, T)` that takes the
# four touchdown times `td` (in the order LH, LF, RH, RF) and the period
# `T`, and returns the four leg names in the order they land within one
# stride, starting from $t = 0$ (so times are taken modulo `T` first).

# %% [raw]
# # BEGIN SOLUTION

# %%
def footfall_order(td, T):
    # BEGIN SOLUTION
    phase = np.mod(np.asarray(td, dtype=float), T)
    return [LEGS[i] for i in np.argsort(phase, kind="stable")]
    # END SOLUTION


# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: footfall_order([0.1, 0.3, 0.2, 0.4], 1.0) should be ['LH', 'RH', 'LF', 'RF'].
""" # END TEST CONFIG
assert list(footfall_order([0.1, 0.3, 0.2, 0.4], 1.0)) == ["LH", "RH", "LF", "RF"]

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 3
failure_message: footfall_order is wrong on some footfalls (did you take the times modulo T?).
""" # END TEST CONFIG
assert all(list(footfall_order(td_, T_)) == want_ for td_, T_, want_ in REF["order_cases"])

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 4
# forbid: [quadgait.gaits.families.footfall_sequence, quadgait.gaits.families.fine_label, quadgait.atlas.core.Atlas.fine_labels]

# %% [markdown]
# **Which gallop?** Write `gallop_kind(td, T)` that reads the footfall
# sequence round the stride (cyclically: after the last footfall comes the
# first again) and returns
#
# - `"transverse"` when it has the two hind feet one after the other, then
#   the two front feet, and the first of the two front feet is on the
#   **same** side as the first of the two hind feet (LH, RH, LF, RF, or
#   RH, LH, RF, LF);
# - `"rotary"` when it has the two hind feet, then the two front feet, and
#   the first front foot is on the **other** side (LH, RH, RF, LF, or
#   RH, LH, LF, RF);
# - `"neither"` when no reading round the stride has the two hind feet
#   together followed by the two front feet (LH, LF, RH, RF, say).
#
# Then classify the GG gait near speed 5.8:
# `kind_GG = gallop_kind(z[[13, 15, 17, 19]], z[21])` with
# `z = atlas.point("GG", 5.8)`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def gallop_kind(td, T):
    # BEGIN SOLUTION
    order = footfall_order(td, T)
    ring = order + order
    for start in range(4):
        four = ring[start : start + 4]
        if [leg[1] for leg in four] == ["H", "H", "F", "F"]:
            return "transverse" if four[0][0] == four[2][0] else "rotary"
    return "neither"
    # END SOLUTION


z = atlas.point("GG", 5.8)
kind_GG = gallop_kind(z[[13, 15, 17, 19]], z[21])
print(footfall_order(z[[13, 15, 17, 19]], z[21]), kind_GG)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: gallop_kind must return one of "transverse", "rotary", "neither".
""" # END TEST CONFIG
assert gallop_kind([0.1, 0.3, 0.2, 0.4], 1.0) in ("transverse", "rotary", "neither")

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 3
failure_message: gallop_kind is wrong on some footfall patterns (read the sequence cyclically, and compare the sides of the first hind and first front foot).
""" # END TEST CONFIG
assert all(gallop_kind(td_, T_) == want_ for td_, T_, want_ in REF["kind_cases"])

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 1
failure_message: kind_GG is not the kind of the GG gait near speed 5.8.
""" # END TEST CONFIG
assert kind_GG == REF["kind_GG"]

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q3
# manual: true
# points: 5

# %% [markdown]
# **Open question: mirror gallops.** The model is symmetric under exchanging
# the two hind legs (and, separately, the two front legs). Build the mirror
# image of the GG gait near speed 6 by swapping the hind legs' angles, rates
# and event times in `Z`, check that it is a gait too (`qg.residual`), and
# classify it. What do the two exchanges do to the kind of a gallop, and what
# does this mean for a classification of gaits that uses the labels PF to GE
# only? Discuss which of the two kinds real fast quadrupeds use (horses,
# cheetahs), and whether this model could tell you why.

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** Swapping the hind legs (entries 5-6 with 9-10, 13-14 with
# 17-18) gives a gait with the same residual (to round-off) and the same
# label GG, but the hind feet now land in the other order: a transverse
# gallop becomes rotary and a rotary one transverse. Swapping the front legs
# does the same; swapping both pairs gives back the same kind (the left-right
# mirror of the whole gait). So each GG family has a transverse and a rotary
# member, which the nine labels cannot tell apart: a finer label (footfall
# order, which leg leads) is needed. Horses gallop transversely; cheetahs and
# greyhounds at top speed use the rotary gallop. In this planar model both
# are solutions with the same energy and speed, because the left and right
# legs act in the same plane; what chooses between them in animals
# (lateral stability, spine flexion, turning) is not in the model.
#
# **Rubric**
# - 1 point: builds the mirror correctly and shows its residual is tiny.
# - 1 point: the mirror has the other kind (transverse <-> rotary), and swapping both pairs keeps the kind.
# - 1 point: the nine labels cannot distinguish them; a finer footfall label is needed.
# - 1 point: correct biology (horse transverse; cheetah/greyhound rotary at speed).
# - 1 point: a reasoned statement of what the planar model can and cannot say about the choice.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
