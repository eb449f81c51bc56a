"""Symbolic derivation of the quadruped's hybrid dynamics with SymPy.

Every function is small and returns SymPy objects, so that the derivation
chapter of the book can call them one at a time and show each result. The
code generator (:mod:`quadgait.model.codegen`) turns the final expressions into the
numeric module ``_generated.py``; nothing else in the package imports SymPy.

Conventions (the book's page :ref:`conventions`): torso COM ``(x, y)``,
pitch ``phi`` (nose up positive); a joint sits at the signed distance ``d``
from the COM along the torso axis (``d = -lb*L`` for the hip,
``d = (1-lb)*L`` for the shoulder); a leg's angle ``alpha`` is measured from
the torso's downward normal, so its foot is at
``joint + l*(sin(phi+alpha), -cos(phi+alpha))``.

The slow steps (the ones that solve or simplify) are computed once per
process and kept (SymPy expressions are immutable), so the chapter and the
code generator share them.

Functions of time (``x(t)``, ...) are used while differentiating;
:func:`plain` replaces them and their derivatives by the plain symbols
``x, dx, ddx, ...`` used in the generated code.
"""

from __future__ import annotations

import functools

import sympy as sp

from .params import LEGS

t = sp.Symbol("t", real=True)

# Parameters. M and g are kept symbolic in the derivation for readability;
# the code generator sets both to 1 (the units of the book's conventions page).
M, g, J, L, lb, l0, m, omega2 = sp.symbols("M g J L l_b l_0 m omega2", positive=True)
#: Stiffness of the leg under consideration.
k_leg = sp.Symbol("k_leg", positive=True)
#: Signed joint offset along the torso axis of the leg under consideration.
d = sp.Symbol("d", real=True)

x, y, phi = (sp.Function(n, real=True)(t) for n in ("x", "y", "phi"))
#: Angle of a generic leg (the codegen uses one leg with offset ``d``).
alpha = sp.Function("alpha", real=True)(t)

#: The four leg angles, as functions of time, in :data:`quadgait.model.params.LEGS` order.
alphas = {leg: sp.Function(f"alpha_{leg}", real=True)(t) for leg in LEGS}


def joint_offsets() -> dict:
    """Signed joint offsets along the torso per leg: hip ``-lb*L``, shoulder ``(1-lb)*L``."""
    return {leg: (-lb * L if leg.endswith("H") else (1 - lb) * L) for leg in LEGS}


def joint_position(offset=d) -> sp.Matrix:
    """Position of a joint at signed distance ``offset`` from the COM along the torso."""
    return sp.Matrix([x + offset * sp.cos(phi), y + offset * sp.sin(phi)])


def foot_position(offset=d, angle=alpha, length=l0) -> sp.Matrix:
    """Foot position of a leg of the given length: ``joint + l*(sin(phi+a), -cos(phi+a))``."""
    return joint_position(offset) + length * sp.Matrix([sp.sin(phi + angle), -sp.cos(phi + angle)])


def lagrangian(legs: dict | None = None) -> sp.Expr:
    """Lagrangian of the torso plus point feet of mass ``m`` on swinging legs.

    Each leg has its rest length ``l0`` (a swinging leg does not compress) and
    a torsional swing spring of stiffness ``k_swing = omega2*m*l0**2``.

    Parameters
    ----------
    legs : dict, optional
        ``{name: (offset, angle)}``; default: the four legs of the model with
        :func:`joint_offsets` and :data:`alphas`.
    """
    if legs is None:
        legs = {leg: (off, alphas[leg]) for leg, off in joint_offsets().items()}
    k_swing = omega2 * m * l0**2
    kinetic = M / 2 * (x.diff(t) ** 2 + y.diff(t) ** 2) + J / 2 * phi.diff(t) ** 2
    potential = M * g * y
    for offset, angle in legs.values():
        v = foot_position(offset, angle).diff(t)
        kinetic += m / 2 * (v.T * v)[0, 0]
        potential += m * g * foot_position(offset, angle)[1] + k_swing / 2 * angle**2
    return kinetic - potential


def euler_lagrange(lag: sp.Expr, coords) -> list:
    """Euler-Lagrange expressions ``d/dt dL/dq' - dL/dq`` (each equal to 0), one per coordinate."""
    return [sp.diff(lag.diff(q.diff(t)), t) - lag.diff(q) for q in coords]


def massless_limit(eq: sp.Expr) -> sp.Expr:
    """Divide a leg's Euler-Lagrange expression by ``m*l0**2`` and take ``m -> 0``.

    Every term of a leg's equation carries the foot mass (the swing spring
    does too, through ``k_swing = omega2*m*l0**2``), so the quotient no
    longer depends on ``m`` and the limit is exact.
    """
    return sp.limit(sp.expand(eq / (m * l0**2)), m, 0)


@functools.cache
def swing_leg_acceleration(angle=alpha, offset=d) -> sp.Expr:
    """Angular acceleration of a swinging leg in the ``m -> 0`` limit (eq. `swing`).

    Solves the leg's massless-limit Euler-Lagrange equation for ``alpha''``;
    the result depends on the torso's accelerations (kept as ``x''``,
    ``y''``, ``phi''``), which the legs in the air do not influence.
    """
    lag = lagrangian({"leg": (offset, angle)})
    (eq,) = euler_lagrange(lag, [angle])
    eq = massless_limit(eq)
    return sp.simplify(sp.solve(eq, angle.diff(t, 2))[0])


@functools.cache
def torso_flight_equations() -> list:
    """The torso's Euler-Lagrange equations in the ``m -> 0`` limit: ballistic flight."""
    lag = lagrangian()
    eqs = euler_lagrange(lag, [x, y, phi])
    return [sp.simplify(e.subs(m, 0)) for e in eqs]


def stance_constraint(offset=d, angle=alpha) -> sp.Expr:
    """Horizontal foot position of a stance leg, ``x_joint + y_joint*tan(phi+alpha)`` (eq. `stance`).

    The foot is on the ground, so its position along the leg direction
    fixes it; this quantity is constant during stance.
    """
    jx, jy = joint_position(offset)
    return jx + jy * sp.tan(phi + angle)


@functools.cache
def stance_rate(offset=d, angle=alpha) -> sp.Expr:
    """Leg angular rate that keeps a stance foot fixed: solves d/dt of :func:`stance_constraint` = 0."""
    c = stance_constraint(offset, angle).diff(t)
    return sp.simplify(sp.solve(c, angle.diff(t))[0])


@functools.cache
def stance_acceleration(offset=d, angle=alpha) -> sp.Expr:
    """Leg angular acceleration of a stance leg: solves d^2/dt^2 of :func:`stance_constraint` = 0.

    The rate ``alpha'`` is kept as a state (it is integrated), so the result
    depends on the torso's velocities and accelerations and on ``alpha'``.
    The second derivative of the constraint is linear in ``alpha''``:
    ``A alpha'' + B = 0``, so ``alpha'' = -B / A`` (``sp.solve`` finds the
    same root, a thousand times slower and twice as long).
    """
    c = stance_constraint(offset, angle).diff(t, 2)
    x = sp.Dummy("x")
    linear = c.subs(angle.diff(t, 2), x)
    return -linear.subs(x, 0) / linear.diff(x)


def stance_acceleration_compact(offset=d, angle=alpha) -> sp.Expr:
    """:func:`stance_acceleration` in the compact form of eq. `stance`, which the code generator compiles.

    With ``theta = phi + alpha`` and the joint at ``(x_j, y_j)``, the second
    derivative of :func:`stance_constraint` vanishes when
    ``theta'' = -(cos(theta) (x_j'' cos(theta) + y_j'' sin(theta)) + 2 theta' (y_j' + y_j theta' tan(theta))) / y_j``;
    then ``alpha'' = theta'' - phi''``. The same function as SymPy's solution
    (the tests compare them at random states), with two divisions instead of five.
    """
    jx, jy = joint_position(offset)
    th = phi + angle
    w = th.diff(t)
    c, s = sp.cos(th), sp.sin(th)
    num = c * (jx.diff(t, 2) * c + jy.diff(t, 2) * s) + 2 * w * (jy.diff(t) + jy * w * sp.tan(th))
    return -num / jy - phi.diff(t, 2)


def leg_length(offset=d, angle=alpha) -> sp.Expr:
    """Length of a stance leg whose foot is on the ground: joint height over ``cos(phi+alpha)``."""
    return joint_position(offset)[1] / sp.cos(phi + angle)


def spring_force(offset=d, angle=alpha) -> sp.Expr:
    """Axial spring force of a stance leg, ``k_leg*(l0 - l)`` (positive pushes)."""
    return k_leg * (l0 - leg_length(offset, angle))


def leg_force_on_torso(offset=d, angle=alpha, force=None) -> sp.Matrix:
    """Force ``(Fx, Fy)`` and pitch torque ``tau`` that a stance leg applies to the torso.

    The massless leg pushes the joint along the leg, away from the foot, i.e.
    along ``(-sin(phi+alpha), cos(phi+alpha))``; the torque about the COM is
    the planar cross product of the joint's lever arm with that force, which
    simplifies to ``d*F*cos(alpha)``.
    """
    if force is None:
        force = spring_force(offset, angle)
    direction = sp.Matrix([-sp.sin(phi + angle), sp.cos(phi + angle)])
    fvec = force * direction
    arm = joint_position(offset) - sp.Matrix([x, y])
    tau = sp.simplify(sp.trigsimp(arm[0] * fvec[1] - arm[1] * fvec[0]))
    return sp.Matrix([fvec[0], fvec[1], tau])


def torso_equations() -> sp.Matrix:
    """Torso accelerations ``(x'', y'', phi'')`` with all four legs in stance (eq. `torso`).

    A leg in the air contributes nothing; with fewer legs in stance drop
    their terms. The forces are the symbols ``F_LH, ...``.
    """
    total = sp.zeros(3, 1)
    for leg, off in joint_offsets().items():
        total += leg_force_on_torso(off, alphas[leg], sp.Symbol(f"F_{leg}"))
    return sp.Matrix([total[0] / M, total[1] / M - g, total[2] / J])


def touchdown_reset(offset=d, angle=alpha) -> sp.Expr:
    """Leg rate just after touchdown (eq. `reset`).

    The leg angle is continuous; its rate jumps to :func:`stance_rate`, the
    value at which the foot stops dead. The torso's state is unchanged and,
    as the foot is massless, no energy is lost.
    """
    return stance_rate(offset, angle)


def foot_height(offset=d, angle=alpha) -> sp.Expr:
    """Height of a foot on a leg of rest length: the event condition at touchdown and lift-off."""
    return foot_position(offset, angle)[1]


def energy() -> sp.Expr:
    """Total energy with all four legs in stance (eq. `energy`).

    Kinetic and gravitational energy of the torso plus the elastic energy of
    every leg on the ground; swing springs store nothing in the ``m -> 0``
    limit. Drop the spring terms of legs in the air.
    """
    e = M / 2 * (x.diff(t) ** 2 + y.diff(t) ** 2) + J / 2 * phi.diff(t) ** 2 + M * g * y
    for leg, off in joint_offsets().items():
        ks = sp.Symbol(f"k_{leg}", positive=True)
        e += ks / 2 * (l0 - leg_length(off, alphas[leg])) ** 2
    return e


def plain(expr):
    """Replace functions of time and their derivatives by plain symbols.

    ``x(t) -> x``, ``x'(t) -> dx``, ``x''(t) -> ddx`` (likewise ``y``,
    ``phi`` and ``alpha``); used before printing code.
    """
    subs = {}
    for f in (x, y, phi, alpha, *alphas.values()):
        name = f.func.__name__
        subs[f.diff(t, 2)] = sp.Symbol("dd" + name, real=True)
        subs[f.diff(t)] = sp.Symbol("d" + name, real=True)
    # Derivatives first, so that f(t) inside them is not replaced on its own.
    out = expr.subs(subs)
    return out.subs({f: sp.Symbol(f.func.__name__, real=True) for f in (x, y, phi, alpha, *alphas.values())})


_PRETTY = {
    "omega2": r"\omega^{2}",
    "l_0": "l_0",
    "l_b": "l_b",
    "k_leg": r"k_{\rm leg}",
}


def pretty(expr):
    """``expr`` with display names: ``dx -> \\dot{x}``, ``ddphi -> \\ddot{\\phi}``, ``omega2 -> \\omega^2``.

    For showing results only; the names are LaTeX, not valid Python.
    """
    subs = {}
    for s in sp.sympify(expr).free_symbols:
        name = s.name
        base = name.lstrip("d")
        n_dots = len(name) - len(base)
        if name in _PRETTY:
            new = _PRETTY[name]
        elif base in {"x", "y", "phi", "alpha"} or base.startswith("alpha_"):
            tex = sp.latex(sp.Symbol(base))
            new = {0: tex, 1: rf"\dot{{{tex}}}", 2: rf"\ddot{{{tex}}}"}.get(n_dots, name)
        else:
            continue
        subs[s] = sp.Symbol(new, **s.assumptions0)
    return sp.sympify(expr).xreplace(subs)


def latex_lines(expr, lhs: str | None = None, per_line: int = 3) -> str:
    """LaTeX of a long sum broken into lines of ``per_line`` terms (an ``aligned`` block)."""
    expr = pretty(expr)
    terms = list(sp.Add.make_args(sp.expand(expr))) if isinstance(sp.expand(expr), sp.Add) else [expr]
    chunks = []
    for i in range(0, len(terms), per_line):
        part = " + ".join(sp.latex(t) for t in terms[i : i + per_line]).replace("+ -", "- ")
        chunks.append(part)
    head = f"{lhs} &= " if lhs else "&"
    body = (r" \\ &\quad + ").join(chunks).replace("+ -", "- ")
    return r"\begin{aligned}" + head + body + r"\end{aligned}"
