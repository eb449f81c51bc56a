"""Benchmark: Floquet multipliers of the whole atlas, and the morphology sweep.

Run with ``make bench`` (or ``python benchmarks/bench_stability.py``).

- Multipliers: ``quadgait.floquet`` (exact Jacobian, compiled) for every
  point of the default atlas, one core, against the plain SciPy way of
  getting the same matrix: central differences of the return map computed by
  the event-driven replay (``solve_ivp``), timed on a sample of gaits. Target
  (issue 6): every atlas point in at most 30 s on one core.
- Stability changes: locating them on the branches (part of ``build_atlas``).
- Morphology: one unbalanced body's atlas, one core, and the default sweep
  (``morphology.morphology_sweep``, 11 bodies, ``jobs=2``) into an empty
  cache, which is what a first build of the book pays.
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np

import quadgait as qg
from quadgait.analysis.stability import replay_map_jacobian
from quadgait.maps import morphology


def main():
    qg.residual_and_jacobian(qg.hopping_in_place())  # compile outside the timing
    atlas = qg.build_atlas()
    points = [z for pts in atlas.families.values() for z in pts]
    t0 = time.perf_counter()
    for z in points:
        qg.floquet(z)
    t_exact = time.perf_counter() - t0
    sample = [atlas.point(lab) for lab in atlas.families]
    t0 = time.perf_counter()
    worst = 0.0
    for z in sample:
        M = qg.stability.return_map_jacobian(z)
        worst = max(worst, np.abs(M - replay_map_jacobian(z)).max() / np.abs(M).max())
    t_scipy = (time.perf_counter() - t0) / len(sample)
    per_exact = t_exact / len(points)
    lines = ["| task | points | seconds | ms per point | ratio |", "|---|---:|---:|---:|---:|"]
    lines.append(
        f"| floquet, every atlas point (compiled, exact) | {len(points)} | {t_exact:.2f} | {1e3 * per_exact:.2f} | 1 |"
    )
    lines.append(
        f"| replay + central differences (SciPy), sample | {len(sample)} | {t_scipy * len(sample):.2f} "
        f"| {1e3 * t_scipy:.0f} | {t_scipy / per_exact:.0f}x slower |"
    )
    lines.append("")
    lines.append(f"largest relative difference of the two Jacobians on the sample: {worst:.1e}")
    lines.append(f"target: multipliers of every point <= 30 s on one core: {'met' if t_exact <= 30 else 'NOT MET'}")
    lines.append(f"stability changes located by build_atlas: {len(atlas.stability)}; whole build {atlas.seconds:.2f} s")
    t0 = time.perf_counter()
    lopsided = qg.build_atlas(qg.Params(kr=0.75))
    lines.append(
        f"atlas of an unbalanced body (kr = 0.75), one core: {time.perf_counter() - t0:.1f} s, "
        f"{lopsided.n_points()} points, families {', '.join(lopsided.families)}"
    )
    old = os.environ.get("QUADGAIT_CACHE")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["QUADGAIT_CACHE"] = cache
        try:
            t0 = time.perf_counter()
            bodies = morphology.sweep_bodies()
            morphology.morphology_sweep(bodies, jobs=2)
            t_sweep = time.perf_counter() - t0
        finally:
            if old is None:
                del os.environ["QUADGAIT_CACHE"]
            else:
                os.environ["QUADGAIT_CACHE"] = old
    lines.append(f"morphology sweep, {len(bodies)} bodies, jobs=2, empty cache: {t_sweep:.1f} s")
    lines.append(f"machine: {os.cpu_count()} cores")
    from _results import report

    report("Stability and morphology", "bench_stability.py", "\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
