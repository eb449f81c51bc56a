"""The gait atlas: every family from hopping in place, found automatically.

:func:`build_atlas` does, with no input but the parameters:

1. **Hopping in place** (closed form, :func:`quadgait.hopping_in_place` at
   apex height 1.2) is continued to lower apex heights inside the fully
   symmetric subspace until the apex reaches one leg length
   (:mod:`quadgait.gaits.primaries`). At each of its first two branch points a
   family of forward gaits branches off: pronking (``PF``) and a second
   pronking family (``P2``).
2. Both are continued in the sense of increasing apex speed up to
   ``max_speed``, recording their branch points.
3. **Switching and recursion**, level by level: at every simple branch point
   of a branch of the previous level the new branch is followed
   (:func:`quadgait.gaits.branching.switch`). At the **multiple point** on
   pronking (junction A, :mod:`quadgait.gaits.multiple`) the null space is
   analysed and every family through it is started there: bounding in both
   senses (``BG``, ``BE``) on the same level; on the next, both half-bound
   lines in both senses (``FG``, ``FE``, ``HG``, ``HE``, each ending where
   it meets bounding, at B to E) and the pace (``GP``). A symmetry-breaking
   switch is followed in one sense: the other is its image under the pair
   exchange that the switch breaks, the same family mirrored. A symmetric
   branch point off the first branches (two families of one symmetry
   crossing) is switched at last, when no level is left, unless a branch
   followed by then passes through it: then it is that crossing.
4. A new branch ends when it reaches a junction already known, comes back
   to a more symmetric family, leaves the speed range or uses up its point
   budget (:func:`quadgait.gaits.branching.gait_stop`); where its touchdowns cross
   the apex it goes on (:func:`quadgait.gaits.branching.gait_continuation`). The
   speed range starts at ``dx = 0`` on every body: the atlas holds forward
   gaits only, and a family that runs down to ``dx = 0`` ends there, at the
   bound (going on would spawn backward gaits at every crossing of
   ``dx = 0``). A switch at a junction
   that an earlier branch has reached, or whose branch reproduces an earlier
   one, is not repeated; every branch point not switched at is kept with
   the reason (``AtlasBuilder.skipped``).
5. Every point is **classified** (:func:`quadgait.classify`) and the branches
   are split into labelled families (the pace and ``P2`` under their own
   keys, :data:`quadgait.gaits.families.NEW_FAMILIES`), with every family's **mirror
   images** under the pair exchanges (``Atlas.mirrors``).

On a body that is not fore-aft balanced (``lb * kr != 1 - lb``,
:func:`quadgait.model.params.is_balanced`) there is no hopping in place and no
pronking: steps 1 and 2 are replaced by the symmetric branches carried over
from the balanced body with the same ``lb`` (continuation in ``kr`` at
fixed apex speed, :func:`quadgait.gaits.bodies.continue_parameter`), each
continued from ``dx = 0`` to ``max_speed``; steps 3 to 5 are the same.

6. Every point gets its **Floquet multipliers**. With ``locate_changes``
   (the default) the folds are located (:func:`quadgait.analysis.stability.locate_folds`),
   and every multiplier crossing the unit circle between two points is
   located (:func:`quadgait.analysis.stability.mark_changes`, ``Atlas.stability``). Both return new
   branches, which the atlas keeps: no branch is changed once continued.
   Each family's **admissibility** is measured (:mod:`quadgait.analysis.admissible`;
   ``build_atlas(admissibility=False)`` leaves it out).
7. Every **special point** of every branch gets its explanation
   (:mod:`quadgait.analysis.special`, ``Atlas.special``), and every one
   that is a gait is then **stored as a point** of its branch, in its place
   along it, with the junction a branch starts from first and the one it
   ends on last (:mod:`quadgait.atlas.through`): the families reach their
   junctions and fold tips. Again new branches.
8. With ``locate_changes``, at pronking's located period doubling the
   **period-two family** ``PFx2`` is switched onto and followed, with its
   multipliers, stability changes (stored as points of it too) and
   admissibility (:mod:`quadgait.atlas.period_two`, ``Atlas.period_two``);
   the doubling's explanation says so.

Every stored point was accepted by the corrector at ``max |R| <= 1e-10`` and
is checked again (``<= 1e-9``) when the atlas is assembled, mirror images
included. The file format is in :mod:`quadgait.atlas.storage`.

**Bounded work.** Each branch has its point and step budgets
(:class:`~quadgait.engine.core.ContinuationOptions` ``max_points``,
``max_steps``), and the atlas as a whole an :class:`AtlasBudget` of
branches, points and steps, counted over every branch followed (kept or
not) in a fixed order. A budget that runs out raises
:class:`~quadgait.engine.errors.BudgetExceeded` (a ``ContinuationError``)
naming the branch and the budget, whatever ``jobs`` is, so whether an atlas
can be built depends only on its parameters and options. A time limit
(``build_atlas(time_limit=...)``) is there only for a caller who asks.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import dataclass, fields, replace

import numpy as np

from .._checks import jobs as check_jobs
from .._checks import positive_float
from .._interrupt import ignore_in_worker
from .._progress import BranchProgress
from ..analysis.special import LOCATED, Skipped, explain
from ..analysis.stability import floquet_many, locate_folds, mark_changes
from ..engine.core import Branch, ContinuationOptions, Kind, SpecialPoint, check_deadline, deadline, deadline_now
from ..engine.errors import BudgetExceeded, ContinuationError
from ..gaits.branching import GaitEnd, JunctionKind, Switch, switch, switch_direction
from ..gaits.families import SPEED_BOUND, family_of
from ..gaits.multiple import analyse as analyse_multiple
from ..gaits.multiple import switches as multiple_switches
from ..gaits.primaries import SEED_FRACTIONS, from_balanced_body, from_hopping, reference_params
from ..gaits.problems import GaitKind, GaitProblem, gait_options
from ..gaits.symmetry import images, is_near, near_polyline, symmetry_of_label
from ..model.layout import DX
from ..model.params import as_params, is_balanced
from .core import SAME_POINT, Atlas, Junction, assemble, distinct_junctions, junction_name
from .period_two import follow_doublings
from .through import through_special_points

#: A multiple point whose reduced equations keep terms that symmetry forbids above this (relative) is not used.
FORBIDDEN = 1e-3
#: A symmetric branch point this close (in ``Z``) to another followed branch is where they cross.
CROSSING = 0.05
#: What :meth:`AtlasBuilder._skip_reason` says of a branch point to be switched at when no level is left.
DEFER = "deferred"
#: Why a switch is not kept whose new branch comes back onto the branch it left (no other branch crosses there).
OWN = "runs back onto the branch it left (no other branch crosses there)"
#: How the builder's :class:`~quadgait.engine.errors.BudgetExceeded` messages start, once they name the
#: branch (or the stage) at which a budget ran out.
NAMED = "build_atlas:"
#: The largest apex speed an atlas may reach (the default is 10; gaits there need a few hundred steps a stride).
MAX_SPEED = 50.0


@dataclass(frozen=True)
class AtlasBudget:
    """The work one atlas may do, counted over every branch followed, kept or not (module docstring).

    The default atlas uses less than a tenth of each (``tests/test_budgets.py`` checks it); a budget that runs
    out raises :class:`~quadgait.engine.errors.BudgetExceeded` naming the branch at which it did.
    """

    branches: int = 500  #: Branches followed (the first ones, and one per switch).
    points: int = 20_000  #: Points accepted on them.
    steps: int = 40_000  #: Predictor-corrector steps tried on them, the failed ones included.

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"AtlasBudget.{f.name} must be an integer >= 1, got {v!r}")


def default_options(max_speed: float = SPEED_BOUND) -> ContinuationOptions:
    """Continuation options used by the atlas (:func:`.problems.gait_options`; ``p``, the apex speed, up to
    ``max_speed``)."""
    return gait_options(step=0.05, step_max=0.25, max_points=500, p_max=max_speed)


@dataclass
class _Traced:
    """A continued branch and the symmetry subspace it was continued in."""

    branch: Branch
    symmetry: str
    start: np.ndarray | None = None  # the junction it starts from (stored as its first point when assembled)
    end: np.ndarray | None = None  # the junction it ends on (stored as its last)


@dataclass
class _Candidate:
    """A branch point of a traced branch at which to switch."""

    parent: _Traced
    point: SpecialPoint
    multiple: bool = False

    @property
    def parent_label(self) -> str:
        labels = self.parent.branch.labels
        return labels[min(self.point.index, len(labels) - 1)]


@dataclass
class _Task:
    """One branch to follow: a switch, its sense and the known junctions where the new branch ends."""

    switch: Switch
    sign: int
    targets: list
    candidate: _Candidate
    family: str = ""  # the key of a family found by how it is started (gaits.NEW_FAMILIES), not by its labels
    through_multiple: bool = False


def _run_switch(args, progress=None):
    """Follow one switch (picklable arguments, for the process pool); ``None`` if it finds no branch.

    A :class:`~quadgait.engine.errors.BudgetExceeded` is returned, not raised, so that the builder meets it in
    task order.
    """
    sw, params, opts, sign, targets, known, limit = args
    try:
        with deadline(*limit) if limit else nullcontext():
            return switch(sw, params, opts, sign=sign, targets=targets, progress=progress, known=known)
    except BudgetExceeded as exc:
        return exc
    except ContinuationError:
        return None


def _first_own_label(branch: Branch, symmetry: str) -> str:
    for lab in branch.labels:
        if symmetry_of_label(lab) == symmetry and lab != "PF":
            return lab
    return branch.labels[-1]


def _closest(z, candidates):
    best = min(candidates, key=lambda c: min(np.linalg.norm(w - c) for w in images(z)))
    return np.asarray(best, dtype=float)


class AtlasBuilder:
    """The atlas of one body, built level by level (module docstring); :meth:`build` runs it.

    Attributes
    ----------
    params : Params
    options : ContinuationOptions
    jobs : int
        Processes for the branches of one level.
    traced : list
        Every branch followed so far, with its symmetry; once built, the atlas's branches (new branches, with
        their folds located and their stability changes marked).
    junctions : list of Junction
    multiple : list of ndarray
        Multiple points found (where test functions of different kinds vanish together).
    reached : list of ndarray
        Known junctions that a branch has ended on.
    ends : list
        ``(start junction, end junction or None)`` of every switched branch.
    skipped : list of Skipped
        Every branch point not switched at, and every switch whose new branch was not kept, with the reason
        (:class:`~quadgait.analysis.special.Skipped`; :func:`quadgait.analysis.special.explain` lists them).
    """

    def __init__(
        self,
        params,
        options: ContinuationOptions,
        jobs: int = 1,
        progress: bool = False,
        reference=None,
        budget: AtlasBudget | None = None,
    ):
        if options.p_min < 0.0:  # forward gaits only (module docstring): refused, not changed behind the caller
            raise ValueError(
                f"an atlas holds forward gaits only: options.p_min must be at least 0, got {options.p_min:g}"
            )
        self.params = as_params(params)
        self.options = options
        self.jobs = jobs
        self.bar = BranchProgress(progress)  # the tqdm bars live here, in the builder; the algorithms get callbacks
        self.progress = self.bar if progress else None
        self.reference = reference
        self.traced: list[_Traced] = []
        self.junctions: list[Junction] = []
        self.multiple: list[np.ndarray] = []
        self.reached: list[np.ndarray] = []
        self.ends: list = []
        self.hopping = np.zeros((0, 22))
        self.hop = None  # the hopping-in-place branch (balanced bodies)
        self.hop_junctions: list = []  # (parent, family, z) where a family after pronking leaves hopping in place
        self.n_primaries = 0
        self.level_candidates: list[_Candidate] = []
        self.pending: list = []  # multiple points analysed, whose other branches the next level follows
        self.skipped: list = []  # (branch point, why it was not switched at, or why its switch was not kept)
        self.deferred: list[_Candidate] = []  # symmetric branch points off the first branches, switched last
        self.budget = budget or AtlasBudget()
        self.spent = dict.fromkeys(("branches", "points", "steps"), 0)  # what the branches followed used (AtlasBudget)

    def charge(self, branch: Branch | None, name: str) -> None:
        """Count ``branch`` (``None``: a switch that found none, one branch) against the :class:`AtlasBudget`;
        :class:`~quadgait.engine.errors.BudgetExceeded` naming it (``name``) if a budget ran out."""
        self.spent["branches"] += 1
        if branch is not None:
            self.spent["points"] += len(branch.points)
            self.spent["steps"] += branch.steps
        for what, used in self.spent.items():
            limit = getattr(self.budget, what)
            if used > limit:
                raise BudgetExceeded(
                    f"{NAMED} the atlas's budget of {what} ran out at {name} ({used} {what} used by the "
                    f"branches followed so far; AtlasBudget.{what} = {limit})",
                    None,
                    what,
                )

    # -- one level
    def candidates(self, level) -> list:
        """The branch points of this level's branches at which to switch (the module docstring's rules); the
        others are kept in ``skipped`` with the reason."""
        cands: list[_Candidate] = []
        for tr in level:
            bpl = tr.branch.of_kind(Kind.BP)
            for s in bpl:
                others = [o for o in bpl if o is not s and np.linalg.norm(o.z - s.z) < 1e-3]
                is_multiple = any(o.test != s.test for o in others)
                if is_multiple and not is_near(s.z, self.multiple, 1e-3):
                    self.multiple.append(s.z)
                why = self._skip_reason(s, tr, is_multiple, cands)
                if why == DEFER:
                    self.deferred.append(_Candidate(tr, s))
                elif why:
                    self.skipped.append(Skipped(s.z, why))
                else:
                    cands.append(_Candidate(tr, s, is_multiple))
        return cands

    def late_candidates(self) -> list:
        """The deferred symmetric branch points off the first branches, once no level is left: those where another
        followed branch of the same symmetry crosses are that crossing (both families are in the atlas); the others
        are switched at like any branch point."""
        cands: list[_Candidate] = []
        for c in self.deferred:
            s = c.point
            crossing = [
                t for t in self.traced if t is not c.parent and near_polyline(s.z, t.branch.points, CROSSING)
            ]  # fmt: skip
            why = f"where the followed branch of {crossing[0].branch.labels[0]} crosses" if crossing else ""
            why = why or self._skip_reason(s, c.parent, False, cands, defer=False)
            if why:
                self.skipped.append(Skipped(s.z, why))
            else:
                cands.append(c)
        self.deferred = []
        return cands

    def _skip_reason(self, s, tr, is_multiple, cands, defer: bool = True) -> str:
        test = s.test
        if is_multiple and test != "sym":
            return "the multiple point, analysed at its symmetric test"
        if not is_multiple and is_near(s.z, self.multiple, 1e-2):
            return "a poorly located echo of the multiple point"
        if s.du > LOCATED and not is_multiple:  # a multiple one is checked by its analysis
            return f"not a cleanly located simple branch point (|du| = {s.du:.1e})"
        if defer and test == "sym" and not any(tr is q for q in self.traced[: self.n_primaries]):
            return DEFER  # switched when no level is left, unless a branch followed by then crosses there
        if is_near(s.z, self.reached, 1e-3) or is_near(s.z, [j.z for j in self.junctions], SAME_POINT):
            return "a junction reached already"
        if is_near(s.z, [c.point.z for c in cands], SAME_POINT):
            return "the same point as another branch point of this level"
        return ""

    def tasks(self, cands) -> list:
        """The switches to follow from the candidates (symmetric ones in both senses)."""
        stops = [j.z for j in self.junctions] + self.multiple + [c.point.z for c in cands]
        tasks = []
        for c in cands:
            prob = GaitProblem(self.params, c.parent.symmetry)
            s = c.point
            t_old = prob.embed(c.parent.branch.tangents[s.index])
            sw = self._at_multiple(c, t_old) if c.multiple else None
            sw = sw or switch_direction(prob, s.z, t_old, s.test)
            targets = [z for z in stops if not is_near(z, [s.z], 1e-3)]
            for sign in (1, -1) if s.test == "sym" else (1,):
                tasks.append(_Task(sw, sign, targets, c))
        return tasks

    def _at_multiple(self, c: _Candidate, t_old):
        """The bounding switch at a multiple point of pronking's kind (:func:`quadgait.gaits.multiple.analyse`), its
        other branches kept for the next level; ``None`` (a switch in the symmetric block only) if it is not one."""
        try:
            mp = analyse_multiple(c.point.z, t_old, self.params)
        except ValueError:
            return None
        if mp.forbidden() > FORBIDDEN:
            return None  # too poorly located for its reduced equations
        self.pending.append((c, mp))
        return Switch(c.point.z, "both", mp.directions[0].vector, "sym")

    def through_multiple(self, cands) -> list:
        """The branches through the multiple points analysed on the last level, other than bounding: each
        half-bound line in both senses, the pace in one (the other arm is its mirror image, and the trot its
        image under ``S_H``). They end on this level's branch points (where the half-bounds meet bounding)."""
        stops = [j.z for j in self.junctions] + [x.point.z for x in cands]
        tasks = []
        for c, mp in self.pending:
            targets = [z for z in stops if not is_near(z, [c.point.z], 1e-3)]
            for d, sense, sw in multiple_switches(mp, skip=("bounding", "trot")):
                tasks.append(_Task(sw, sense, targets, c, "GP" if d.name == "pace" else "", True))
        self.pending = []
        return tasks

    def follow(self, tasks) -> list:
        """The new branch of every task (``None`` where a switch finds none), in parallel when ``jobs > 1``.

        Each is charged to the budget in task order (:meth:`charge`), so a budget runs out at the same branch
        whatever ``jobs`` is; a branch that ran out of its own budget is named
        (:class:`~quadgait.engine.errors.BudgetExceeded`).
        """
        known = [t.branch.points for t in self.traced]  # a new branch that retraces one of these stops at once
        args = [(t.switch, self.params, self.options, t.sign, t.targets, known, deadline_now()) for t in tasks]
        if self.jobs > 1 and len(tasks) > 1:
            with ProcessPoolExecutor(max_workers=self.jobs, initializer=ignore_in_worker) as ex:
                done = list(ex.map(_run_switch, args))
            runs = iter(done)
        else:
            runs = (_run_switch(a, self.bar.tick(t.candidate.parent_label)) for t, a in zip(tasks, args, strict=True))
        results = []
        for task, nb in zip(tasks, runs, strict=True):
            self.bar.done()
            c = task.candidate
            name = f"the branch switched from {c.parent_label} at apex speed {c.point.z[DX]:.6g} ({task.switch.test})"
            if isinstance(nb, BudgetExceeded):
                raise BudgetExceeded(f"{NAMED} {name}: {nb}", None, nb.what) from None
            self.charge(nb, name)
            results.append(nb)
        return results

    def record(self, task: _Task, nb: Branch | None):
        """Keep a new branch and its junctions, unless it retraces one found already; returns it traced or ``None``."""
        if nb is None or len(nb.points) < 2:
            self.skipped.append(
                Skipped(task.candidate.point.z, "the switch found no branch (no point could be corrected)")
            )
            return None
        s, sw = task.candidate.point, task.switch
        if task.family:
            nb = replace(nb, labels=[task.family] * len(nb.labels))
        target = _closest(nb.points[-1], task.targets) if nb.end.reason is GaitEnd.JUNCTION else None
        # the same branch again, from its other end (or mirrored): keep the first
        if target is not None and any(
            e is not None and is_near(target, [st], 1e-3) and is_near(s.z, [e], 1e-3) for st, e in self.ends
        ):
            self.skipped.append(Skipped(s.z, "switched: the new branch is one found already, from its other end"))
            return None
        hits = [t for t in self.traced if near_polyline(nb.points[min(2, len(nb.points) - 1)], t.branch.points)]
        if hits:
            own = any(t is task.candidate.parent for t in hits)
            self.skipped.append(
                Skipped(s.z, f"switched: the new branch {OWN if own else 'retraces one found already'}")
            )
            return None
        parent = task.candidate.parent_label
        child = _first_own_label(nb, sw.symmetry)
        start = (self._name_of(s.z) if task.through_multiple else "") or junction_name(parent, child)
        self.junctions.append(Junction(parent, child, JunctionKind.SWITCH, s.z.copy(), start))
        if target is not None:
            self.reached.append(target)
            last = nb.labels[-2] if len(nb.labels) > 1 else nb.labels[-1]
            host = self._host_label(target)
            # an end is named by the host's kind only ("BG" ending on "H*" elsewhere is not junction B), unless
            # the branch comes from the multiple point: it ends where its family meets bounding
            name = self._name_of(target) or junction_name(host if task.through_multiple else family_of(host), last)
            self.junctions.append(Junction(host, last, JunctionKind.END, target.copy(), name))
        self.ends.append((s.z, target))
        traced = _Traced(nb, sw.symmetry, s.z.copy(), target)
        self.traced.append(traced)
        return traced

    def _record_all(self, tasks, results) -> list:
        return [t for t in (self.record(task, nb) for task, nb in zip(tasks, results, strict=True)) if t]

    def _host_label(self, z) -> str:
        """The family on which the junction ``z`` lies (pronking for the multiple point)."""
        for j in self.junctions:
            if j.kind is JunctionKind.SWITCH and is_near(z, [j.z], SAME_POINT):
                return j.parent
        for c in self.level_candidates:
            if is_near(z, [c.point.z], SAME_POINT):
                return c.parent_label
        return "PF"

    def _name_of(self, z) -> str:
        for j in self.junctions:
            if j.name and is_near(z, [j.z], SAME_POINT):
                return j.name
        return ""

    # -- the whole atlas
    def build(self, stability: bool = True, locate_changes: bool = True, admissibility: bool = True) -> Atlas:
        """Build the atlas: the first branches, then switching level by level, then (if ``stability``) multipliers.

        With ``locate_changes`` the stability changes between points are
        located too (``Atlas.stability``); with ``admissibility`` (and
        ``stability``) each family's admissibility is measured
        (``Atlas.admissibility``, ``None`` without).
        """
        t_start = time.perf_counter()
        primaries = self.first_branches()
        starts = {b: z for _, b, z in self.hop_junctions}  # where a family after pronking leaves hopping in place
        self.traced = [_Traced(br, "both", starts.get(br.labels[0])) for br in primaries]
        self.n_primaries = len(primaries)
        level = list(self.traced)
        while level:
            self.level_candidates = self.candidates(level)
            extra = []
            if self.pending:  # first the branches through a multiple point, which end on this level's junctions
                tasks = self.through_multiple(self.level_candidates)
                extra = self._record_all(tasks, self.follow(tasks))
                self.level_candidates = self.candidates(level)
            tasks = self.tasks(self.level_candidates)
            level = extra + self._record_all(tasks, self.follow(tasks))
            if not level and self.deferred:
                self.level_candidates = self.late_candidates()
                tasks = self.tasks(self.level_candidates)
                level = self._record_all(tasks, self.follow(tasks))
        self.bar.done()
        atlas = self._assemble(stability, locate_changes, admissibility)
        return replace(atlas, seconds=time.perf_counter() - t_start)

    def first_branches(self) -> list:
        """The first branches (from hopping in place, or carried over from the balanced body), charged to the
        budget; a branch among them that ran out of its own budget is named
        (:class:`~quadgait.engine.errors.BudgetExceeded`)."""
        p = self.params
        where = (
            "the first branches (from hopping in place)"
            if is_balanced(p)
            else (f"the first branches (carried over from the balanced body, kr = {reference_params(p).kr:.6g})")
        )
        try:
            if is_balanced(p):
                primaries, self.hop, extra = from_hopping(p, self.options, progress=self.progress)
                self.hopping = self.hop.points.copy()
                self.junctions += [Junction(a, b, JunctionKind.SWITCH, z, "") for a, b, z in extra]
                self.hop_junctions = extra
            else:
                ref = self.reference or AtlasBuilder(reference_params(p), self.options, budget=self.budget).build(
                    stability=False
                )
                primaries = from_balanced_body(p, self.options, ref, progress=self.progress)
        except BudgetExceeded as exc:
            if str(exc).startswith(NAMED):  # the reference atlas's own, named already
                raise
            raise BudgetExceeded(f"{NAMED} {where}: {exc}", None, exc.what) from None
        for i, br in enumerate([*([self.hop] if self.hop is not None else []), *primaries]):
            self.charge(br, f"{where}, branch {i + 1} ({br.labels[0]})")
        return primaries

    def _assemble(self, stability: bool, locate_changes: bool = True, admissibility: bool = True) -> Atlas:
        p = self.params
        junctions = distinct_junctions(self.junctions, SAME_POINT)
        kept = [t.branch.data for t in self.traced]  # the Jacobians kept at every point (GaitProblem.point_data) ...
        for t in self.traced:  # ... are used here, then freed: each traced branch becomes a new one, without them
            t.branch = replace(t.branch, data=None)
        if not stability:  # a reference body, used only for its branches
            return assemble([t.branch for t in self.traced], self.hopping, junctions, p)
        check_deadline("before the multipliers")
        mults = [floquet_many(t.branch.points, p, J) for t, J in zip(self.traced, kept, strict=True)]
        if locate_changes:  # the branches with their folds located and their stability changes marked: new ones
            for t in self.traced:
                check_deadline("locating folds")
                t.branch = locate_folds(t.branch, p, t.symmetry)[0]
            for t, m in zip(self.traced, mults, strict=True):
                check_deadline("locating stability changes")
                t.branch = mark_changes(t.branch, p, t.symmetry, m)[0]
        hop = [self.hop] if self.hop is not None else []
        a = self.multiple[0] if self.multiple else None
        special = explain([t.branch for t in self.traced], junctions, a, hop, self.skipped, p)
        mults, special = self._through(mults, special)
        branches = [t.branch for t in self.traced]
        changes = [sp.detail for br in branches for sp in br.special_points if sp.kind is GaitKind.STABILITY]
        located = [c for c in changes if not c.reason]  # the branches' own records, at the points they are stored
        two = follow_doublings(p, located, self.options.p_max, admissibility) if locate_changes else None
        return assemble(
            branches,
            self.hopping,
            junctions,
            p,
            mults,
            stability=located,
            unlocated=[c for c in changes if c.reason],
            special=_followed(special, two),
            measure_admissibility=admissibility,
            period_two=two,
        )

    def _through(self, mults, special):
        """Every traced branch made the branch through its special points (:mod:`quadgait.atlas.through`); returns
        the multipliers of their points and ``special`` with the stability changes stored at a branch point
        there."""
        check_deadline("storing the special points")
        p, bounds = self.params, (self.options.p_min, self.options.p_max)
        through = [
            through_special_points(t.branch, p, t.symmetry, m, t.start, t.end, bounds)
            for t, m in zip(self.traced, mults, strict=True)
        ]
        for t, (br, _, _) in zip(self.traced, through, strict=True):
            t.branch = br
        moved = {old.tobytes(): new for _, _, pairs in through for old, new in pairs}
        special = [replace(s, z=moved[s.z.tobytes()]) if s.z.tobytes() in moved else s for s in special]
        return [m for _, m, _ in through], special


def _followed(special, two) -> list:
    """``special`` with the period doublings switched at (:func:`quadgait.atlas.period_two.follow_doublings`)
    saying so: their period-two family is in the atlas."""
    if not two or not two["period_two"]:
        return list(special)
    starts = {key: pts[0][:22] for key, pts in two["period_two"].items()}
    out = []
    for s in special:
        key = next(
            (k for k, z in starts.items() if s.kind == GaitKind.STABILITY and np.allclose(s.z, z, 0, 1e-12)), None
        )
        note = f"a multiplier through -1: the period-two family {key} branches off, followed (Atlas.period_two)"
        out.append(replace(s, note=note) if key else s)
    return out


def _atlas_options(max_speed, options) -> ContinuationOptions:
    """The options of :func:`build_atlas` from its ``max_speed`` or ``options`` (checked: at most one given)."""
    if options is not None and max_speed is not None:
        raise ValueError("give max_speed or options, not both (the largest apex speed is options.p_max)")
    if options is not None and not isinstance(options, ContinuationOptions):
        raise ValueError(f"options must be a ContinuationOptions, got {type(options).__name__}")
    if max_speed is not None and not positive_float("max_speed", max_speed) <= MAX_SPEED:
        raise ValueError(f"max_speed must be at most {MAX_SPEED:g} (apex speed in sqrt(g l0)), got {max_speed!r}")
    return options or replace(default_options(SPEED_BOUND if max_speed is None else float(max_speed)), p_min=0.0)


def build_atlas(
    params=None,
    max_speed: float | None = None,
    options: ContinuationOptions | None = None,
    jobs: int = 1,
    progress: bool = False,
    reference: Atlas | None = None,
    locate_changes: bool = True,
    admissibility: bool = True,
    budget: AtlasBudget | None = None,
    time_limit: float | None = None,
) -> Atlas:
    """Build the atlas of gait families from hopping in place (module docstring).

    Parameters
    ----------
    params : Params, optional
    max_speed : float, optional
        Upper bound of the apex speed (default :data:`quadgait.gaits.families.SPEED_BOUND`, at most :data:`MAX_SPEED`).
        Give either this or ``options``, not both.
    options : ContinuationOptions, optional
        Defaults to :func:`quadgait.atlas.builder.default_options` with ``p_min = 0`` (``options.p_max`` is the
        largest apex speed). An atlas holds forward gaits only: options with ``p_min < 0`` are refused.
    jobs : int
        Branches of one level are followed in parallel processes when > 1
        (at most 32); the result is identical to ``jobs = 1``.
    progress : bool
        Show a tqdm bar per branch.
    reference : Atlas, optional
        For a body that is not balanced: the atlas of the balanced body with
        the same ``lb`` (:func:`quadgait.model.params.balanced_kr`), whose gaits
        seed this one; built if not given (:func:`quadgait.cached_atlas`
        passes the cached one).
    locate_changes : bool
        Locate where a multiplier crosses the unit circle between points
        (``Atlas.stability``, ``Atlas.unlocated``). Without, the
        atlas has the multipliers of its points only (a body map needs no
        more) and is built about a fifth faster.
    admissibility : bool
        Measure each family's admissibility (``Atlas.admissibility``,
        :mod:`quadgait.analysis.admissible`; about a second for the default atlas).
        Without, it is ``None`` (a body map needs none).
    budget : AtlasBudget, optional
        The branches, points and steps the atlas may use (default :class:`AtlasBudget`); each branch has its
        own budgets in ``options`` (``max_points``, ``max_steps``).
    time_limit : float, optional
        Seconds the continuation may take (default: no limit, so that the result depends only on the
        arguments). The limit is checked at every continuation step and between the stages of the build.

    Returns
    -------
    Atlas

    Raises
    ------
    quadgait.engine.errors.BudgetExceeded
        If a budget or the time limit runs out, naming the branch and the budget (a ``ContinuationError``).
    quadgait.engine.errors.ContinuationError
        If the atlas cannot be built, saying why.
    """
    p = as_params(params)
    opts = _atlas_options(max_speed, options)
    jobs = check_jobs(jobs)
    if reference is not None and reference.params != reference_params(p):
        raise ValueError(f"reference must be the atlas of the balanced body with lb = {p.lb:g}, got {reference.params}")
    if budget is not None and not isinstance(budget, AtlasBudget):
        raise ValueError(f"budget must be an AtlasBudget, got {type(budget).__name__}")
    if time_limit is not None:
        time_limit = positive_float("time_limit", time_limit)
    builder = AtlasBuilder(p, opts, jobs, progress, reference, budget)
    at = None if time_limit is None else time.monotonic() + time_limit
    try:
        with deadline(at, f"the time limit ({time_limit:g} s)" if at is not None else ""):
            return builder.build(locate_changes=bool(locate_changes), admissibility=bool(admissibility))
    except BudgetExceeded as exc:  # one raised outside any branch (a stage of the build): said as the builder's
        if str(exc).startswith(NAMED):
            raise
        raise BudgetExceeded(f"{NAMED} {exc}", None, exc.what) from None


__all__ = [
    "LOCATED",
    "MAX_SPEED",
    "SAME_POINT",
    "SEED_FRACTIONS",
    "AtlasBudget",
    "AtlasBuilder",
    "build_atlas",
    "default_options",
]
