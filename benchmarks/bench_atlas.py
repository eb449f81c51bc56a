"""Benchmark: the whole gait atlas from scratch, on one core, after compilation.

Run with ``make bench`` (or ``python benchmarks/bench_atlas.py``). Prints the
number of points, the seconds and the milliseconds per point for
``build_atlas()`` with one process and with ``jobs=2``, and checks that
both give identical arrays. The build is the complete atlas: every family, its
multipliers, located folds and stability changes, admissibility, explained
special points, and the mirror images (made on first use, so asked for here).
Targets: at most 30 s on one core (issue 3), at most 10 s for the complete
atlas (issue 14).
"""

from __future__ import annotations

import os
import time

import numpy as np

import quadgait as qg


def main():
    qg.residual_and_jacobian(qg.hopping_in_place())  # compile (or load the cache) outside the timing
    rows = []
    atlases = {}
    for jobs in (1, 2):
        t0 = time.perf_counter()
        atlas = qg.build_atlas(jobs=jobs)
        assert atlas.mirrors and atlas.admissibility  # made by the builder: part of the complete atlas, timed
        dt = time.perf_counter() - t0
        atlases[jobs] = atlas
        rows.append((jobs, atlas.n_points(), dt))
    a, b = atlases[1], atlases[2]
    same = a.families.keys() == b.families.keys() and a.mirrors.keys() == b.mirrors.keys()
    same = same and all(np.array_equal(a.gaits(k), b.gaits(k)) for k in a.keys())
    same = same and np.array_equal(a.junction_z, b.junction_z)
    same = same and [(s.category, s.note) for s in a.special] == [(s.category, s.note) for s in b.special]
    same = same and all(
        np.array_equal(x.values(), y.values()) for x, y in zip(a.admissibility, b.admissibility, strict=True)
    )
    lines = ["| jobs | points | seconds | ms per point |", "|---:|---:|---:|---:|"]
    for jobs, n, dt in rows:
        lines.append(f"| {jobs} | {n} | {dt:.2f} | {1e3 * dt / n:.1f} |")
    lines.append("")
    lines.append(
        f"identical with jobs=1 and jobs=2 (families, mirrors, junctions, special points, admissibility): {same}"
    )
    lines.append(f"target: one core <= 30 s: {'met' if rows[0][2] <= 30 else 'NOT MET'}")
    lines.append(f"target: the complete atlas on one core <= 10 s: {'met' if rows[0][2] <= 10 else 'NOT MET'}")
    lines.append(f"machine: {os.cpu_count()} cores")
    lines.append("")
    lines.append(atlases[1].summary())
    from _results import report

    report("Gait atlas", "bench_atlas.py", "\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
