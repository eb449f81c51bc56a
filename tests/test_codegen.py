"""The committed generated code matches the derivation."""

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from quadgait.model import _generated as gen
from quadgait.model import codegen
from quadgait.model import derive as D

RNG = np.random.default_rng(42)


@pytest.mark.slow
def test_committed_file_is_regenerated_exactly():
    if sp.__version__ != gen.SYMPY_VERSION:
        pytest.skip(
            f"generated with SymPy {gen.SYMPY_VERSION}, running {sp.__version__}: exact text differs across versions"
        )
    assert codegen.generate() == Path(gen.__file__).read_text(), "run `make codegen` and commit _generated.py"


def test_hash_matches_sources():
    assert gen.DERIVATION_HASH == codegen.derivation_hash(), "derivation changed: run `make codegen`"


def test_the_hash_is_of_the_derivation_s_code_not_its_documentation(tmp_path):
    for f in ("derive.py", "codegen.py"):
        (tmp_path / f).write_text(Path(D.__file__).with_name(f).read_text())
    same = codegen.derivation_hash(tmp_path)
    assert same == codegen.derivation_hash()
    derive = tmp_path / "derive.py"
    text = derive.read_text()
    derive.write_text(text.replace('"""', '"""Reworded. ', 1) + "\n# a comment\n")
    assert codegen.derivation_hash(tmp_path) == same
    derive.write_text(text + "\nEXTRA = 1\n")
    assert codegen.derivation_hash(tmp_path) != same


def _trig_values(phi, alpha):
    return {
        "sphi": math.sin(phi),
        "cphi": math.cos(phi),
        "sth": math.sin(phi + alpha),
        "cth": math.cos(phi + alpha),
    }


def test_spec_names_are_the_generated_functions():
    assert tuple(s[0] for s in codegen.specs()) == codegen.SPEC_NAMES
    for name in codegen.SPEC_NAMES:
        assert callable(getattr(gen, name))


@pytest.mark.parametrize("name", codegen.SPEC_NAMES)
def test_generated_functions_match_lambdify(name):
    """Each generated function (and its *_d variant) equals a fresh lambdify of the derivation."""
    _, args, outputs, wrt, _ = next(s for s in codegen.specs() if s[0] == name)
    phi, alpha = codegen._S["phi"], codegen._S["alpha"]
    variants = [(getattr(gen, name), list(outputs))]
    if wrt:
        variants.append((getattr(gen, name + "_d"), list(outputs) + [sp.diff(o, w) for o in outputs for w in wrt]))
    for _ in range(5):
        vals = {phi: RNG.uniform(-0.4, 0.4), alpha: RNG.uniform(-0.5, 0.5)}
        for a in args:
            vals.setdefault(a, RNG.uniform(-1.0, 1.0) if a.name.startswith("d") else RNG.uniform(0.5, 2.0))
        trig = _trig_values(vals[phi], vals[alpha])
        call = [trig.get(a.name, vals[a]) for a in args]
        for f, exprs in variants:
            syms = sorted(set().union(*(sp.sympify(e).free_symbols for e in exprs)), key=str)
            want = np.array(sp.lambdify(syms, exprs, "math")(*[vals[s] for s in syms]), dtype=float)
            np.testing.assert_allclose(np.atleast_1d(f(*call)), want, rtol=1e-11, atol=1e-11)


def test_swing_equation_is_papers_eq3_for_the_hind_leg():
    """Seed eq. (3) for the hind leg, with its ``l_b`` as our ``lb*L`` and its ``k_swing`` as ``omega2*l0**2``.

    Sign conventions reconciled: the paper's hind joint is ``l_b`` behind the
    COM, our generic offset is ``d = -lb*L``; the paper's ``k_swing`` inside
    eq. (3) is per unit foot mass, so ``k_swing/l0**2 -> omega2`` (the book's
    conventions page, book/conventions.md).
    """
    ours = D.plain(D.swing_leg_acceleration(D.alphas["LH"], -D.lb * D.L))
    a, phi = sp.Symbol("alpha_LH", real=True), sp.Symbol("phi", real=True)
    ddx, ddy, ddphi, dphi = (sp.Symbol(n, real=True) for n in ("ddx", "ddy", "ddphi", "dphi"))
    lb_paper, k_swing = D.lb * D.L, D.omega2 * D.l0**2
    paper = -ddphi - 1 / D.l0 * (
        sp.cos(a + phi) * ddx
        + sp.sin(a + phi) * (D.g + ddy)
        - lb_paper * sp.sin(a) * ddphi
        + lb_paper * sp.cos(a) * dphi**2
        + 1 / D.l0 * k_swing * a
    )
    assert sp.simplify(ours - paper) == 0


def test_front_leg_has_the_opposite_offset_sign():
    front = D.plain(D.swing_leg_acceleration(D.alphas["LF"], (1 - D.lb) * D.L))
    generic = D.plain(D.swing_leg_acceleration()).subs(D.d, (1 - D.lb) * D.L)
    generic = generic.subs(sp.Symbol("alpha", real=True), sp.Symbol("alpha_LF", real=True))
    assert sp.simplify(front - generic) == 0


def test_flight_is_ballistic_in_the_massless_limit():
    eqs = [D.plain(e) for e in D.torso_flight_equations()]
    ddx, ddy, ddphi = (sp.Symbol(n, real=True) for n in ("ddx", "ddy", "ddphi"))
    assert sp.simplify(eqs[0] - D.M * ddx) == 0
    assert sp.simplify(eqs[1] - D.M * (ddy + D.g)) == 0
    assert sp.simplify(eqs[2] - D.J * ddphi) == 0


def test_stance_torque_is_offset_times_axial_force():
    fx, fy, tau = D.leg_force_on_torso(force=sp.Symbol("F"))
    assert sp.simplify(tau - D.d * sp.Symbol("F") * sp.cos(D.alpha)) == 0


def test_compiled_stance_form_is_sympys_solution_of_the_constraint():
    """The compact eq. `stance` (compiled) and the constraint's second derivative solved for alpha'' agree."""
    solved, compact = D.plain(D.stance_acceleration()), D.plain(D.stance_acceleration_compact())
    syms = sorted(solved.free_symbols | compact.free_symbols, key=str)
    f, g = (sp.lambdify(syms, e, "math") for e in (solved, compact))
    for _ in range(50):
        vals = {s: RNG.uniform(-1.0, 1.0) if s.name.startswith("d") else RNG.uniform(-0.5, 0.5) for s in syms}
        vals[sp.Symbol("y", real=True)] = RNG.uniform(0.6, 1.2)
        a, b = f(*[vals[s] for s in syms]), g(*[vals[s] for s in syms])
        assert abs(a - b) <= 1e-12 * max(1.0, abs(a)), (a, b)
    # and differ from a wrong compact form (a missing term), so the comparison can fail
    wrong = compact + sp.Symbol("ddphi", real=True) / 1000
    h = sp.lambdify(syms, wrong, "math")
    assert abs(h(*[vals[s] for s in syms]) - a) > 1e-6
