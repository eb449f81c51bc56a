# %% [raw]
# # COURSE
# title: Newton's method on the periodic-orbit problem
# chapters: 4 (the Poincare section and the periodic-orbit problem)
# goal: Solve the 22 periodic-orbit equations with your own Newton iteration, see its quadratic convergence, and understand why the Jacobian is singular.
# prerequisites: Chapter 4; Newton's method; numpy.linalg.lstsq.
# minutes: 50
# seconds: 3

# %% [raw]
# # ASSIGNMENT CONFIG
# name: a04-poincare
# init_cell: true
# check_all_cell: false
# export_cell: false
# generate: true
# solutions_pdf: false
# run_tests: true
# files: []

# %% [markdown]
# # Newton's method on the periodic-orbit problem
#
# A gait is a zero of the residual $R(Z)$: 13 periodicity conditions, 8
# event conditions and the apex condition, for the 22 unknowns of $Z$
# (chapter 4). `qg.residual_and_jacobian(z)` returns $R$ and its exact
# Jacobian $\partial R/\partial Z$.

# %%
import numpy as np

import quadgait as qg

guess = qg.find_pronking(2.0) + 1e-3 * np.random.default_rng(1).standard_normal(22)

# %% [raw]
# # BEGIN QUESTION
# name: q1
# points: 4
# forbid: [quadgait.engine.corrector.correct, qg.find_pronking, qg.continuation, qg.cached_atlas, qg.build_atlas, qg.load_atlas, cache]

# %% [markdown]
# **Your Newton iteration.** Write `newton(z0, tol=1e-11, max_iter=20)` that
# repeats $Z \leftarrow Z - \Delta$, with $\Delta$ the least-squares solution
# of $J\Delta = R$ (`np.linalg.lstsq`), until $\max|R| <$ `tol`, and returns
# the pair `(z, residuals)`: the solution and the list of $\max|R|$ at every
# iterate, the start included. Use only `qg.residual_and_jacobian` from the
# package. Run it from `guess`.

# %% [raw]
# # BEGIN SOLUTION

# %%
def newton(z0, tol=1e-11, max_iter=20):
    # BEGIN SOLUTION
    z = np.array(z0, dtype=float)
    history = []
    for _ in range(max_iter + 1):
        R, J = qg.residual_and_jacobian(z)
        history.append(float(np.abs(R).max()))
        if history[-1] < tol:
            break
        z = z - np.linalg.lstsq(J, R, rcond=None)[0]
    return z, history
    # END SOLUTION


z_newton, history = newton(guess)
print(history)

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
points: 0
failure_message: newton(guess) must return a Z of 22 numbers and a list of residuals that ends below tol.
""" # END TEST CONFIG
z_, h_ = newton(guess)
assert np.shape(z_) == (22,) and h_[-1] < 1e-11

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: from the course's starting guess, newton does not reach a gait near apex speed 2 with max |R| < 1e-11 in at most 6 steps.
""" # END TEST CONFIG
guess_ = np.array(REF["newton_guess"])
z_, h_ = newton(guess_)
start_ = np.abs(qg.residual(guess_)).max()  # the history starts at the guess and ends at the solution
assert 2 <= len(h_) <= 7 and abs(h_[0] / start_ - 1) < 1e-6 and h_[-1] < 1e-11
assert np.abs(qg.residual(z_)).max() < 1e-10 and abs(z_[0] - 2) < 0.05

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 2
failure_message: the residuals do not fall quadratically (each step should roughly square the previous one).
""" # END TEST CONFIG
z_, h_ = newton(np.array(REF["newton_guess"]))
assert len(h_) >= 3 and all(b < 10 * a**1.5 for a, b in zip(h_[1:-1], h_[2:]) if a < 1e-3)

# %% [raw]
# # END TESTS

# %% [raw]
# # END QUESTION

# %% [raw]
# # BEGIN QUESTION
# name: q2
# points: 1
# forbid: none
# why: "the question asks about the package's own Jacobian at the student's solution"

# %% [markdown]
# **A singular Jacobian.** Compute `n_small`, the number of singular values
# of the Jacobian at your solution below $10^{-10}$ (`np.linalg.svd`).

# %% [raw]
# # BEGIN SOLUTION

# %%
n_small = int(np.sum(np.linalg.svd(qg.jacobian(z_newton), compute_uv=False) < 1e-10))  # SOLUTION

# %% [raw]
# # END SOLUTION

# %% [raw]
# # BEGIN TESTS

# %%
""" # BEGIN TEST CONFIG
hidden: true
points: 1
failure_message: n_small is not the number of tiny singular values at a gait.
""" # END TEST CONFIG
assert n_small == 1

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
# **Why singular, and where did Newton go?** Explain why the Jacobian of 22
# equations in 22 unknowns is singular at every gait, what the least-squares
# step does about it, and why your solution's apex speed is close to, but
# not exactly, 2.

# %% [raw]
# # BEGIN SOLUTION

# %% [markdown]
# **Model answer.** Energy is conserved along a stride, so once the other
# periodicity conditions hold, one of them holds automatically: the 22
# equations have rank 21, and the solutions form one-parameter families
# (here pronking, parametrised by speed). The Jacobian's null vector is the
# family's tangent. The least-squares (minimum-norm) step has no component
# along that null vector, so Newton moves towards the family by the
# shortest way and lands on whichever gait of the family is nearest the
# guess, which is close to speed 2 because the guess was, but not exactly
# at it: nothing in the equations fixes the speed.
#
# **Rubric**
# - 1 point: energy conservation makes one equation redundant (rank 21).
# - 1 point: solutions form a one-parameter family; the null vector is its tangent, and lstsq takes the minimum-norm step, orthogonal to it.
# - 1 point: so the converged gait is a nearby member of the family, not the one at speed 2; fixing the speed needs one more equation (as continuation's arclength condition does).

# %% [raw]
# # END SOLUTION

# %% [raw]
# # END QUESTION
