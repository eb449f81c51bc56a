"""The course's build script on copies of its sources: the rules it enforces, without building the course.

Building the whole course (``make course``) and checking what it made is ``tests/test_course.py``.
"""

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
SOURCES = ROOT / "course" / "assignments"


@pytest.fixture(scope="module")
def build():
    spec_ = importlib.util.spec_from_file_location("course_build", ROOT / "course" / "build.py")
    mod = importlib.util.module_from_spec(spec_)
    sys.modules[spec_.name] = mod  # its dataclasses look their module up there
    spec_.loader.exec_module(mod)
    return mod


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
