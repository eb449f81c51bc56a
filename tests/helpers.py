"""Helpers shared by the tests."""

import importlib.util
import sys

import numpy as np


def mirror(z):
    """Swap left and right legs in a Z vector (LH <-> RH, LF <-> RF)."""
    z = np.asarray(z, dtype=float)
    w = z.copy()
    # legs at t=0: (a, da) pairs at 5+2i; events (td, lo) at 13+2i
    for a, b in ((0, 2), (1, 3)):
        w[5 + 2 * a : 7 + 2 * a], w[5 + 2 * b : 7 + 2 * b] = (
            z[5 + 2 * b : 7 + 2 * b],
            z[5 + 2 * a : 7 + 2 * a],
        )
        w[13 + 2 * a : 15 + 2 * a], w[13 + 2 * b : 15 + 2 * b] = (
            z[13 + 2 * b : 15 + 2 * b],
            z[13 + 2 * a : 15 + 2 * a],
        )
    return w


def bounding_like(z, rng, shift=0.08, pitch=0.3, noise=0.02):
    """A hand-built bounding-like state: the front pair lands later than the hind pair, torso pitching."""
    w = np.array(z, dtype=float)
    w[4] = pitch
    w[[15, 16, 19, 20]] += shift
    w[5:13] += noise * rng.standard_normal(8)
    return w


def rewrite_npz(src, dst, change):
    """Copy the ``.npz`` file ``src`` to ``dst`` with ``change(data)`` applied to its arrays (a dict) on the way."""
    with np.load(src) as f:
        data = {k: f[k] for k in f.files}
    change(data)
    np.savez(dst, **data)


def survivors(*markers: bytes) -> list:
    """Command lines of the processes still running whose command line holds one of ``markers``."""
    import os
    from pathlib import Path

    left = []
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
            except OSError:
                continue
            if any(m in cmd for m in markers):
                left.append(cmd.replace(b"\0", b" ")[:200])
    return left


def family_tangent(z, label, params=None):
    """Unit tangent (22,) of the family ``label`` at its gait ``z`` (in ``Fix(G)`` of the family's symmetry)."""
    from quadgait.gaits.problems import GaitProblem
    from quadgait.gaits.symmetry import symmetry_of_label

    prob = GaitProblem(params, symmetry_of_label(label))
    u = prob.reduce(z)
    t = prob.embed(prob.tangent(u, prob.evaluate(u)[1]))
    return t / np.linalg.norm(t)


def energy_slope(z, t, params=None, h=1e-6):
    """The derivative of the apex energy along the direction ``t`` at ``z``, by central differences.

    Energy is conserved along a stride, so the apex energy is the gait's; a family's energy turns back where
    this vanishes along its tangent.
    """
    from quadgait.model.dynamics import energy
    from quadgait.model.layout import apex_state, event_times, stance_at_start

    contacts = stance_at_start(event_times(z)).astype(bool)  # the same legs on the ground at z +- h t

    def e(w):
        return float(energy(apex_state(w), params, contacts))

    return (e(z + h * t) - e(z - h * t)) / (2 * h)


def course_build(root):
    """``course/build.py`` of the project ``root``, imported as the module ``course_build``."""
    spec_ = importlib.util.spec_from_file_location("course_build", root / "course" / "build.py")
    mod = importlib.util.module_from_spec(spec_)
    sys.modules[spec_.name] = mod  # its dataclasses look their module up there
    spec_.loader.exec_module(mod)
    return mod


def split_solutions(cells):
    """A chapter's cells outside its exercises' solutions, and the cells of those solutions: ``(kept, solutions)``.

    Found here, from the ``{solution-start}`` and ``{solution-end}`` Markdown cells, not by the book's extension
    (book/_ext/editions.py), so that the checks of the editions do not trust what they check. ``cells`` are
    nbformat cells or the dicts of a notebook's JSON (``source`` a string or a list of lines).
    """
    kept, solutions, inside = [], [], False
    for c in cells:
        source = c["source"] if isinstance(c["source"], str) else "".join(c["source"])
        marker = c["cell_type"] == "markdown"
        inside = inside or (marker and "{solution-start}" in source)
        (solutions if inside else kept).append(c)
        inside = inside and not (marker and "{solution-end}" in source)
    return kept, solutions
