"""Benchmark: bifurcation curves over the body (issue 30) against the body map.

Run with ``make bench`` (or ``python benchmarks/bench_curves.py``). Every
special point of the default atlas is followed over ``lb`` in [0.35, 0.65]
at ``kr = 1``, and along the balanced line (``kr = (1 - lb) / lb``), with
:func:`quadgait.bifurcation_curves` on two processes (one curve per task).
The default atlas is built first, outside the timing. Target: both sets in
under 50 s, against the 13 x 13 body map of ``make map`` (its time is in the
"Shipped body map" section of RESULTS.md).
"""

from __future__ import annotations

import os
import sys
import time

RANGE = (0.35, 0.65)
TARGET = 50.0


def main() -> int:
    import numpy as np

    import quadgait as qg

    load = os.getloadavg()[0]  # other work on the machine, before this run's own
    atlas = qg.build_atlas(admissibility=False)
    rows, total, worst = [], 0.0, 0.0
    for balanced in (False, True):
        t0 = time.perf_counter()
        curves = qg.bifurcation_curves(atlas, "lb", *RANGE, balanced=balanced, jobs=2)
        seconds = time.perf_counter() - t0
        total += seconds
        points = sum(len(c.value) for c in curves)
        worst = max([worst, *(float(c.residual.max()) for c in curves)])
        where = "balanced line" if balanced else "kr = 1"
        rows.append(f"| {where} | {len(curves)} | {len(curves.skipped)} | {points} | {seconds:.1f} |")
    lines = [
        "| lb in [0.35, 0.65] | curves | points not followed | curve points | seconds (2 processes) |",
        "|---|---:|---:|---:|---:|",
        *rows,
        "",
        f"largest residual of a curve point's defining equations: {worst:.1e} (at most 1e-9)",
        f"both sets: {total:.1f} s (target < {TARGET:g} s: {'met' if total < TARGET else 'NOT MET'}); "
        "the 13 x 13 body map: see Shipped body map",
        f"machine: {os.cpu_count()} cores, load average {load:.1f} at the start, numpy {np.__version__}",
    ]
    sys.path.insert(0, os.path.dirname(__file__))
    from _results import report

    report("Bifurcation curves", "bench_curves.py", "\n".join(lines))
    return 0 if worst <= 1e-9 else 1


if __name__ == "__main__":
    raise SystemExit(main())
