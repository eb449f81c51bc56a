"""Benchmark: body maps (issue 15): an unbalanced body's atlas on one core, and bodies per second on 1 and 2 workers.

Run with ``make bench`` (or ``python benchmarks/bench_maps.py``). The
bodies are twelve unbalanced ones from the map's default ranges. Their
reference atlases (the balanced body of each ``lb``, shared by a grid row)
are built first, in an empty cache, and reported on their own line; the
bodies are then computed as :func:`quadgait.maps.morphology.body_map` does,
serially (one core) and on a local pool of two processes. Targets: at most
3 s per unbalanced body on one core, at least 1.8x on two workers.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time

#: Twelve unbalanced bodies: with fewer, the two-worker run waits at its end for the last body alone and the
#: ratio measures that wait more than the throughput of a sweep.
GRID = {"lb": [0.4, 0.5, 0.6], "kr": [0.75, 1.25, 1.5, 1.75]}


def main() -> int:
    cache = tempfile.mkdtemp(prefix="quadgait-bench-maps-")
    os.environ["QUADGAIT_CACHE"] = cache  # empty caches, before the package reads the variable
    try:
        return _measure()
    finally:
        shutil.rmtree(cache, ignore_errors=True)


def _measure() -> int:
    import numpy as np

    import quadgait as qg
    from quadgait.maps import morphology
    from quadgait.model.params import balanced_kr

    qg.residual_and_jacobian(qg.hopping_in_place())  # compile outside the timings
    t0 = time.perf_counter()
    for lb in GRID["lb"]:
        qg.cached_atlas(qg.Params(lb=lb, kr=balanced_kr(lb)))
    t_ref = (time.perf_counter() - t0) / len(GRID["lb"])
    n = len(GRID["lb"]) * len(GRID["kr"])
    runs = {}
    for jobs in (1, 2):
        t0 = time.perf_counter()
        ds = morphology.body_map(**GRID, jobs=jobs)
        runs[jobs] = (time.perf_counter() - t0, ds)
    (t1, d1), (t2, d2) = runs[1], runs[2]
    same = d1.equals(d2)
    done = int((d1["status"] == 1).sum())
    per_body = t1 / n
    lines = [
        "| workers | bodies | seconds | bodies per second |",
        "|---:|---:|---:|---:|",
        f"| 1 | {n} | {t1:.1f} | {n / t1:.3f} |",
        f"| 2 | {n} | {t2:.1f} | {n / t2:.3f} |",
        "",
        f"bodies: lb {GRID['lb']} x kr {GRID['kr']} ({done} of {n} done); identical maps on 1 and 2 workers: {same}",
        f"reference atlas (balanced body, one per lb, shared by a grid row): {t_ref:.1f} s each",
        f"unbalanced body on one core: {per_body:.1f} s on average (target <= 3 s: "
        f"{'met' if per_body <= 3 else 'NOT MET'})",
        f"scaling on two workers: {t1 / t2:.2f}x (target >= 1.8x: {'met' if t1 / t2 >= 1.8 else 'NOT MET'})",
        f"machine: {os.cpu_count()} cores, numpy {np.__version__}",
    ]
    sys.path.insert(0, os.path.dirname(__file__))
    from _results import report

    report("Body maps", "bench_maps.py", "\n".join(lines))
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
