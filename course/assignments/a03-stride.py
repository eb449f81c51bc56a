# %% [raw]
# # COURSE
# title: One stride by hand and by machine
# chapters: 3 (one stride) and 6 (pronking)
# goal: Work out hopping in place in closed form, check it against the stride simulation, and use energy conservation as a test of a simulation.
# prerequisites: Chapter 3; a harmonic oscillator under gravity.
# minutes: 60
# seconds: 3

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a03-stride
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # One stride by hand and by machine
#
# In hopping in place the body falls from its apex height $h$ with all four
# legs vertical, lands on all four at once when its COM is at $y = l_0 = 1$,
# bounces on the four springs acting together (stiffness $4k$, $k = 10$), and
# rises back to $h$. In flight it is in free fall.

# %%
import numpy as np

import quadgait as qg

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 4
# forbid: [qg.hopping_in_place, quadgait.gaits.seeds.hopping_period]

# %% [markdown]
# **The stance time and the period.** Write `hop_times(h, k)` that returns
# the pair `(t_stance, T_hop)`, the stance time and the stride period of
# hopping in place from the apex height $h$ on legs of stiffness $k$ each, by
# hand (with NumPy for the arithmetic). In stance,
# $\ddot y = 4k(1 - y) - 1$: an oscillation about the equilibrium
# $y^* = 1 - 1/(4k)$.

# %% [raw]
# # BEGIN SOLUTION

# %%
def hop_times(h, k):
    # BEGIN SOLUTION
    w = np.sqrt(4 * k)  # stance angular frequency
    v = np.sqrt(2 * (h - 1))  # landing speed
    delta = 1 / (4 * k)  # the spring is stretched by delta from equilibrium at touchdown
    t_stance = 2 * (np.pi - np.arctan2(v / w, delta)) / w  # more than half an oscillation
    return t_stance, 2 * v + t_stance  # fall and rise each take v/g
    # END SOLUTION


# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: hop_times(1.3, 10) must return two positive numbers, t_stance < T_hop.
""" # END TEST CONFIG
ts_, T_ = hop_times(1.3, 10.0)
assert 0 < float(ts_) < float(T_)

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: the stance time is not right for some heights and stiffnesses; is the stance more or less than half an oscillation?
""" # END TEST CONFIG
assert all(abs(hop_times(h_, k_)[0] - ts_) < 1e-6 for h_, k_, ts_, T_ in REF["hop_cases"])

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: the period is not right for some heights and stiffnesses; the flight is a free fall down and up.
""" # END TEST CONFIG
assert all(abs(hop_times(h_, k_)[1] - T_) < 1e-6 for h_, k_, ts_, T_ in REF["hop_cases"])

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [markdown]
# Your times against the period of the package's hopping gait, `qg.hopping_in_place(1.3)` (entry 21 of its
# `Z`), and the gait of question 2, pronking at apex speed 2:

# %%
print(hop_times(1.3, 10.0), qg.hopping_in_place(1.3)[21])
z = qg.find_pronking(2.0)

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 2
# forbid: [qg.energy, quadgait.model.dynamics.energy_kernel, qg.simulate, qg.replay]

# %% [markdown]
# **The energy of a gait.** Write `apex_energy(z)`: the total energy of the
# gait `z` from its apex state alone. At the apex no leg is on the ground,
# so no spring stores energy. The layout of `Z` is in chapter 1 (entries 0
# to 4 are $\dot x, y, \dot y, \varphi, \dot\varphi$; the torso's pitch
# inertia is $J = 2$). Then compute `E_pronk = apex_energy(z)` for the
# pronking gait above.

# %% [raw]
# # BEGIN SOLUTION

# %%
def apex_energy(z):
    return 0.5 * (z[0] ** 2 + z[2] ** 2) + 0.5 * 2.0 * z[4] ** 2 + z[1]  # SOLUTION


E_pronk = apex_energy(z)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: E_pronk must be a number larger than 2 (the kinetic energy at speed 2 alone is 2).
""" # END TEST CONFIG
assert float(E_pronk) > 2

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: apex_energy is not a gait's energy on some gaits; kinetic (translation and pitch) plus potential.
""" # END TEST CONFIG
assert all(abs(apex_energy(np.array(z_)) - e_) < 1e-8 for z_, e_ in REF["energy_cases"])

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [markdown]
# The stride of that gait, simulated by the package (`qg.simulate(z)`); its
# `energy` attribute is the energy at every sample:

# %%
tr = qg.simulate(z)

# %% [raw]
# # BEGIN QUESTION
# name: q3
# points: 2
# forbid: none
# why: "the question reads the package's own simulation, handed out above, by design"

# %% [markdown]
# **Energy as a test.** Compute `drift`, the largest deviation of the
# simulation's energy from its value at $t = 0$ over the stride.

# %% [raw]
# # BEGIN SOLUTION

# %%
drift = np.abs(tr.energy - tr.energy[0]).max()  # SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: drift must be a non-negative number.
""" # END TEST CONFIG
assert float(drift) >= 0

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: drift is not the energy deviation of this simulation (it should be tiny but not exactly zero).
""" # END TEST CONFIG
want = REF["drift_2"]
assert 0 < drift < 1e-8 and abs(drift / want - 1) < 1e-6

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q4
# manual: true
# points: 2

# %% [markdown]
# **Why more than half?** Explain why the stance of hopping in place lasts
# longer than half a period of the $4k$ spring, $\pi/\sqrt{4k}$.

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** The spring oscillates about its loaded equilibrium
# $y^* = 1 - 1/(4k)$, not about the touchdown height $y = 1$. The body lands
# and takes off at $y = 1$, above the equilibrium, so the stance covers the
# half-oscillation below $y = 1$ plus two extra arcs between $y = 1$ and the
# crossings of $y^*$: more than half a period (here 0.560 against
# $\pi/\sqrt{40} = 0.497$).
#
# **Rubric**
# - 1 point: the oscillation is about the loaded equilibrium, below the touchdown height, because of gravity.
# - 1 point: so touchdown and lift-off are above the centre of the oscillation and the stance is longer than half a period (a number or a sketch).

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
