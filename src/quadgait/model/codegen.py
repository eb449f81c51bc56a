"""Generate ``_generated.py``, the numeric kernels of the model, from :mod:`quadgait.model.derive`.

Run ``python -m quadgait.model.codegen`` (or ``make codegen``) after changing the
derivation; the result is committed. Each generated function is plain Python
with ``math`` calls only, so numba can compile it and the SciPy backend can
call it as it is. Common subexpressions are eliminated per function, and each
``*_d`` variant returns the values followed by their partial derivatives (for
the variational equations of the exact Jacobian), sharing subexpressions.

The generated functions describe ONE leg whose joint is at the signed offset
``d`` along the torso (``-lb*L`` hind, ``(1-lb)*L`` front); the units of
the book's page :ref:`conventions`, ``M = g = 1``, are substituted here.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from .._files import atomic_write
from . import derive as D

TARGET = Path(__file__).with_name("_generated.py")

_S = {n: sp.Symbol(n, real=True) for n in "y dy dx phi dphi alpha dalpha ddx ddy ddphi".split()}
_l0 = sp.Symbol("l0", positive=True)
_RENAME = {D.l0: _l0, D.M: 1, D.g: 1}


def _p(expr):
    """Plain symbols, renamed parameters and ``M = g = 1``."""
    return sp.sympify(D.plain(expr)).subs(_RENAME)


_TRIG = {n: sp.Symbol(n, real=True) for n in ("sphi", "cphi", "sth", "cth")}


def trig_substitutions() -> dict:
    """Trigonometric functions of the angles in terms of ``sin``/``cos`` of ``phi`` and ``theta = phi + alpha``.

    The kernels receive ``sphi, cphi, sth, cth`` instead of angles, so one
    right-hand side evaluates 2 + 2 per leg trigonometric functions instead
    of recomputing them in every formula (``alpha = theta - phi``).
    """
    phi, alpha = _S["phi"], _S["alpha"]
    sphi, cphi, sth, cth = (_TRIG[n] for n in ("sphi", "cphi", "sth", "cth"))
    return {
        sp.sin(alpha + phi): sth,
        sp.cos(alpha + phi): cth,
        sp.tan(alpha + phi): sth / cth,
        sp.sin(alpha): sth * cphi - cth * sphi,
        sp.cos(alpha): cth * cphi + sth * sphi,
        sp.sin(phi): sphi,
        sp.cos(phi): cphi,
    }


#: Names of the generated functions, in the order of :func:`specs` (each with a ``*_d`` variant but the last).
SPEC_NAMES = ("stance_force", "swing_acc", "stance_acc", "touchdown_rate", "foot_height", "torso_energy")


@functools.cache
def specs() -> tuple:
    """The generated functions: ``(name, args, outputs, wrt, doc)``, in the order of :data:`SPEC_NAMES`.

    Computed once per process (the SymPy derivation takes a while).

    ``outputs`` are in terms of the angles; ``wrt`` lists the variables with
    respect to which the ``*_d`` variant differentiates every output (empty:
    no ``*_d`` variant). The printed code takes the arguments ``args``, in
    which the angles appear through ``sphi, cphi, sth, cth``
    (:func:`trig_substitutions`).
    """
    s, tr = _S, [_TRIG[n] for n in ("sphi", "cphi", "sth", "cth")]
    k, d, om2, J = D.k_leg, D.d, D.omega2, D.J
    force = _p(D.leg_force_on_torso())
    acc = [s[n] for n in ("ddx", "ddy", "ddphi")]
    out = [
        (
            "stance_force",
            [s["y"], *tr, d, k, _l0],
            [_p(D.leg_length()), _p(D.spring_force()), *force],
            [s["y"], s["phi"], s["alpha"]],
            "Stance leg: length l, spring force F, and its force (fx, fy) and torque tau on the torso.",
        ),
        (
            "swing_acc",
            [*tr, s["alpha"], s["dphi"], *acc, d, om2, _l0],
            [_p(D.swing_leg_acceleration())],
            [s["phi"], s["alpha"], s["dphi"], *acc],
            "Swing leg angular acceleration (m -> 0 limit) given the torso accelerations.",
        ),
        (
            "stance_acc",
            [s["dx"], s["y"], s["dy"], *tr, s["dphi"], s["dalpha"], *acc, d],
            [_p(D.stance_acceleration_compact())],
            [s[n] for n in "dx y dy phi dphi alpha dalpha".split()] + acc,
            "Stance leg angular acceleration from the second derivative of the foot-fixed constraint.",
        ),
        (
            "touchdown_rate",
            [s["dx"], s["y"], s["dy"], *tr, s["dphi"], d],
            [_p(D.touchdown_reset())],
            [s[n] for n in "dx y dy phi dphi alpha".split()],
            "Leg rate just after touchdown: the rate at which the foot is at rest.",
        ),
        (
            "foot_height",
            [s["y"], *tr, d, _l0],
            [_p(D.foot_height())],
            [s["y"], s["phi"], s["alpha"]],
            "Height of the foot of a leg at rest length (event condition).",
        ),
        (
            "torso_energy",
            [s["dx"], s["dy"], s["dphi"], s["y"], J],
            [_p(D.energy().subs({sp.Symbol(f"k_{leg}", positive=True): 0 for leg in D.alphas}))],
            [],
            "Kinetic plus gravitational energy of the torso.",
        ),
    ]
    return tuple(out)


def _function_source(name, args, outputs, doc, printer):
    rep, red = sp.cse(outputs, symbols=sp.numbered_symbols("_t"), order="canonical")
    argnames = ", ".join(printer.doprint(a) for a in args)
    lines = [f"def {name}({argnames}):", f'    """{doc}"""']
    for sym, ex in rep:
        lines.append(f"    {printer.doprint(sym)} = {printer.doprint(ex)}")
    if len(red) == 1:
        lines.append(f"    return {printer.doprint(red[0])}")
    else:
        lines.append("    return (")
        lines.extend(f"        {printer.doprint(r)}," for r in red)
        lines.append("    )")
    return "\n".join(lines)


def _to_args(exprs, args):
    """Rewrite ``exprs`` in the trigonometric arguments and check they need nothing else."""
    rep = trig_substitutions()
    out = [sp.sympify(e).subs(rep) for e in exprs]
    extra = set().union(*(e.free_symbols for e in out)) - set(args)
    if extra:
        raise RuntimeError(f"generated expression depends on {extra} beyond its arguments {args}")
    return out


def code_text(path) -> str:
    """The code of a Python file without its docstrings, comments and layout (what :func:`derivation_hash` reads)."""
    tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant):
                if isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree, include_attributes=False)


def derivation_hash(folder=None) -> str:
    """SHA-256 of the derivation: the code of ``derive.py`` and ``codegen.py`` (in ``folder``, the package's by
    default) and the legs' order it uses.

    Their code, not their docstrings or comments (:func:`code_text`), so
    that editing documentation does not ask for ``make codegen``; the only
    name the derivation takes from :mod:`quadgait.model.params` is
    :data:`~quadgait.model.params.LEGS`, which is hashed by value.
    """
    h = hashlib.sha256()
    folder = Path(__file__).parent if folder is None else Path(folder)
    for f in ("derive.py", "codegen.py"):
        h.update(code_text(folder / f).encode())
    h.update(repr(D.LEGS).encode())
    return h.hexdigest()


def generate() -> str:
    """Return the text of ``_generated.py`` (does not write it)."""
    printer = PythonCodePrinter({"fully_qualified_modules": True, "standard": "python3"})
    parts = [
        '"""Numeric kernels of the quadruped model. DO NOT EDIT: generated code.',
        "",
        "Generator: python -m quadgait.model.codegen (src/quadgait/model/codegen.py)",
        f"SymPy version: {sp.__version__}",
        f"Derivation hash (sha256 of the code of derive.py and codegen.py, and LEGS): {derivation_hash()}",
        '"""',
        "",
        "import math",
        "",
        "SYMPY_VERSION = " + repr(sp.__version__),
        "DERIVATION_HASH = " + repr(derivation_hash()),
    ]
    for name, args, outputs, wrt, doc in specs():
        parts += ["", ""]
        parts.append(_function_source(name, args, _to_args(outputs, args), doc, printer))
        if wrt:
            grads = [sp.diff(o, w) for o in outputs for w in wrt]
            wnames = ", ".join(str(w) for w in wrt)
            parts += ["", ""]
            parts.append(
                _function_source(
                    name + "_d",
                    args,
                    _to_args(list(outputs) + grads, args),
                    f"Outputs of {name}, then d(output)/d({wnames}) for each output in turn.",
                    printer,
                )
            )
    return "\n".join(parts) + "\n"


def write(path: Path = TARGET) -> Path:
    """Generate and write atomically (temporary file, then rename)."""
    text = generate()
    return atomic_write(path, lambda fh: fh.write(text.encode()))


def main(argv=None) -> int:
    p = write()
    print(f"wrote {p} ({len(p.read_text().splitlines())} lines, SymPy {sp.__version__})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
