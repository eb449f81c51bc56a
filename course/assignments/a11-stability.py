# %% [raw]
# # COURSE
# title: Stable pronking, and where it ends
# chapters: 12 (stability) and 4 (the return map)
# goal: Compute Floquet multipliers, separate the trivial one, locate a loss of stability by bisection, and explain how a model that conserves energy can have attracting gaits.
# prerequisites: Chapters 4 and 12; eigenvalues; bisection.
# minutes: 90
# seconds: 4

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a11-stability
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Stable pronking, and where it ends
#
# `qg.floquet(z)` returns the twelve Floquet multipliers of a gait (the
# eigenvalues of the return map's Jacobian on the apex section), sorted by
# decreasing modulus. One of them is 1 up to rounding: moving along the
# family is neither damped nor amplified. A gait is stable when all the
# others are inside the unit circle.
#
# This assignment takes a body with stiffer legs than the book's, $k = 12$
# (the book's body has 10): `body` below. Pass it to every function that
# takes `params`.

# %%
import numpy as np

import quadgait as qg

body = qg.Params(k=12.0)

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 3
# forbid: [quadgait.analysis.stability.nontrivial, quadgait.atlas.core.Atlas.largest_multiplier]

# %% [markdown]
# **The trivial multiplier.** Write `largest_nontrivial(mu)`: the largest
# modulus among the multipliers `mu` once the one closest to 1 is removed.
# Compute `mu_max_2` for pronking of `body` at apex speed 2.

# %% [raw]
# # BEGIN SOLUTION

# %%
def largest_nontrivial(mu):
    # BEGIN SOLUTION
    mu = np.asarray(mu)
    rest = np.delete(mu, int(np.argmin(np.abs(mu - 1))))
    return float(np.abs(rest).max())
    # END SOLUTION


mu_max_2 = largest_nontrivial(qg.floquet(qg.find_pronking(2.0, params=body), params=body))
print(mu_max_2)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: largest_nontrivial([1.0, 0.5, 0.2]) should be 0.5.
""" # END TEST CONFIG
assert abs(largest_nontrivial(np.array([1.0, 0.5, 0.2])) - 0.5) < 1e-12

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: largest_nontrivial is wrong when the trivial multiplier is not the first, or when a larger one lies outside the circle.
""" # END TEST CONFIG
assert all(abs(largest_nontrivial(np.array(m_)) - want_) < 1e-12 for m_, want_ in REF["mu_cases"])

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 1
failure_message: mu_max_2 is not the largest non-trivial multiplier modulus of pronking of the body at speed 2.
""" # END TEST CONFIG
want = REF["mu_max_2"]
assert abs(mu_max_2 - want) < 1e-6

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 3
# forbid: [qg.cached_atlas, qg.build_atlas, qg.load_atlas, quadgait.analysis.stability.stability_changes, quadgait.analysis.stability.locate_change, quadgait.atlas.core.Atlas.stable, cache]

# %% [markdown]
# **Where slow pronking stops being stable.** Pronking of `body` is stable
# at low speed (at 0.3, say) and unstable at speed 1. Find `stable_limit`,
# the apex speed where it loses stability, to within $10^{-6}$, by bisection
# on the speed with `qg.find_pronking(dx, params=body)`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def mu_of(dx):
    return largest_nontrivial(qg.floquet(qg.find_pronking(dx, params=body), params=body))


# BEGIN SOLUTION
lo, hi = 0.3, 1.0
while hi - lo > 1e-6:
    mid = (lo + hi) / 2
    lo, hi = (mid, hi) if mu_of(mid) < 1 else (lo, mid)
stable_limit = (lo + hi) / 2
# END SOLUTION
print(stable_limit)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: stable_limit must be a speed between 0 and 1.
""" # END TEST CONFIG
assert 0 < float(stable_limit) < 1

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 3
failure_message: stable_limit is not where pronking of the body loses stability (to 1e-6).
""" # END TEST CONFIG
want = REF["pf_stable_limit"]
assert abs(stable_limit - want) < 2e-6

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q3
# points: 1
# forbid: none
# why: "a count read off the multipliers of the package's Floquet analysis, which the question hands out"

# %% [markdown]
# **Zero multipliers.** How many of pronking's multipliers at speed 2 are
# zero to rounding (modulus below $10^{-8}$)? Call it `n_zero`.

# %% [raw]
# # BEGIN SOLUTION

# %%
n_zero = int(np.sum(np.abs(qg.floquet(qg.find_pronking(2.0))) < 1e-8))  # SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 1
failure_message: n_zero is not the number of zero multipliers of pronking at speed 2.
""" # END TEST CONFIG
assert n_zero == REF["n_zero_2"]

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q4
# manual: true
# points: 5

# %% [markdown]
# **Open question: attraction without friction.** The model conserves
# energy along every stride, and in a conservative (Hamiltonian) system the
# multipliers come in pairs $\mu, 1/\mu$ and phase-space volume is kept, so
# no gait could be asymptotically stable. Yet slow pronking is. Explain what
# breaks the conservative picture here, connect it with your `n_zero`, and
# check your explanation numerically (for example through the product or the
# moduli of the multipliers). What would you expect if the legs had a small
# mass?

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** Energy is conserved, but phase-space volume is not: at
# touchdown the massless leg's angular rate is reset to whatever the
# foot-fixed constraint requires, whatever it was before, and in flight the
# swing legs' state is slaved to the torso. The return map therefore
# forgets the legs' rates: it maps the 12-dimensional section onto a
# lower-dimensional set, its Jacobian has a null space, and four
# multipliers are exactly zero (one per leg's rate). The product of the
# multipliers, the Jacobian's determinant, is therefore zero rather than
# one, and nothing forces the pairing $\mu, 1/\mu$; the remaining
# multipliers are free to lie inside the circle, as they do for slow pronking
# (the largest non-trivial moduli are below 1 while energy stays exactly
# constant). With a small leg mass, the touchdown would be an impact that
# dissipates the foot's kinetic energy; the zero multipliers would become
# small but non-zero and energy would be lost at each touchdown, so a real
# machine would need an energy source (and would have asymptotically stable
# gaits for a physical reason).
#
# **Rubric**
# - 1 point: volume is not conserved even though energy is (a map need not be symplectic here).
# - 1 point: the touchdown reset of the massless legs (rates set by the constraint) and slaved swing legs remove dimensions.
# - 1 point: connects with the four zero multipliers and a zero determinant (numerical check shown).
# - 1 point: explains that pairs mu, 1/mu are not required, so multipliers inside the circle are possible, with the numbers for slow pronking.
# - 1 point: a sensible expectation for a small leg mass (impact loss, small but non-zero multipliers, energy input needed).

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
