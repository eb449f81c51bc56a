# %% [raw]
# # COURSE
# title: The model in numbers
# chapters: 1 (the model)
# goal: Read the model's conventions (units, stiffness per leg, joint positions) and turn them into numbers and code.
# prerequisites: Chapter 1; NumPy arrays.
# minutes: 40
# seconds: 2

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
# forbid: none
# why: "the standing height is one line of arithmetic from the text; no function of the package returns it"

# %% [markdown]
# **Standing still.** The body stands still on all four legs, upright
# ($\varphi = 0$, every leg vertical). Write `standing_height(k)`: the
# height of its COM when each leg has stiffness `k`. (The legs are massless,
# so the four springs carry the whole weight $Mg$.)

# %% [raw]
# # BEGIN SOLUTION

# %%
def standing_height(k):
    return 1 - 1 / (4 * k)  # SOLUTION


# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: standing_height(10) must be a number between 0 and 1 (a height in leg lengths, below the rest length).
""" # END TEST CONFIG
assert 0 < float(standing_height(10.0)) < 1

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: standing_height is not right for some stiffnesses; each leg carries a quarter of the weight.
""" # END TEST CONFIG
assert all(abs(standing_height(k_) - want_) < 1e-9 for k_, want_ in REF["standing_cases"])

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 2
# forbid: [qg.Params.leg_stiffness, qg.Params.to_array, quadgait.model.params.packed]

# %% [markdown]
# **Stiffness per leg.** Write a function `leg_stiffness(k, kr)` that returns
# the pair `(k_hind, k_front)`: the stiffness of one hind leg and of one
# front leg, for the stiffness $k$ and the stiffness ratio $k_r$. Compute
# them from the formulas above, not from the package. Then compute them for
# $k_r = [[kr=1.5]]$ (with $l_b = [[lb=0.4]]$, which balances it) and the default $k$.

# %% [raw]
# # BEGIN SOLUTION

# %%
def leg_stiffness(k, kr):
    # BEGIN SOLUTION
    return 2 * k * kr / (1 + kr), 2 * k / (1 + kr)
    # END SOLUTION


k_hind, k_front = leg_stiffness(10.0, [[kr=1.5]])
print(k_hind, k_front)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: leg_stiffness(10, kr) must return two positive numbers that add up to 2k = 20.
""" # END TEST CONFIG
kh_, kf_ = leg_stiffness(10.0, 1.5)
assert kh_ > 0 and kf_ > 0 and abs(kh_ + kf_ - 20) < 1e-9

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: leg_stiffness is wrong for some stiffnesses and ratios; which of the two gets the factor kr?
""" # END TEST CONFIG
cases = REF["leg_cases"]
assert all(close(leg_stiffness(k_, kr_), want_, 1e-9) for k_, kr_, want_ in cases)

# %%
""" # BEGIN TEST CONFIG
hidden: true
personal: true
points: 0
failure_message: k_hind and k_front are not those of the stiffness ratio kr your notebook gives (your own body's).
""" # END TEST CONFIG
assert close((k_hind, k_front), REF["leg_pair"], 1e-4)

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q3
# points: 3
# forbid: [qg.kinematics.joints, qg.kinematics.feet, qg.Params.joint_offsets, qg.Params.to_array, quadgait.model.params.packed]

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
assert all(close(joints(*c[:4]), (c[4], c[5]), 1e-9) for c in cases)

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
