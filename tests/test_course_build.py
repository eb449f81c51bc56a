"""The course's build script on copies of its sources: the rules it enforces, without building the course.

Building the whole course (``make course``) and checking what it made is ``tests/test_course.py``.
"""

import json
import shutil
from pathlib import Path

import pytest

from helpers import course_build

ROOT = Path(__file__).parents[1]
SOURCES = ROOT / "course" / "assignments"


@pytest.fixture(scope="module")
def build():
    return course_build(ROOT)


def test_a_question_whose_points_are_not_its_tests_points_fails_the_build(build, tmp_path):
    source = tmp_path / "a05-continuation.py"
    text = (SOURCES / source.name).read_text()
    assert build.load(SOURCES / source.name).questions[0].points == 5  # the copy below changes q1's 5 points
    source.write_text(text.replace("# name: q1\n# points: 5\n", "# name: q1\n# points: 6\n", 1))
    with pytest.raises(ValueError) as err:
        build.load(source)
    assert str(err.value) == "a05-continuation.py q1: the question has points: 6 but its tests' points add up to 5"
    source.write_text(text.replace("hidden: true\npoints: 3\n", "hidden: true\npoints: 2\n", 1))  # or a test's
    with pytest.raises(ValueError, match="q1: the question has points: 5 but its tests' points add up to 4$"):
        build.load(source)


def test_the_guides_table_is_the_sources_and_check_fails_when_it_is_not(build, tmp_path, monkeypatch):
    all_ = build.assignments()
    table = build.guide_table(all_)
    assert "| 5 | {ref}`Fixed secant steps against adaptive steps <course-a05-continuation>` |" in table
    assert "| 60 min | 5 + 3 | 6 s |" in table  # a05: q1's 5 points graded automatically, q2's 3 by hand
    pages = shutil.copytree(ROOT / "book" / "course", tmp_path / "course")
    monkeypatch.setattr(build, "PAGES", pages)
    assert build.check_pages(all_) == []
    guide = pages / "guide.md"
    guide.write_text(guide.read_text().replace("| 60 min | 5 + 3 | 6 s |", "| 60 min | 5 + 4 | 6 s |", 1))
    assert build.check_pages(all_) == ["guide.md"]
    guide.write_text(guide.read_text().replace(build.GUIDE_TABLE[0], "", 1))
    with pytest.raises(ValueError, match="guide.md has no"):
        build.check_pages(all_)


def test_assignments_are_named_by_number_or_full_name_and_an_unknown_one_is_one_line(build):
    all_ = build.assignments()
    assert [a.name for a in build.select(all_, ["a05"])] == ["a05-continuation"]
    assert [a.name for a in build.select(all_, ["a07-half-bounding", "a05", "a07"])] == [
        "a07-half-bounding",
        "a05-continuation",
    ]
    assert build.select(all_, []) == all_
    for wrong in ("a99", "a0", "continuation", "a05-cont"):
        with pytest.raises(SystemExit) as err:
            build.select(all_, [wrong])
        assert str(err.value).startswith(f"no assignment {wrong!r} in ") and "\n" not in str(err.value)


def test_a_copied_course_builds_its_pages_with_root(build, tmp_path, capsys):
    """--root: the pages are read from and written into the copy, and --check reads the copy's."""
    here = build.ROOT
    shutil.copytree(ROOT / "course", tmp_path / "course", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "book" / "course", tmp_path / "book" / "course")
    a05 = tmp_path / "course" / "assignments" / "a05-continuation.py"
    a05.write_text(a05.read_text().replace("# minutes: 60\n", "# minutes: 65\n", 1))
    try:
        assert build.main(["--root", str(tmp_path), "--check"]) == 1
        assert "out of date: index.md, a05-continuation.md, guide.md" in capsys.readouterr().err
        assert build.main(["--root", str(tmp_path), "--pages"]) == 0
        assert build.main(["--root", str(tmp_path), "--check"]) == 0
        assert "| 65 min | 5 + 3 | 6 s |" in (tmp_path / "book" / "course" / "guide.md").read_text()
        assert "About 65 minutes" in (tmp_path / "book" / "course" / "a05-continuation.md").read_text()
    finally:
        build.use_root(here)
    assert build.check_pages(build.assignments()) == []  # the repository's own pages were not touched
    with pytest.raises(SystemExit, match="no course/assignments folder in"):
        build.main(["--root", str(tmp_path / "nothing"), "--pages"])
    build.use_root(here)


def _pins(path):
    lines = [ln.split(";")[0].strip() for ln in path.read_text().splitlines() if ln.strip() and ln[0] != "#"]
    return {name.lower().replace("_", "-"): version for name, version in (ln.split("==") for ln in lines)}


def test_the_student_kits_pins_are_the_notebooks_needs_at_the_developers_versions():
    kit, dev = _pins(ROOT / "course" / "student" / "requirements.txt"), _pins(ROOT / "requirements.txt")
    wanted = _pins(ROOT / "course" / "student" / "requirements.in")
    assert {"numpy", "numba", "scipy", "sympy", "otter-grader", "jupyterlab", "ipykernel"} <= set(wanted)
    assert all(kit[name] == version for name, version in wanted.items())
    tools = {"sphinx", "jupyter-book", "playwright", "ruff", "pytest", "dask", "distributed", "zarr", "codespell"}
    assert not tools & set(kit), "no book, browser, lint, test or cluster tool in the kit"
    platform_only = {"appnope", "colorama", "pywinpty"}
    assert {n: v for n, v in kit.items() if dev.get(n) != v}.keys() <= platform_only | {"soupsieve"}
    assert 100 < len(kit) < len(dev) - 50


def test_the_course_cites_the_chapters_by_their_labels(build):
    # CHAPTER_LABELS is what each chapter's title is labelled in the book (its notebook's first line)
    labels = {11: "course-index"}
    for nb in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        first = json.loads(nb.read_text())["cells"][0]["source"][0].strip()
        assert first.startswith("(") and first.endswith(")="), f"{nb.name} does not label its title"
        labels[int(nb.name[:2])] = first[1:-2]
    assert build.CHAPTER_LABELS == labels
    assert build.chapter_refs("as chapter 4 shows\n```python\n# chapter 4\n```\n") == (
        "as {numref}`chapter %s <ch-poincare>` shows\n```python\n# chapter 4\n```\n"
    )
