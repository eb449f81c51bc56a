"""Bounded work: the step and point budgets of a branch and of an atlas, and a time limit where one is asked for.

The budgets are counts, so an atlas that runs out of one does so at the same branch, with the same message,
whatever ``jobs`` is; without a time limit a result depends only on what was asked.
"""

from dataclasses import fields, replace

import pytest

import quadgait as qg
from quadgait.atlas.builder import AtlasBudget, AtlasBuilder, default_options
from quadgait.engine.errors import BudgetExceeded


def _options(**kw):
    return replace(default_options(), p_min=0.0, **kw)


def test_the_default_atlas_uses_less_than_a_tenth_of_each_budget():
    """The claim of the "Errors and limits" page: the defaults leave room for every body of the ranges."""
    builder = AtlasBuilder(qg.Params(), _options())
    builder.build(stability=False)
    budget = AtlasBudget()
    for f in fields(budget):
        assert 0 < 10 * builder.spent[f.name] < getattr(budget, f.name), (f.name, builder.spent)
    longest = max(t.branch.steps for t in builder.traced)
    assert 0 < 10 * longest < default_options().max_steps


def test_an_atlas_budget_runs_out_at_the_same_named_branch_whatever_jobs():
    tight = AtlasBudget(branches=5)  # the first three branches, then the switches at junction A
    messages = []
    for jobs in (1, 2):
        with pytest.raises(BudgetExceeded) as info:
            qg.build_atlas(budget=tight, jobs=jobs, locate_changes=False, admissibility=False)
        assert info.value.what == "branches"
        messages.append(str(info.value))
    assert messages[0] == messages[1]
    assert messages[0].startswith("build_atlas: the atlas's budget of branches ran out at the branch switched from")
    assert "AtlasBudget.branches = 5" in messages[0]
    with pytest.raises(BudgetExceeded, match=r"budget of points ran out at the first branches \(from hopping"):
        qg.build_atlas(budget=AtlasBudget(points=20), locate_changes=False, admissibility=False)


def test_a_branch_out_of_its_own_steps_is_named(monkeypatch):
    with pytest.raises(BudgetExceeded, match=r"^build_atlas: the first branches \(from hopping in place\): "):
        qg.build_atlas(options=_options(max_steps=10), locate_changes=False, admissibility=False)
    first = AtlasBuilder(qg.Params(), _options())
    first.first_branches()
    just = AtlasBudget(points=first.spent["points"] + 1)  # room for the first branches, not for a switch's
    with pytest.raises(BudgetExceeded, match=r"budget of points ran out at the branch switched from PF at apex speed"):
        qg.build_atlas(budget=just, locate_changes=False, admissibility=False)
    # a switched branch that ran out of its own steps (in a worker, or here) is named by where it was switched
    from quadgait.atlas import builder as atlas_builder

    monkeypatch.setattr(
        atlas_builder, "_run_switch", lambda args, progress=None: BudgetExceeded("it ran out", None, "steps")
    )
    with pytest.raises(
        BudgetExceeded, match=r"^build_atlas: the branch switched from PF at apex speed [0-9.]+ \(.*\): it ran out$"
    ):
        qg.build_atlas(locate_changes=False, admissibility=False)


def test_a_time_limit_is_kept_only_where_one_is_asked_for(monkeypatch):
    start = r"^build_atlas: the first branches \(from hopping in place\): the time limit \(0.01 s\) ran out"
    with pytest.raises(BudgetExceeded, match=start + r" \(on a branch, after \d+ points? and \d+ steps?") as info:
        qg.build_atlas(time_limit=0.01)
    assert info.value.what == "time"
    for bad in (0, -1.0, float("nan"), "1"):
        with pytest.raises(ValueError, match="time_limit"):
            qg.build_atlas(time_limit=bad)
    with pytest.raises(ValueError, match="budget must be an AtlasBudget"):
        qg.build_atlas(budget={"points": 10})
    with pytest.raises(ValueError, match=r"AtlasBudget.points must be an integer >= 1"):
        AtlasBudget(points=0)


def test_the_limits_page_states_the_budgets_the_code_has():
    from pathlib import Path

    page = (Path(__file__).parents[1] / "book" / "limits.md").read_text()
    b = AtlasBudget()

    def grouped(n):
        return f"{n:,}".replace(",", " ")

    assert f"{b.branches} branches, {grouped(b.points)} points, {grouped(b.steps)} steps" in page
    assert f"({default_options().max_points} in the atlas's" in page
    assert f"`max_steps` of {{class}}`~quadgait.ContinuationOptions` ({default_options().max_steps})" in page


def test_a_time_limit_that_runs_out_between_the_stages_says_where(monkeypatch):
    from quadgait.atlas import builder as atlas_builder
    from quadgait.engine import core

    real = atlas_builder.floquet_many

    def late(*args, **kw):  # the multipliers take so long that the limit has passed when they are done
        core._DEADLINE.set((0.0, core._DEADLINE.get()[1]))
        return real(*args, **kw)

    monkeypatch.setattr(atlas_builder, "floquet_many", late)
    with pytest.raises(BudgetExceeded, match=r"^build_atlas: the time limit \(600 s\) ran out \(locating folds\)$"):
        qg.build_atlas(time_limit=600, admissibility=False)
