# %% [raw]
# # COURSE
# title: A Lagrangian in SymPy
# chapters: 2 (the derivation)
# goal: Set up a Lagrangian with SymPy, derive the equations of motion by Euler-Lagrange, and turn them into a fast numerical function, as chapter 2 does for the quadruped.
# prerequisites: Chapter 2; SymPy's diff, solve and lambdify.
# minutes: 60
# seconds: 3

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a02-derivation
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # A Lagrangian in SymPy
#
# The smallest relative of our quadruped is the spring-loaded inverted
# pendulum (SLIP): a point mass $M = 1$ on one massless spring leg of rest
# length $l_0 = 1$ and stiffness $k$, its foot fixed at the origin, in
# gravity $g = 1$. In stance its configuration is the leg length $r$ and the
# leg angle $\theta$ from the vertical (positive when the mass is ahead of the
# foot), so the mass is at $(r\sin\theta,\ r\cos\theta)$. Chapter 2 derives the
# quadruped's equations the same way: positions, then kinetic and potential
# energy, then Euler-Lagrange, then `lambdify`.

# %%
import numpy as np
import sympy as sp

t = sp.symbols("t")
k = sp.symbols("k", positive=True)
r, theta = sp.Function("r")(t), sp.Function("theta")(t)

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 2
# forbid: none
# why: "the package derives the quadruped, not this one-legged model: SymPy is the tool here"

# %% [markdown]
# **The Lagrangian.** Write the Lagrangian `L` of the SLIP in stance as a SymPy
# expression in `r`, `theta`, their time derivatives and `k`.

# %% [raw]
# # BEGIN SOLUTION

# %%
# BEGIN SOLUTION
x, y = r * sp.sin(theta), r * sp.cos(theta)
kinetic = (sp.diff(x, t) ** 2 + sp.diff(y, t) ** 2) / 2
L = kinetic - y - k * (1 - r) ** 2 / 2
# END SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: L must be a SymPy expression that contains r(t) and theta(t).
""" # END TEST CONFIG
assert isinstance(L, sp.Expr) and L.has(r) and L.has(theta)

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: L is not kinetic minus potential energy (gravity and the leg spring) of the SLIP.
""" # END TEST CONFIG
# L is a SymPy expression, not plain data: the kernel evaluates it at the cases, the comparison is made here
at = "float(L.subs({sp.diff(r, t): c[2], sp.diff(theta, t): c[3]}).subs({r: c[0], theta: c[1]}).subs(k, c[4]))"
cases = REF["slip_cases"]
got = [student_eval(at, c=c[:5]) for c in cases]
want = [0.5 * (c[2] ** 2 + c[0] ** 2 * c[3] ** 2) - c[0] * np.cos(c[1]) - c[4] * (1 - c[0]) ** 2 / 2 for c in cases]
assert close(got, want, 1e-9)

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 4
# forbid: none
# why: "the package has no model of the one-legged hopper; its equations come from the student's L"

# %% [markdown]
# **The equations of motion.** Apply Euler-Lagrange to `L`, solve for the two
# accelerations and `lambdify` them into a function
# `slip_accel(r, theta, dr, dtheta, k)` that returns the pair
# $(\ddot r, \ddot\theta)$ as floats.

# %% [raw]
# # BEGIN SOLUTION

# %%
# BEGIN SOLUTION
eqs = [sp.diff(sp.diff(L, sp.diff(q, t)), t) - sp.diff(L, q) for q in (r, theta)]
acc = sp.solve(eqs, [sp.diff(r, t, 2), sp.diff(theta, t, 2)], dict=True)[0]
R, TH, DR, DTH = sp.symbols("R TH DR DTH")
plain = {sp.diff(r, t): DR, sp.diff(theta, t): DTH}
exprs = [acc[sp.diff(q, t, 2)].subs(plain).subs({r: R, theta: TH}) for q in (r, theta)]
_f = sp.lambdify((R, TH, DR, DTH, k), exprs)


def slip_accel(r, theta, dr, dtheta, k):
    rdd, thdd = _f(r, theta, dr, dtheta, k)
    return float(rdd), float(thdd)
# END SOLUTION


# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: standing still at the rest length (r = 1, theta = 0, no speed) the leg pushes nothing, so rdd = -1 (gravity) and thetadd = 0.
""" # END TEST CONFIG
assert np.allclose(slip_accel(1.0, 0.0, 0.0, 0.0, 20.0), (-1.0, 0.0))

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 4
failure_message: slip_accel is wrong on a moving, tilted, compressed leg (check the centripetal term r*dtheta^2 and the Coriolis term).
""" # END TEST CONFIG
cases = REF["slip_cases"]
assert all(close(slip_accel(*c[:5]), c[5], 1e-9) for c in cases)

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
# **Reading the equations.** Print your two accelerations. Which term of
# $\ddot\theta$ is the Coriolis term, and what does it do to the leg's
# rotation while the leg is being compressed ($\dot r < 0$)? Why is a leg
# angle measured from the vertical a good choice here?

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** $\ddot r = r\dot\theta^2 - \cos\theta + k(1-r)$ and
# $\ddot\theta = (\sin\theta - 2\dot r\dot\theta)/r$. The Coriolis term is
# $-2\dot r\dot\theta/r$: with $\dot r < 0$ it has the sign of $\dot\theta$, so
# the leg turns faster while it shortens (angular momentum about the foot,
# $r^2\dot\theta$, changes only through gravity's torque, so a shorter leg
# turns faster). Measured from the vertical, $\theta = 0$ is the symmetric
# mid-stance, where gravity's torque $\sin\theta$ vanishes, and the stance is
# symmetric in $\theta \to -\theta$.
#
# **Rubric**
# - 1 point: the two accelerations, correct (printed or written).
# - 1 point: identifies -2 dr dtheta / r as the Coriolis term and says the rotation speeds up while the leg shortens (angular momentum argument or equivalent).
# - 1 point: a sound reason for the vertical reference (gravity's torque vanishes at mid-stance, symmetry of the stance).

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
