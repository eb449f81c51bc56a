"""Benchmark: the whole gait atlas from scratch, on one core, after compilation.

Run with ``make bench`` (or ``python benchmarks/bench_atlas.py``). Prints the
number of points, the seconds and the milliseconds per point for
``build_atlas()`` with one process and with ``jobs=2``, and checks that
both give identical arrays. Target (issue 3): at most 30 s on one core.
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
        dt = time.perf_counter() - t0
        atlases[jobs] = atlas
        rows.append((jobs, atlas.n_points(), dt))
    same = all(np.array_equal(atlases[1].families[k], atlases[2].families[k]) for k in atlases[1].families)
    lines = ["| jobs | points | seconds | ms per point |", "|---:|---:|---:|---:|"]
    for jobs, n, dt in rows:
        lines.append(f"| {jobs} | {n} | {dt:.2f} | {1e3 * dt / n:.1f} |")
    lines.append("")
    lines.append(f"identical arrays with jobs=1 and jobs=2: {same}")
    lines.append(f"target: one core <= 30 s: {'met' if rows[0][2] <= 30 else 'NOT MET'}")
    lines.append(f"machine: {os.cpu_count()} cores")
    lines.append("")
    lines.append(atlases[1].summary())
    from _results import report

    report("Gait atlas", "bench_atlas.py", "\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
