"""Modules talk in types, not strings (issue 25): end reasons and kinds are enums, families are Family objects.

The static check reads every module of the package: none may take a label's first letter, parse a reason by its
prefix, or compare a special point's kind or an end reason with a string.
"""

import ast
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import quadgait
import quadgait as qg
from quadgait.engine.core import EndReason
from quadgait.gaits.branching import GaitEnd, gait_stop
from quadgait.gaits.families import FAMILY_KINDS, GALLOP, HIND_SPLIT, MIRRORS, PRONKING, family_of
from quadgait.gaits.problems import GaitProblem

SRC = Path(quadgait.__file__).parent
#: Names that hold a family label or key in the package.
LABEL_NAMES = ("label", "lab", "key", "host", "parent", "child")
#: Strings that are special-point kinds or end reasons (or their prefixes): no module compares with them.
MESSAGES = ("fold", "bp", "section", "stability", "parameter bound", "max_points", "branch point")
KINDS = ("fold", "bp", "end", "section", "stability")
PREFIXES = ("reached junction", "step below", "rejoined", "closed loop", "crossing budget", "retraces")


def _strings(node):
    items = node.elts if isinstance(node, (ast.Tuple, ast.List, ast.Set)) else [node]
    return [n.value for n in items if isinstance(n, ast.Constant) and isinstance(n.value, str)]


def offences(source: str, name: str = "") -> list:
    """Where ``source`` reads a label's first letter or parses a reason or kind string."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant) and node.slice.value == 0:
            if ast.unparse(node.value).split(".")[-1] in LABEL_NAMES:
                out.append(f"{name}:{node.lineno}: {ast.unparse(node)} (a label's first letter)")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "startswith":
            if any(s.startswith(PREFIXES) for a in node.args for s in _strings(a)):
                out.append(f"{name}:{node.lineno}: {ast.unparse(node)} (a reason parsed by its prefix)")
        if isinstance(node, ast.Compare):
            told = [s for c in node.comparators for s in _strings(c)] + _strings(node.left)
            is_kind = ast.unparse(node.left).split(".")[-1] == "kind"  # a special point's (a Junction's is not one)
            if any(s in MESSAGES or s.startswith(PREFIXES) or (is_kind and s in KINDS) for s in told):
                out.append(f"{name}:{node.lineno}: {ast.unparse(node)} (a kind or reason compared as a string)")
    return out


def _modules():
    """The package's modules, in every subpackage but the grading's (``course``)."""
    paths = sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)
    return [p for p in paths if p.relative_to(SRC).parts[0] != "course"]


@pytest.mark.parametrize("path", _modules(), ids=lambda p: p.relative_to(SRC).as_posix())
def test_no_module_reads_first_letters_or_parses_messages(path):
    assert offences(path.read_text(), path.name) == []


def test_the_static_check_can_fail():
    old = """
def symmetry_of_label(label):
    return {"P": "both"}[label[0]]
def f(s, end, o):
    if end.startswith(("reached junction", "rejoined")) or o.kind in ("fold", "bp") or s.info["reason"] == "max_points":
        return 1
"""
    assert len(offences(old)) == 4


def test_families_carry_their_symmetry_mirrors_and_letter():
    assert [f.letter for f in FAMILY_KINDS] == ["P", "B", "F", "H", "G"]
    assert {lab for f in FAMILY_KINDS for lab in f.labels} == set(qg.gaits.ATLAS_FAMILIES)
    assert family_of("GP") is GALLOP and family_of("P2") is PRONKING and family_of("HE") is HIND_SPLIT
    assert (HIND_SPLIT.symmetry, HIND_SPLIT.mirrors) == ("front", ("H",))
    assert qg.symmetry.symmetry_of_label("FG") == "hind" and MIRRORS["G"] == ("H", "F", "LR")
    assert qg.atlas.junction_name(PRONKING, "BG") == "A" == qg.atlas.junction_name("PF", "BE")
    assert qg.atlas.junction_name("BG", "HE") == "B" and qg.atlas.junction_name(GALLOP, "GG") == ""
    with pytest.raises(ValueError, match="unknown gait label"):
        family_of("XX")


def test_a_gait_branch_stopped_at_a_junction_says_which():
    prob = GaitProblem(symmetry="both")
    u0 = prob.reduce(qg.find_pronking(1.0))
    targets = [qg.find_pronking(3.0), qg.find_pronking(1.5)]  # the branch meets the second one
    opts = qg.ContinuationOptions(step_max=0.1, p_max=2.0)
    br = qg.continuation(prob, u0, prob.forward_tangent(u0), opts, stop=gait_stop("both", targets))
    assert br.end.reason is GaitEnd.JUNCTION and br.end.junction == 1 and br.end_reason == "reached junction 1"
    assert abs(br.points[-1, 0] - 1.5) < 0.1
    free = qg.continuation(prob, u0, prob.forward_tangent(u0), opts, stop=gait_stop("both"))
    assert free.end.reason is EndReason.PARAMETER_BOUND and free.end.junction is None
    np.testing.assert_array_equal(free.points[: len(br.points)], br.points)


def test_the_engine_has_no_gait_speeds_and_gait_defaults_live_with_the_gait_problems():
    from quadgait.atlas.builder import default_options
    from quadgait.engine.core import ContinuationOptions
    from quadgait.gaits.problems import GAIT_SPEEDS, gait_options
    from test_continuation import Circle

    assert (ContinuationOptions().p_min, ContinuationOptions().p_max) == (-np.inf, np.inf)
    round_ = qg.continuation(Circle(), [1.0, 0.0], [0.0, 1.0], ContinuationOptions(step=0.1, max_points=80))
    assert round_.end.reason is EndReason.MAX_POINTS and round_.points[:, 0].min() < -0.99  # no bound on x
    assert (gait_options().p_min, gait_options().p_max) == GAIT_SPEEDS == (-0.5, 10.5)
    assert gait_options(p_min=0.0, step=0.1).p_min == 0.0  # a caller's options are kept
    assert (default_options(5.0).p_min, default_options(5.0).p_max) == (-0.5, 5.0)
    with pytest.raises(ValueError, match="p_max must be a number"):
        ContinuationOptions(p_max=np.nan)


def test_progress_is_an_optional_callback():
    from quadgait._progress import BranchProgress
    from quadgait.atlas.builder import default_options
    from quadgait.gaits.primaries import from_hopping

    calls = []
    opts = replace(default_options(1.0), p_min=0.0)
    branches, _, _ = from_hopping(qg.Params(), opts, progress=lambda label, n, p: calls.append((label, n, p)))
    assert [lab for lab, _, _ in calls if lab == "PF"] and {lab for lab, _, _ in calls} <= {"PF", "P2"}
    pf = [(n, p) for lab, n, p in calls if lab == "PF"]
    assert [n for n, _ in pf] == list(range(2, len(pf) + 2)) and pf[-1][1] <= 1.0
    quiet, _, _ = from_hopping(qg.Params(), opts)  # no progress: the same branches
    np.testing.assert_array_equal(quiet[0].points, branches[0].points)
    off = BranchProgress(False)
    assert off.tick("PF") is None and off("PF", 2, 0.1) is None and off.bar is None
