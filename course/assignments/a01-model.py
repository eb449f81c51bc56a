# %% [raw]
# # COURSE
# title: The model in numbers
# chapters: 1 (the model)
# goal: Read the model's conventions (units, stiffness per leg, joint positions) and turn them into numbers and code.
# prerequisites: Chapter 1; NumPy arrays.
# minutes: 40

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a01-model
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # The model in numbers
#
# Everything in the model is dimensionless: the mass $M = 1$, gravity $g = 1$
# and the rest leg length $l_0 = 1$. Each of the four legs has stiffness $k$
# (default 10); the stiffness ratio $k_r$ moves stiffness between the hind and
# the front legs at constant total: a hind leg has $2k\,k_r/(1+k_r)$, a front
# leg $2k/(1+k_r)$. The hip is $l_b L$ behind the centre of mass (COM), the
# shoulder $(1-l_b)L$ ahead of it, along the torso, which is pitched by
# $\varphi$ (nose up positive) and has length $L = 1$.

# %%
import numpy as np

import quadgait as qg

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 2

# %% [markdown]
# **Standing still.** The body stands still on all four legs, upright
# ($\varphi = 0$, every leg vertical) with the default stiffness. At what
# height `y_static` is its COM? (The legs are massless, so the four springs
# carry the whole weight $Mg$.)

# %% [raw]
# # BEGIN SOLUTION

# %%
y_static = 1 - 1 / (4 * qg.Params().k)  # SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: y_static must be a number between 0 and 1 (a height in leg lengths, below the rest length).
""" # END TEST CONFIG
assert isinstance(y_static, (int, float)) and 0 < y_static < 1

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: y_static is not the standing height; each leg carries a quarter of the weight.
""" # END TEST CONFIG
want = REF["y_static"]
assert abs(y_static - want) < 1e-9

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 2

# %% [markdown]
# **Stiffness per leg.** For $k_r = 1.5$ (and $l_b = 0.4$, which balances it),
# what are the stiffnesses `k_hind` of one hind leg and `k_front` of one front
# leg? Compute them from the formulas above, not from the package.

# %% [raw]
# # BEGIN SOLUTION

# %%
# BEGIN SOLUTION
k, kr = 10.0, 1.5
k_hind = 2 * k * kr / (1 + kr)
k_front = 2 * k / (1 + kr)
# END SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: k_hind and k_front must be positive numbers that add up to 2k = 20.
""" # END TEST CONFIG
assert k_hind > 0 and k_front > 0 and abs(k_hind + k_front - 20) < 1e-9

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: k_hind or k_front is wrong; which of the two gets the factor kr?
""" # END TEST CONFIG
want = REF["leg_k"]
assert abs(k_hind - want[0]) < 1e-9 and abs(k_front - want[1]) < 1e-9

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q3
# points: 3

# %% [markdown]
# **Where the legs are attached.** Write a function `joints(x, y, phi, lb)`
# that returns the hip and the shoulder positions as two pairs
# `((x_hip, y_hip), (x_shoulder, y_shoulder))` for a torso of length $L = 1$
# whose COM is at $(x, y)$ and whose pitch is `phi`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def joints(x, y, phi, lb):
    # BEGIN SOLUTION
    c, s = np.cos(phi), np.sin(phi)
    hip = (x - lb * c, y - lb * s)
    shoulder = (x + (1 - lb) * c, y + (1 - lb) * s)
    return hip, shoulder
    # END SOLUTION


# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: on a level torso at the origin with lb = 0.5, the hip is at (-0.5, 0) and the shoulder at (0.5, 0).
""" # END TEST CONFIG
hip, shoulder = joints(0.0, 0.0, 0.0, 0.5)
assert np.allclose(hip, (-0.5, 0.0)) and np.allclose(shoulder, (0.5, 0.0))

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 3
failure_message: joints(...) is wrong on a pitched torso or with lb other than 0.5 (which way is nose up?).
""" # END TEST CONFIG
cases = REF["joint_cases"]
assert all(np.allclose(joints(*c[:4]), (c[4], c[5]), atol=1e-9) for c in cases)

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q4
# manual: true
# points: 3

# %% [markdown]
# **Massless legs.** The legs have no mass, yet a swinging leg follows an
# equation of motion (the limit $m \to 0$ of a foot of mass $m$ on a swing
# spring of stiffness $\omega^2 m l_0^2$). Explain in a few sentences why a
# swinging leg exerts no force on the torso, and what this means for where the
# swinging foot goes relative to the ground.

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** Every force on the foot (its inertia, gravity, the swing
# spring) is proportional to $m$, so the reaction it passes to the hip is of
# order $m$ and vanishes in the limit; what survives, after dividing by
# $m l_0^2$, is an equation for the leg's angle alone, driven by the torso's
# motion. Nothing in that equation knows about the ground: the foot swings
# through wherever the angle takes it, also below ground level, and touches
# down only at the time the periodic-orbit problem prescribes.
#
# **Rubric**
# - 1 point: the forces on the foot all scale with m, so the force on the hip vanishes as m goes to 0.
# - 1 point: what remains is an equation for the leg angle driven by the torso's accelerations.
# - 1 point: the swing foot does not interact with the ground and can pass below it; touchdown is set by the problem.

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
