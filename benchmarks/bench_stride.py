"""Benchmark: compiled stride kernels against the project's plain SciPy backend.

Run with ``make bench`` (or ``python benchmarks/bench_stride.py``). Prints,
for a set of pronking and bounding-like states across the speed range, the
median time per residual for both backends, their ratio, the Jacobian's cost
in residuals, and the time of a warm-cache import plus first call (measured
in a fresh interpreter). Targets (issue 2): residual >= 100x faster than
SciPy, Jacobian <= 10 residuals, warm import + first call < 1 s.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import quadgait as qg


def states():
    """Named test states: pronking solutions across the speed range and bounding-like versions of them."""
    out = {}
    z = None
    for dx in (1.0, 3.0, 6.0, 10.5):
        z = qg.find_pronking(dx, z0=z)
        out[f"pronking dx={dx:g}"] = z
    rng = np.random.default_rng(7)
    for name in list(out):
        zb = out[name].copy()
        zb[4] = 0.3  # pitching
        zb[[15, 16, 19, 20]] += 0.05  # front pair lands later than the hind pair
        zb[5:13] += 0.02 * rng.standard_normal(8)
        out[name.replace("pronking", "bounding-like")] = zb
    return out


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def median_time(f, repeat, number=1):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        ts.append((time.perf_counter() - t0) / number)
    return float(np.median(ts))


WARM_START = """
import time
t0 = time.perf_counter()
import quadgait as q
t1 = time.perf_counter()
q.residual(q.hopping_in_place())
q.jacobian(q.hopping_in_place())
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def warm_start_time():
    """(import, first residual + Jacobian) seconds in a fresh interpreter with numba's cache warm."""
    subprocess.run([sys.executable, "-c", WARM_START], check=True, capture_output=True)  # warm the cache
    out = subprocess.run([sys.executable, "-c", WARM_START], check=True, capture_output=True, text=True)
    t_import, t_first = (float(v) for v in out.stdout.split())
    return t_import, t_first


def main():
    qg.residual_and_jacobian(qg.hopping_in_place())  # compile outside the timings
    rows = []
    for name, z in states().items():
        t_res = median_time(lambda z=z: qg.residual(z), repeat=15, number=20)
        t_jac = median_time(lambda z=z: qg.jacobian(z), repeat=15, number=5)
        t_sci = median_time(lambda z=z: qg.residual(z, backend="scipy"), repeat=5)
        diff = np.abs(qg.residual(z) - qg.residual(z, backend="scipy")).max()
        rows.append((name, t_res, t_jac, t_sci, diff))
    t_import, t_first = warm_start_time()
    warm = t_import + t_first
    header = ("state", "residual (us)", "Jacobian (us)", "Jacobian / residual", "SciPy residual (ms)")
    header += ("SciPy / compiled", "max diff")
    lines = ["| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    for name, tr, tj, ts, diff in rows:
        cells = (name, f"{tr * 1e6:.0f}", f"{tj * 1e6:.0f}", f"{tj / tr:.1f}", f"{ts * 1e3:.1f}")
        cells += (f"{ts / tr:.0f}x", f"{diff:.1e}")
        lines.append("| " + " | ".join(cells) + " |")
    ratios = [ts / tr for _, tr, _, ts, _ in rows]
    jr = [tj / tr for _, tr, tj, _, _ in rows]
    lines.append("")
    lines.append(f"median SciPy/compiled ratio: {np.median(ratios):.0f}x (min {min(ratios):.0f}x; target >= 100x)")
    goal = "met" if np.median(ratios) >= 200 else "NOT MET"
    lines.append(f"body-map goal (issue 15): median ratio >= 200x: {goal}")
    lines.append(f"max Jacobian cost: {max(jr):.1f} residuals (target <= 10)")
    lines.append(
        f"warm-cache import + first residual and Jacobian: {warm:.2f} s "
        f"(import {t_import:.2f} s, cached kernels {t_first:.2f} s; target < 1 s)"
    )
    lines.append(
        f"machine: {cpu_model()}, {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )
    ok = np.median(ratios) >= 100 and min(ratios) >= 100 and max(jr) <= 10 and warm < 1.0
    lines.append("all targets met" if ok else "NOT ALL TARGETS MET (see the lines above)")
    from _results import report

    report("Stride kernels", "bench_stride.py", "\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
