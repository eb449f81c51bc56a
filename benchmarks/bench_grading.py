"""Benchmark: grading a class with ``python -m quadgait grade`` (needs ``make course`` first).

Run with ``python benchmarks/bench_grading.py [--write]`` (``make bench`` does, when the course is built).

A class of 30 typical submissions, spread over the twelve assignments: a
third complete (the instructor's solution), a third partly done (the first
answer cell left as handed out), a third as handed out. None times out.
Each notebook runs in its own sandbox (bubblewrap, seccomp, the monitor),
as in any grading: the isolation is part of the time. They are graded
twice: two at a time (``jobs=2``, both cores) and one at a time, so that
the table shows what the second core buys. The sandbox's caches are warmed
first (once per version of the package), outside the timings. Target
(issue 24): the class in at most 3 minutes with both cores. Grading runs
each notebook in its own kernel, so there is no SciPy counterpart to
compare with.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import nbformat

from quadgait.course import sandbox
from quadgait.course.gradebook import grade

ROOT = Path(__file__).parents[1]
COURSE = ROOT / "_build" / "course"
CLASS = 30


def _partial(name: str):
    """The solution with its first answer cell as the student got it (that question left undone)."""
    solution = nbformat.read(COURSE / "solutions" / f"{name}.ipynb", as_version=4)
    student = nbformat.read(COURSE / "student" / "assignments" / f"{name}.ipynb", as_version=4)

    def answers(nb, tag):
        return [c for c in nb.cells if c.cell_type == "code" and tag in c.metadata.get("tags", [])]

    answers(solution, "otter_assign_solution_cell")[0].source = answers(student, "otter_answer_cell")[0].source
    return solution


def make_class(folder: Path) -> None:
    names = sorted(p.stem for p in (COURSE / "solutions").glob("*.ipynb"))
    for i in range(CLASS):
        name = names[i % len(names)]
        kind = ("complete", "partial", "blank")[i % 3]
        if kind == "complete":
            nb = nbformat.read(COURSE / "solutions" / f"{name}.ipynb", as_version=4)
        elif kind == "partial":
            nb = _partial(name)
        else:
            nb = nbformat.read(COURSE / "student" / "assignments" / f"{name}.ipynb", as_version=4)
        nbformat.write(nb, folder / f"student{i:02d}-{kind}-{name}.ipynb")


def main() -> None:
    if not (COURSE / "autograder").is_dir():
        print("bench_grading: the course is not built (run `make course` first); skipped")
        return
    if sandbox.unavailable():
        print(f"bench_grading: no sandbox here ({sandbox.unavailable()}); skipped")
        return
    with tempfile.TemporaryDirectory() as tmp:
        subs = Path(tmp) / "subs"
        subs.mkdir()
        make_class(subs)
        bodies = [{"omega2": 22.0}]  # the atlas a07 hands out
        t0 = time.perf_counter()
        sandbox.warm_caches(sandbox.Launcher(), bodies=bodies)
        warm = time.perf_counter() - t0
        times, rows = {}, None
        for jobs in (2, 1):
            t0 = time.perf_counter()
            rows = grade(subs, Path(tmp) / f"grades{jobs}.csv", autograder=COURSE / "autograder", jobs=jobs,
                         progress=False)  # fmt: skip
            times[jobs] = time.perf_counter() - t0
    full = sum(1 for r in rows if r["total"] == r["max"])
    lines = ["| jobs | notebooks | seconds | seconds per notebook | speed-up |", "|---:|---:|---:|---:|---:|"]
    for jobs in (1, 2):
        lines.append(
            f"| {jobs} | {CLASS} | {times[jobs]:.1f} | {times[jobs] / CLASS:.2f} | {times[1] / times[jobs]:.2f}x |"
        )
    lines.append("")
    lines.append(f"notebooks with full automatic marks: {full} of {CLASS} (the complete third)")
    lines.append(f"every notebook in its own sandbox; the caches warmed first ({warm:.1f} s, not in the table)")
    lines.append(f"target: a class of 30 in at most 3 minutes on two cores: {'met' if times[2] <= 180 else 'NOT MET'}")
    text = "\n".join(lines)
    print(text)
    if "--write" in sys.argv[1:]:
        sys.path.insert(0, str(Path(__file__).parent))
        from _results import write_section

        write_section("Grading a class", "python benchmarks/bench_grading.py --write", text)


if __name__ == "__main__":
    main()
