# %% [raw]
# # COURSE
# title: Write the gait classifier
# chapters: 9 (the atlas) and 1 (gait names)
# goal: Turn the footfall definitions of the nine gait labels into a robust function, with event times compared modulo the period and within a tolerance.
# prerequisites: Chapters 1 and 9.
# minutes: 60
# seconds: 3

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a09-atlas
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Write the gait classifier
#
# The atlas names every gait by its footfall pattern: which touchdowns
# happen together (equal within a tolerance, modulo the period), and the
# sign of the apex pitch rate $\dot\varphi$ = `Z[4]`:
#
# | label | touchdown pattern |
# |---|---|
# | PF | pronking: all four legs together (no suffix; $\dot\varphi = 0$) |
# | B* | bounding: the two hind legs together, the two front legs together, hind and front apart |
# | F* | half-bound: the hind pair together, the front pair split |
# | H* | half-bound: the front pair together, the hind pair split |
# | G* | gallop: neither pair together |
#
# The suffix `*` is `G` (gathered suspension) when $\dot\varphi > 0$ and `E`
# (extended suspension) when $\dot\varphi < 0$. The touchdown times are
# `Z[13], Z[15], Z[17], Z[19]` for LH, LF, RH, RF, and the period is
# `Z[21]`. Two times $a$ and $b$ are "together" when their distance on the
# circle of length $T$, $\min(|a-b| \bmod T,\ T - |a-b| \bmod T)$, is at most
# the tolerance.

# %%
import numpy as np

import quadgait as qg

atlas = qg.cached_atlas()

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 6
# forbid: [qg.classify, quadgait.gaits.families.fine_label, quadgait.gaits.families.footfall_sequence, quadgait.gaits.problems.GaitProblem.label]

# %% [markdown]
# **The classifier.** Write `classify(z, tol=1e-6)` returning one of the
# nine labels. Check it on a gait of every family of the atlas
# (`atlas.point(label, dx)`). Do not use `qg.classify`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def classify(z, tol=1e-6):
    # BEGIN SOLUTION
    T = z[21]
    td = np.mod(z[[13, 15, 17, 19]], T)

    def together(a, b):
        d = abs(a - b) % T
        return min(d, T - d) <= tol

    hind, front = together(td[0], td[2]), together(td[1], td[3])
    if hind and front and together(td[0], td[1]):
        return "PF"
    base = "B" if hind and front else "F" if hind else "H" if front else "G"
    return base + ("G" if z[4] > 0 else "E")
    # END SOLUTION


for label in atlas.families:
    print(label, classify(atlas.point(label, 6.0)))

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: classify must return one of the nine labels, and PF for a pronking gait.
""" # END TEST CONFIG
assert classify(atlas.point("PF", 3.0)) == "PF"

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 6
failure_message: classify gives the wrong label on some hand-built footfall patterns (check every row of the table, both suffixes, and times that are equal modulo T).
""" # END TEST CONFIG
ok_ = []
for td_, T_, dphi_, want_ in REF["classify_cases"]:
    z_ = np.zeros(22)
    z_[[13, 15, 17, 19]], z_[21], z_[4] = td_, T_, dphi_
    ok_.append(classify(z_) == want_)
assert all(ok_)

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# manual: true
# points: 2

# %% [markdown]
# **Tolerances.** Why must the comparison be made modulo $T$, and what goes
# wrong if the tolerance is far too small (say $10^{-15}$) or far too large
# (say $0.1\,T$)?

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** Event times are phases on a circle: a touchdown at
# $t = T$ is the same event as one at $t = 0$, and a leg whose stance wraps
# across $t = 0$ may have its time stored either way, so two legs landing
# together can have times that differ by a multiple of $T$. A tolerance
# below the solver's accuracy (about $10^{-10}$ here) splits legs that land
# together into different events and turns pronking into a gallop; one as
# large as $0.1\,T$ merges genuinely separate footfalls of gaits near a
# junction (a half-bound with a small split reads as a bound).
#
# **Rubric**
# - 1 point: times are phases on a circle of length T (wrap-around, a stance across t = 0).
# - 1 point: too small splits equal events (solver accuracy); too large merges small but real splits near junctions.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
