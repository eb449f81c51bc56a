"""The table of bad values swept over the public functions (run by tests/test_robustness.py in a subprocess).

Every case must end in a ``ValueError`` or ``TypeError`` whose message names
what was wrong, or in a result without NaN; it must not hang (the parent
process has a time limit) or crash. Run as a script, it prints one line per
case: ``ok <case>`` or ``BAD <case>: <what happened>``.
"""

import sys

import numpy as np

import quadgait as qg


def bad_z():
    """``(name, Z)``: vectors that are not strides (or barely are)."""
    base = qg.hopping_in_place()
    out = [("empty", np.zeros(0)), ("21 numbers", base[:21]), ("23 numbers", np.r_[base, 1.0])]
    out += [("column", base[:, None]), ("strings", np.array(["a"] * 22)), ("None", None), ("a dict", {"dx": 1})]
    out += [("objects", np.array([object()] * 22, dtype=object)), ("complex", base + 1e-9j)]
    for i, name in ((0, "dx"), (1, "y"), (4, "dphi"), (13, "td_LH"), (21, "T")):
        for label, v in (("nan", np.nan), ("inf", np.inf), ("-inf", -np.inf), ("1e300", 1e300), ("-1e300", -1e300)):
            z = base.copy()
            z[i] = v
            out.append((f"{name}={label}", z))
    for label, changes in (
        ("T=0", {21: 0.0}),
        ("T<0", {21: -1.0}),
        ("T=1e-300", {21: 1e-300}),
        ("y=0", {1: 0.0}),
        ("y<0", {1: -1.0}),
        ("y=1e-300", {1: 1e-300}),
        ("dx=1e8", {0: 1e8}),
        ("T=1e6", {21: 1e6}),
    ):
        z = base.copy()
        for i, v in changes.items():
            z[i] = v
        out.append((label, z))
    return out


def functions():
    """``(name, f(z))`` for the public functions of a ``Z``."""
    return [
        ("residual", qg.residual),
        ("residual scipy", lambda z: qg.residual(z, backend="scipy")),
        ("jacobian", qg.jacobian),
        ("residual_and_jacobian", qg.residual_and_jacobian),
        ("simulate", lambda z: qg.simulate(z, samples=50).state),
        ("classify", qg.classify),
        ("footfall", lambda z: qg.footfall(z)["duty"]),
        ("floquet", qg.floquet),
        ("replay", lambda z: qg.replay(z).state),
        ("clearance", qg.clearance),
        ("early_crossings", lambda z: np.nan_to_num(qg.early_crossings(z))),  # nan is documented: no crossing
        ("describe", qg.gaits.describe),
    ]


def scalar_cases():
    """``(name, thunk)`` for the scalar arguments of the other public functions."""
    cases = []
    for v in (np.nan, np.inf, -1.0, 0.0, 1e300, "x", None, True):
        cases += [
            (f"hopping_in_place({v!r})", lambda v=v: qg.hopping_in_place(v)),
            (f"hopping_period({v!r})", lambda v=v: qg.hopping_period(v)),
            (f"find_pronking({v!r})", lambda v=v: qg.find_pronking(v)),
            (f"build_atlas(max_speed={v!r})", lambda v=v: qg.build_atlas(max_speed=v)),
            (f"build_atlas(jobs={v!r})", lambda v=v: qg.build_atlas(jobs=v)),
            (f"Params(k={v!r})", lambda v=v: qg.Params(k=v)),
            (f"Params(lb={v!r})", lambda v=v: qg.Params(lb=v)),
            (f"replay(t_max_factor={v!r})", lambda v=v: qg.replay(qg.hopping_in_place(), t_max_factor=v)),
            (f"simulate(samples={v!r})", lambda v=v: qg.simulate(qg.hopping_in_place(), samples=v)),
            (f"ContinuationOptions(step={v!r})", lambda v=v: qg.ContinuationOptions(step=v)),
            (f"ContinuationOptions(p_max={v!r})", lambda v=v: qg.ContinuationOptions(p_max=v)),
            (f"energy(state={v!r})", lambda v=v: qg.energy(np.full(14, v))),
        ]
    cases += [("classify(tol=nan)", lambda: qg.classify(qg.hopping_in_place(), tol=np.nan))]
    cases += [("residual(params=dict)", lambda: qg.residual(qg.hopping_in_place(), params={"k": 1}))]
    cases += [("residual(backend=x)", lambda: qg.residual(qg.hopping_in_place(), backend="x"))]
    return cases


def module_cases(tmp):
    """``(name, thunk)`` for the public modules' functions: bad values, paths of every kind."""
    import os

    from quadgait.analysis import stability
    from quadgait.atlas import storage as atlasfile
    from quadgait.gaits import bodies, branching, problems, symmetry
    from quadgait.maps import morphology

    hop = qg.hopping_in_place()
    (tmp / "file").write_text("x")
    (tmp / "empty.npz").write_bytes(b"")
    (tmp / "random.npz").write_bytes(os.urandom(256))
    (tmp / "folder.npz").mkdir(exist_ok=True)
    paths = ["missing.npz", "folder.npz", "empty.npz", "random.npz", "file/under.npz", "file", "a.txt"]
    cases = []
    for path in paths:
        cases.append((f"load_atlas({path})", lambda path=path: atlasfile.load_atlas(tmp / path)))
        cases.append((f"save_atlas(None, {path})", lambda path=path: atlasfile.save_atlas(None, tmp / path)))
    for path in (None, 3, ["a"], b"\x00"):
        cases.append((f"load_atlas({path!r})", lambda path=path: atlasfile.load_atlas(path)))
    for v in (np.nan, -1.0, 1e300, "x"):
        cases += [
            (f"continue_parameter(value={v!r})", lambda v=v: bodies.continue_parameter(hop, None, "kr", v)),
            (f"continue_junction(bounds={v!r})", lambda v=v: bodies.continue_junction(hop, None, "J", (v, 3.0))),
            (f"junction_path(bounds={v!r})", lambda v=v: morphology.junction_path("B", parameter="J", bounds=(v, 3))),
            (f"first_pronking_branch_point(start={v!r})", lambda v=v: branching.first_pronking_branch_point(start=v)),
            (f"stability_changes(points={v!r})", lambda v=v: stability.stability_changes(np.full((3, 22), v))),
            (f"return_map(state={v!r})", lambda v=v: stability.return_map(hop, state=np.full(12, v))),
            (f"sweep_bodies(lbs={v!r})", lambda v=v: morphology.sweep_bodies((v,), ())),
        ]
    for name in ("L", "x", "", None):
        cases.append(
            (f"continue_parameter(name={name!r})", lambda name=name: bodies.continue_parameter(hop, None, name, 1))
        )
        cases.append(
            (
                f"junction_path(parameter={name!r})",
                lambda n=name: morphology.junction_path("B", parameter=n, bounds=(1, 3)),
            )
        )
    cases += [
        ("junction_path(name=Q)", lambda: morphology.junction_path("Q", parameter="J", bounds=(1.9, 2.1))),
        ("GaitProblem(symmetry=x)", lambda: problems.GaitProblem(None, "x")),
        ("swap(pair=x)", lambda: symmetry.swap(hop, "x")),
        ("continuation(u0=nan)", lambda: qg.continuation(problems.GaitProblem(), np.full(14, np.nan), np.ones(14))),
        ("Atlas.point(label=XX)", lambda: qg.cached_atlas().point("XX")),
        ("Atlas.junction(name=Q)", lambda: qg.cached_atlas().junction("Q")),
    ]
    return cases


def plotting_cases():
    """``(name, thunk)`` for the figures: bad labels, quantities and values."""
    import matplotlib

    matplotlib.use("Agg")
    from quadgait.figures import plotting as qp

    atlas, tr = qg.cached_atlas(), qg.simulate(qg.hopping_in_place(), samples=20)
    return [
        ("plot_legs(quantity=x)", lambda: qp.plot_legs(tr, quantity="x")),
        ("plot_family(label=XX)", lambda: qp.plot_family(atlas, "XX")),
        ("plot_family(values=short)", lambda: qp.plot_family(atlas, "PF", values=([1.0], [1.0]))),
        ("plot_branches(x=speed)", lambda: qp.plot_branches(atlas, x="speed")),
        ("animate_strides([])", lambda: qp.animate_strides([])),
        ("gait_sheet(nan)", lambda: qp.gait_sheet(np.full(22, np.nan))),
        ("draw_quadruped(state=short)", lambda: qp.draw_quadruped(np.zeros(3))),
    ]


def _finite(value) -> bool:
    if isinstance(value, (str, bool)) or value is None:
        return True
    if isinstance(value, (tuple, list)):
        return all(_finite(v) for v in value)
    if isinstance(value, (float, int, np.ndarray, np.floating, complex)):
        return bool(np.all(np.isfinite(np.asarray(value, dtype=complex))))
    return True


def run(name, thunk):
    try:
        value = thunk()
    except (ValueError, TypeError) as exc:
        text = str(exc)
        return (
            "ok" if text and len(text) < 500 and "\n" not in text.strip() else f"BAD {name}: unclear message {text!r}"
        )
    except qg.ContinuationError as exc:  # a documented failure of the numerics
        return "ok" if str(exc) else f"BAD {name}: empty message"
    except (KeyError, IndexError) as exc:
        return f"BAD {name}: {type(exc).__name__}: {exc}"
    except Exception as exc:  # noqa: BLE001 - anything else is what the sweep looks for
        return f"BAD {name}: {type(exc).__name__}: {exc}"
    return "ok" if _finite(value) else f"BAD {name}: NaN or inf in the result"


def main() -> int:
    import tempfile
    from pathlib import Path

    cases = [(f"{fn} on {zn}", (lambda f=f, z=z: f(z))) for zn, z in bad_z() for fn, f in functions()]
    cases += scalar_cases()
    cases += module_cases(Path(tempfile.mkdtemp()))
    cases += plotting_cases()
    bad = 0
    for name, thunk in cases:
        verdict = run(name, thunk)
        print(verdict if verdict != "ok" else f"ok {name}", flush=True)
        bad += verdict != "ok"
    print(f"{len(cases)} cases, {bad} bad", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
