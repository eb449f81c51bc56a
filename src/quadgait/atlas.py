"""The gait atlas: every family from hopping in place, found automatically.

:func:`build_atlas` does, with no input but the parameters:

1. **Hopping in place** (closed form, :func:`quadgait.hopping_in_place` at
   apex height 1.2) is continued to lower apex heights inside the fully
   symmetric subspace until the first branch point; there forward pronking
   branches off.
2. **Pronking** (``PF``) is continued in the sense of increasing apex speed
   up to ``max_speed``, recording its branch points.
3. **Switching and recursion**, level by level: at every simple branch point
   of a branch of the previous level the new branch is followed
   (:func:`quadgait.branching.switch`). At the multiple point on pronking
   only the symmetric (bounding) direction is taken, in both senses
   (``BG`` and ``BE``); see :mod:`quadgait.branching`. A symmetry-breaking
   switch is followed in one sense: the other is its image under the pair
   exchange that the switch breaks (for a half-bound, the left/right
   mirror), the same family.
4. A new branch ends when it reaches a junction already known (for example
   the half-bounds, which run from a bounding branch back to the multiple
   point on pronking), comes back to a more symmetric family, leaves the
   speed range or uses up its point budget. A switch at a junction that an
   earlier branch has reached, or whose branch reproduces an earlier one, is
   not repeated.
5. Every point is **classified** (:func:`quadgait.classify`) and the branches
   are split into the nine labelled families.

On a body that is not fore-aft balanced (``lb * kr != 1 - lb``,
:func:`quadgait.morphology.is_balanced`) there is no hopping in place and no
pronking: steps 1 and 2 are replaced by the symmetric branches carried over
from the balanced body with the same ``lb`` (continuation in ``kr`` at
fixed apex speed, :func:`quadgait.morphology.continue_parameter`), each
continued from ``dx = 0`` to ``max_speed``; steps 3 to 5 are the same.

6. Every point gets its **Floquet multipliers**; where one crosses the unit
   circle between two points of a branch, the change is located on the
   branch (:func:`quadgait.stability.locate_change`) and added to the
   branch's special points (kind ``"stability"``) and to
   :attr:`Atlas.stability`.

Every stored point was accepted by the corrector at ``max |R| <= 1e-10`` and
is checked again (``<= 1e-9``) when the atlas is assembled.

File format (``.npz``, no pickle): one float array ``(n, 22)`` per family
label, points in branch order (``segments_<label>`` gives the ``[start,
stop)`` rows of each branch piece); ``hopping`` (the hopping-in-place
points); ``junction_labels`` ``(m, 2)`` strings (parent, child);
``junction_names`` ``(m,)`` (the paper's letters A to G where they apply);
``junction_kinds`` ``(m,)`` (``"switch"``: a new family branches off;
``"end"``: a family ends on a known junction); ``junction_z`` ``(m, 22)``;
``params`` (the seven parameters in :class:`quadgait.Params` order);
``version``; ``<label>_multipliers`` ``(n, 12)`` complex, the Floquet
multipliers of every point (:mod:`quadgait.stability`); ``stability_labels``,
``stability_kinds`` (``"+1"``, ``"-1"``, ``"complex"``), ``stability_z``
``(k, 22)`` and ``stability_mu`` ``(k,)``: the located stability changes.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from ._files import atomic_savez, cache_dir, load_npz
from ._version import __version__
from .branching import (
    GaitProblem,
    canonical,
    images,
    polyline_distance,
    switch,
    switch_direction,
    symmetry_of_label,
)
from .continuation import Branch, ContinuationOptions, SpecialPoint, continuation
from .gaits import FAMILIES, classify
from .morphology import balanced_kr, is_balanced
from .params import Params, as_params
from .seeds import hopping_in_place
from .stride import residual

#: The junctions of the seed paper, apex speeds read off its figures (rounded).
PAPER_JUNCTIONS = {
    "A": ("PF", "BG/BE", 4.4),
    "B": ("BG", "HG", 4.6),
    "C": ("BE", "HE", 6.1),
    "D": ("BG", "FG", 5.7),
    "E": ("BE", "FE", 4.8),
    "F": ("FG", "GG", 6.0),
    "G": ("HE", "GE", 6.2),
}
_NAMES = {("P", "B"): "A", ("BG", "H"): "B", ("BE", "H"): "C", ("BG", "F"): "D", ("BE", "F"): "E"}
_NAMES.update({("F", "G"): "F", ("H", "G"): "G"})
#: Tolerance (in ``Z``) under which two junctions are the same point.
SAME_POINT = 1e-4
#: Branch points located less precisely than this (near the multiple point) are not switched.
LOCATED = 1e-5
_VERSION_KEY = "version"
#: Modules whose code decides the atlas's contents; a change in any of them invalidates a cached atlas.
_SOURCES = ("atlas.py", "branching.py", "continuation.py", "solve.py", "stride.py", "dynamics.py", "_generated.py")
_SOURCES += ("stability.py", "gaits.py", "seeds.py", "params.py", "morphology.py")


def build_id() -> str:
    """Package version plus a short hash of the code that builds the atlas (stored as the file's ``version``)."""
    import hashlib

    h = hashlib.sha256()
    for name in _SOURCES:
        h.update((Path(__file__).parent / name).read_bytes())
    return f"{__version__}+{h.hexdigest()[:12]}"


def default_options(max_speed: float = 10.0) -> ContinuationOptions:
    """Continuation options used by the atlas."""
    return ContinuationOptions(step=0.05, step_max=0.25, max_points=500, speed_max=max_speed)


@dataclass
class Junction:
    """A point where two families meet."""

    parent: str
    child: str
    kind: str
    z: np.ndarray
    name: str = ""


@dataclass
class StabilityChange:
    """A multiplier crossing the unit circle on a family (located on its branch).

    ``kind``: ``"+1"`` (a real multiplier through +1, as at a branch point
    or a fold), ``"-1"`` (period doubling) or ``"complex"`` (a complex pair,
    torus); ``label``: the family on the side of the point before it along
    the branch; ``z``: the gait there; ``mu``: the crossing multiplier.
    """

    label: str
    kind: str
    z: np.ndarray
    mu: complex

    @property
    def dx(self) -> float:
        return float(self.z[0])


@dataclass
class Atlas:
    """All gait families and their junctions (see the module docstring for the file format).

    Attributes
    ----------
    families : dict
        ``label -> ndarray (n, 22)``, for the labels of :data:`quadgait.gaits.FAMILIES` found.
    segments : dict
        ``label -> ndarray (k, 2)``: row ranges of each branch piece in ``families[label]``.
    hopping : ndarray (n, 22)
        Hopping-in-place points from apex height 1.2 down to where pronking branches off.
    junctions : list of Junction
    params : Params
    version : str
    branches : list of Branch
        The continued branches (not saved to file).
    seconds : float
        Time to build (not saved).
    multipliers : dict
        ``label -> ndarray (n, 12) complex``: Floquet multipliers of every
        point (:func:`quadgait.stability.floquet`), sorted by modulus.
    stability : list of StabilityChange
        Where a multiplier crosses the unit circle, located on the branches
        (also in the branches' special points, kind ``"stability"``).
    """

    families: dict
    segments: dict
    hopping: np.ndarray
    junctions: list
    params: Params
    version: str = __version__
    branches: list = field(default_factory=list)
    seconds: float = 0.0
    multipliers: dict = field(default_factory=dict)
    stability: list = field(default_factory=list)

    def stable(self, label: str) -> np.ndarray:
        """Stability flag (bool, one per point) of a family, from its Floquet multipliers."""
        from .stability import is_stable

        return np.array([is_stable(m) for m in self.multipliers[label]], dtype=bool)

    def largest_multiplier(self, label: str) -> np.ndarray:
        """Largest non-trivial multiplier modulus per point of a family."""
        from .stability import nontrivial

        return np.array([np.abs(nontrivial(m)).max() for m in self.multipliers[label]])

    @property
    def junction_labels(self) -> np.ndarray:
        return np.array([[j.parent, j.child] for j in self.junctions], dtype=str).reshape(-1, 2)

    @property
    def junction_z(self) -> np.ndarray:
        return np.array([j.z for j in self.junctions], dtype=float).reshape(-1, 22)

    def point(self, label: str, dx: float | None = None) -> np.ndarray:
        """The gait of family ``label`` whose apex speed is closest to ``dx`` (default: the family's median speed)."""
        from .gaits import check_label

        check_label(label)
        if label not in self.families:
            raise ValueError(f"family {label!r} is not in this atlas (it has {', '.join(self.families)})")
        pts = self.families[label]
        target = np.median(pts[:, 0]) if dx is None else dx
        return pts[int(np.argmin(np.abs(pts[:, 0] - target)))].copy()

    def n_points(self) -> int:
        return sum(len(v) for v in self.families.values())

    def summary(self) -> str:
        """A printable summary: families with point counts and speed ranges, then the junction table."""
        lines = [f"quadgait atlas ({self.version}), {self.n_points()} points, {self.params}"]
        lines.append(f"{'family':<7}{'points':>7}{'dx min':>9}{'dx max':>9}{'stable':>8}{'min |mu|max':>13}")
        for lab in FAMILIES:
            if lab in self.families:
                pts = self.families[lab]
                stab = (
                    f"{int(self.stable(lab).sum()):>8}{self.largest_multiplier(lab).min():>13.3f}"
                    if self.multipliers
                    else ""
                )
                lines.append(f"{lab:<7}{len(pts):>7}{pts[:, 0].min():>9.3f}{pts[:, 0].max():>9.3f}{stab}")
            else:
                lines.append(f"{lab:<7}{0:>7}{'-':>9}{'-':>9}")
        lines.append("")
        lines.append(f"{'junction':<9}{'kind':<8}{'families':<12}{'dx':>9}{'dphi':>9}{'paper dx':>10}")
        default = self.params == Params()  # the paper's speeds are for the default body only
        for j in self.junctions:
            paper = f"{PAPER_JUNCTIONS[j.name][2]:.1f}" if default and j.name in PAPER_JUNCTIONS else ""
            fam = f"{j.parent}-{j.child}"
            lines.append(f"{j.name or '-':<9}{j.kind:<8}{fam:<12}{j.z[0]:>9.4f}{j.z[4]:>9.4f}{paper:>10}")
        return "\n".join(lines)


# --------------------------------------------------------------------------- building


def _first_own_label(branch: Branch, symmetry: str) -> str:
    for lab in branch.labels:
        if symmetry_of_label(lab) == symmetry and lab != "PF":
            return lab
    return branch.labels[-1]


def _label_at(branch: Branch, index: int) -> str:
    return branch.labels[min(index, len(branch.labels) - 1)]


def _near(z, points, tol=SAME_POINT) -> bool:
    return any(np.linalg.norm(w - p) < tol for p in points for w in images(z))


def _run_switch(task):
    """Worker: follow one switch (picklable arguments, for the process pool)."""
    sw, params, opts, sign, targets = task
    return switch(sw, params, opts, sign=sign, targets=targets)


def build_atlas(
    params=None, max_speed: float = 10.0, options=None, jobs: int = 1, progress: bool = False, _stability: bool = True
) -> Atlas:
    """Build the atlas of gait families from hopping in place (module docstring).

    Parameters
    ----------
    params : Params, optional
    max_speed : float
        Upper bound of the apex speed (default 10).
    options : ContinuationOptions, optional
        Defaults to :func:`default_options`.
    jobs : int
        Branches of one level are followed in parallel processes when > 1;
        the result is identical to ``jobs = 1``.
    progress : bool
        Show a tqdm bar per branch.

    Returns
    -------
    Atlas
    """
    p = as_params(params)
    if not (isinstance(max_speed, (int, float)) and np.isfinite(max_speed) and max_speed > 0):
        raise ValueError(f"max_speed must be a positive number, got {max_speed!r}")
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    opts = options or default_options(max_speed)
    t_start = time.perf_counter()
    bar = _Progress(progress)

    if is_balanced(p):
        hop, pf = _from_hopping(p, opts, bar)
        primaries, hop_points = [pf], hop.points.copy()
    else:
        opts = replace(opts, speed_min=max(opts.speed_min, 0.0))  # forward gaits only (see _from_balanced_body)
        primaries, hop_points = _from_balanced_body(p, max_speed, opts, bar)
        if not primaries:
            raise RuntimeError(
                f"no gait of the balanced body (kr = {balanced_kr(p.lb):.6g}) could be continued to kr = {p.kr:g}"
            )
    branches = list(primaries)
    symmetries = ["both"] * len(primaries)  # the subspace each branch was continued in
    junctions: list[Junction] = []
    multiple: list[np.ndarray] = []
    reached: list[np.ndarray] = []
    level = [(br, "both") for br in primaries]
    ends: list = []  # (start junction, end junction or None) of every switched branch
    while level:
        # the switches of this level: (parent branch, its symmetry, branch point)
        cands = []
        for br, symmetry in level:
            bpl = br.of_kind("bp")
            for s in bpl:
                others = [o for o in bpl if o is not s and np.linalg.norm(o.z - s.z) < 1e-3]
                is_multiple = any(o.info["test"] != s.info["test"] for o in others)
                if is_multiple and not _near(s.z, multiple, 1e-3):
                    multiple.append(s.z)
                if is_multiple and s.info["test"] != "sym":
                    continue  # the multiple point: only the symmetric direction is taken
                if not is_multiple and _near(s.z, multiple, 1e-2):
                    continue  # a poorly located echo of the multiple point
                if s.info["du"] > LOCATED:
                    continue  # not a cleanly located simple branch point
                if s.info["test"] == "sym" and not any(br is q for q in primaries):
                    continue  # a symmetric crossing off pronking is a return to a parent family
                if _near(s.z, reached, 1e-3) or _near(s.z, [j.z for j in junctions], SAME_POINT):
                    continue  # reached already, or found twice
                if _near(s.z, [c[2].z for c in cands], SAME_POINT):
                    continue
                cands.append((br, symmetry, s))
        if not cands:
            break
        tasks, metas = [], []
        stops = [j.z for j in junctions] + multiple + [c[2].z for c in cands]
        for br, symmetry, s in cands:
            prob = GaitProblem(p, symmetry)
            sw = switch_direction(prob, s.z, prob.embed(br.tangents[s.index]), s.info["test"])
            targets = [z for z in stops if not _near(z, [s.z], 1e-3)]
            for sign in (1, -1) if s.info["test"] == "sym" else (1,):
                tasks.append((sw, p, opts, sign, targets))
                metas.append((br, s, sw))
        if jobs > 1 and len(tasks) > 1:
            with ProcessPoolExecutor(max_workers=jobs) as ex:
                results = list(ex.map(_run_switch, tasks))
        else:
            results = []
            for task, (br, s, _) in zip(tasks, metas, strict=True):
                tick = bar.tick(_label_at(br, s.index))
                results.append(switch(task[0], task[1], task[2], sign=task[3], targets=task[4], progress=tick))
                bar.done()
        next_level = []
        for (br, s, sw), nb, task in zip(metas, results, tasks, strict=True):
            if nb is None or len(nb.points) < 2:
                continue
            end = nb.of_kind("end")[0]
            reason = end.info.get("reason") or ""
            target = _closest(nb.points[-1], task[4]) if reason.startswith("reached junction") else None
            # the same branch again, from its other end (or mirrored): keep the first
            if target is not None and any(
                e is not None and _near(target, [st], 1e-3) and _near(s.z, [e], 1e-3) for st, e in ends
            ):
                continue
            if any(_on_branch(nb.points[min(2, len(nb.points) - 1)], b) for b in branches):
                continue  # it retraces a branch found already (reached through another of its junctions)
            parent = _label_at(br, s.index)
            child = _first_own_label(nb, sw.symmetry)
            name = _NAMES.get((parent, child[0])) or _NAMES.get((parent[0], child[0]), "")
            junctions.append(Junction(parent, child, "switch", s.z.copy(), name))
            if target is not None:
                reached.append(target)
                last = nb.labels[-2] if len(nb.labels) > 1 else nb.labels[-1]
                host = _host_label(target, junctions, cands)
                name_end = _name_of(target, junctions) or _NAMES.get((host[0], last[0]), "")
                junctions.append(Junction(host, last, "end", target.copy(), name_end))
            ends.append((s.z, target))
            branches.append(nb)
            symmetries.append(sw.symmetry)
            next_level.append((nb, sw.symmetry))
        level = next_level
    bar.close()
    junctions = _distinct(junctions)

    if not _stability:  # a reference body, used only for its branches
        families, segments = _split_families(branches)
        return Atlas(families, segments, hop_points, junctions, p, build_id(), branches)
    from .stability import floquet

    mults = [np.array([floquet(z, p) for z in br.points]) for br in branches]
    families, segments, multipliers = _split_families(branches, mults)
    atlas = Atlas(families, segments, hop_points, junctions, p, build_id(), branches, multipliers=multipliers)
    _check_points(atlas)
    atlas.stability = _stability_changes(branches, symmetries, mults, p)
    atlas.seconds = time.perf_counter() - t_start
    return atlas


def _stability_changes(branches, symmetries, mults, p) -> list:
    """Locate the stability changes of every branch, add them to its special points, and list them."""
    from .stability import stability_changes

    found = []
    for br, symmetry, m in zip(branches, symmetries, mults, strict=True):
        prob = GaitProblem(p, symmetry)
        for c in stability_changes(br.points, m, params=p, symmetry=symmetry):
            label = br.labels[c["index"]]
            info = {"change": c["kind"], "mu": c["mu"], "dx": c["dx"], "located": c["located"], "label": label}
            br.special_points.append(SpecialPoint("stability", c["index"], prob.reduce(c["z"]), c["z"], info))
            found.append(StabilityChange(label, c["kind"], c["z"].copy(), complex(c["mu"])))
        br.special_points.sort(key=lambda sp: (sp.index, sp.kind == "end"))
    return found


def _from_hopping(p, opts, bar):
    """Steps 1 and 2 on a balanced body: hopping in place down to its first branch point, then pronking."""
    sym = GaitProblem(p, "both")
    z_hop = hopping_in_place(1.2, p)
    up = np.zeros(sym.B.shape[1])
    up[1] = 1.0
    hop_opts = ContinuationOptions(step=0.02, step_max=0.05, max_points=200, stop_at_bp=True)
    hop = continuation(sym, sym.reduce(z_hop), -up, hop_opts)
    bps = hop.of_kind("bp")
    if not bps:
        raise RuntimeError("no branch point on hopping in place between apex height 1.2 and 1: no pronking found")
    bp0 = bps[0]
    sw0 = switch_direction(sym, bp0.z, sym.embed(hop.tangents[bp0.index]), bp0.info["test"])
    pf = switch(sw0, p, opts, sign=1 if sw0.direction[0] > 0 else -1, progress=bar.tick("PF"))
    if pf is None:
        raise RuntimeError("could not switch from hopping in place onto pronking")
    pf = _prepend(pf, bp0, sym)  # pronking starts where it leaves hopping in place, at dx = 0
    bar.done()
    return hop, pf


#: Where along each symmetric family of the balanced body (fractions of its points) seeds are taken.
SEED_FRACTIONS = (0.1, 0.3, 0.5, 0.7, 0.9)


def _from_balanced_body(p, max_speed, opts, bar):
    """The symmetric branches of an unbalanced body, carried over from the balanced body with the same ``lb``.

    The atlas of the balanced body (``kr = (1 - lb) / lb``) is built; points
    of its pronking and bounding families (:data:`SEED_FRACTIONS`) are
    continued in ``kr`` at fixed apex speed to the target body
    (:func:`quadgait.morphology.continue_parameter`); each one that arrives
    and is not on a branch found already is continued in apex speed both
    ways, from ``dx = 0`` to ``max_speed``. Returns the branches and an empty
    hopping array (an unbalanced body pitches: it has no hopping in place).
    """
    from .morphology import continue_parameter

    ref = build_atlas(replace(p, kr=balanced_kr(p.lb)), max_speed, opts, _stability=False)
    found: list[Branch] = []
    for lab in ("PF", "BG", "BE"):
        pts = ref.families.get(lab)
        if pts is None:
            continue
        for frac in SEED_FRACTIONS:
            z0 = pts[int(round(frac * (len(pts) - 1)))]
            z, _ = continue_parameter(z0, ref.params, "kr", p.kr, "both")
            if z is None or any(_on_branch(z, br) for br in found):
                continue
            found.append(_both_ways(p, z, opts, bar))
    return found, np.zeros((0, 22))


def _on_branch(z, br: Branch, radius: float = 0.05) -> bool:
    """Whether ``z`` (or an image under the pair exchanges) lies within ``radius`` of the polyline of ``br``."""
    pts = canonical(br.points)
    return any(polyline_distance(w, pts) < radius for w in images(z))


def _both_ways(p, z, opts, bar) -> Branch:
    """The branch of symmetric gaits through ``z``, continued down and up in apex speed, as one branch."""
    prob = GaitProblem(p, "both")
    u = prob.reduce(z)
    t = prob.forward_tangent(u)
    down = continuation(prob, u, -t, opts, progress=bar.tick(classify(z)))
    bar.done()
    up = continuation(prob, u, t, opts, progress=bar.tick(classify(z)))  # a continuation starts afresh (reset)
    bar.done()
    return _join(down, up)


def _join(down: Branch, up: Branch) -> Branch:
    """One branch from ``down`` (reversed) and ``up``, which start at the same point."""
    n = len(down.points)
    rev = [type(s)(s.kind, n - 2 - s.index, s.u, s.z, s.info) for s in down.special_points if s.kind != "end"]
    fwd = [type(s)(s.kind, s.index + n - 1, s.u, s.z, s.info) for s in up.special_points]
    start = SpecialPoint("end", 0, down.coords[-1].copy(), down.points[-1].copy(), down.of_kind("end")[0].info)
    return Branch(
        points=np.vstack([down.points[::-1], up.points[1:]]),
        coords=np.vstack([down.coords[::-1], up.coords[1:]]),
        tangents=np.vstack([-down.tangents[::-1], up.tangents[1:]]),
        labels=[*down.labels[::-1], *up.labels[1:]],
        residuals=np.concatenate([down.residuals[::-1], up.residuals[1:]]),
        tests=np.vstack([down.tests[::-1], up.tests[1:]]),
        special_points=[start, *rev[::-1], *fwd],
    )


def _distinct(junctions):
    """The junctions without repeats (same families and kind, same point up to the pair exchanges)."""
    out = []
    for j in junctions:
        if not any((o.parent, o.child, o.kind) == (j.parent, j.child, j.kind) and _near(j.z, [o.z]) for o in out):
            out.append(j)
    return out


def _prepend(br: Branch, sp, problem) -> Branch:
    """``br`` with the located point ``sp`` (a special point on the same curve) put first."""
    u = sp.u
    F, J = problem.evaluate(u)
    t = problem.tangent(u, J)
    t = t if t @ br.tangents[0] >= 0 else -t
    shifted = [type(s)(s.kind, s.index + 1, s.u, s.z, s.info) for s in br.special_points]
    return Branch(
        points=np.vstack([problem.embed(u), br.points]),
        coords=np.vstack([u, br.coords]),
        tangents=np.vstack([t, br.tangents]),
        labels=[problem.label(u), *br.labels],
        residuals=np.append(np.abs(F).max(), br.residuals),
        tests=np.vstack([problem.test_functions(u, J, t), br.tests]),
        special_points=shifted,
    )


def _closest(z, candidates):
    best = min(candidates, key=lambda c: min(np.linalg.norm(w - c) for w in images(z)))
    return np.asarray(best, dtype=float)


def _host_label(z, junctions, cands=()) -> str:
    """The family on which the junction ``z`` lies (pronking for the multiple point)."""
    for j in junctions:
        if j.kind == "switch" and _near(z, [j.z], SAME_POINT):
            return j.parent
    for br, _, s in cands:
        if _near(z, [s.z], SAME_POINT):
            return _label_at(br, s.index)
    return "PF"


def _name_of(z, junctions) -> str:
    for j in junctions:
        if j.name and _near(z, [j.z], SAME_POINT):
            return j.name
    return ""


def _split_families(branches, per_point=None):
    """Points (and, if given, one aligned array per branch) split into labelled families in branch order."""
    families: dict = {}
    segments: dict = {}
    extra: dict = {}
    for b, br in enumerate(branches):
        labels = br.labels
        start = 0
        for i in range(1, len(labels) + 1):
            if i == len(labels) or labels[i] != labels[start]:
                lab = labels[start]
                pts = br.points[start:i]
                prev = families.get(lab, np.zeros((0, 22)))
                segments.setdefault(lab, []).append((len(prev), len(prev) + len(pts)))
                families[lab] = np.vstack([prev, pts])
                if per_point is not None:
                    extra.setdefault(lab, []).append(per_point[b][start:i])
                start = i
    segments = {k: np.array(v, dtype=np.int64).reshape(-1, 2) for k, v in segments.items()}
    order = {lab: i for i, lab in enumerate(FAMILIES)}
    families = dict(sorted(families.items(), key=lambda kv: order.get(kv[0], 99)))
    if per_point is None:
        return families, segments
    return families, segments, {lab: np.concatenate(extra[lab]) for lab in families}


def _check_points(atlas: Atlas, limit: float = 1e-9):
    """Measure every stored point's residual; refuse an atlas with a point above ``limit``."""
    for lab, pts in atlas.families.items():
        for k, z in enumerate(pts):
            r = np.abs(residual(z, atlas.params)).max()
            if not r <= limit:
                raise RuntimeError(f"atlas point {lab}[{k}] has max|R| = {r:.2e} > {limit:g}; not stored")


class _Progress:
    """A tqdm bar per branch (or nothing)."""

    def __init__(self, enabled):
        self.enabled = enabled
        self.bar = None

    def tick(self, label):
        if not self.enabled:
            return None
        from tqdm.auto import tqdm

        self.bar = tqdm(desc=f"branch from {label}", unit="pt", leave=False)

        def update(n, speed):
            self.bar.update(1)
            self.bar.set_postfix(dx=f"{speed:.3f}")

        return update

    def done(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def close(self):
        self.done()


# --------------------------------------------------------------------------- files


def save_atlas(atlas: Atlas, path) -> Path:
    """Write ``atlas`` to ``path`` (``.npz``) atomically: a temporary file, then a rename."""
    path = Path(path)
    if path.suffix != ".npz":
        raise ValueError(f"atlas file name must end in .npz, got {path}")
    data = {}
    for lab, pts in atlas.families.items():
        data[lab] = np.asarray(pts, dtype=float)
        data[f"segments_{lab}"] = atlas.segments[lab]
        data[f"{lab}_multipliers"] = np.asarray(atlas.multipliers[lab], dtype=complex)
    data["hopping"] = np.asarray(atlas.hopping, dtype=float)
    data["junction_labels"] = atlas.junction_labels
    data["junction_names"] = np.array([j.name for j in atlas.junctions], dtype=str)
    data["junction_kinds"] = np.array([j.kind for j in atlas.junctions], dtype=str)
    data["junction_z"] = atlas.junction_z
    data["stability_labels"] = np.array([c.label for c in atlas.stability], dtype=str)
    data["stability_kinds"] = np.array([c.kind for c in atlas.stability], dtype=str)
    data["stability_z"] = np.array([c.z for c in atlas.stability], dtype=float).reshape(-1, 22)
    data["stability_mu"] = np.array([c.mu for c in atlas.stability], dtype=complex)
    data["params"] = np.array([getattr(atlas.params, f.name) for f in fields(Params)], dtype=float)
    data[_VERSION_KEY] = np.array(atlas.version)
    return atomic_savez(path, data)


def load_atlas(path, params=None, version: str | None = None) -> Atlas:
    """Read and validate an atlas file written by :func:`save_atlas`.

    Checks that the file is a readable ``.npz`` without pickled objects,
    that every family array has shape ``(n, 22)`` and finite entries, that
    the junction arrays agree in length, and (if given) that the parameters
    and version match.

    Raises
    ------
    ValueError
        For a missing, truncated or corrupt file, a wrong shape, NaN or inf,
        an unknown key, or parameters/version other than those asked for.
    """
    path = Path(path)
    data = load_npz(path, "atlas file")

    def need(cond, msg):
        if not cond:
            raise ValueError(f"{path}: {msg}")

    required = ("hopping", "junction_labels", "junction_names", "junction_kinds", "junction_z", "params", _VERSION_KEY)
    for k in required:
        need(k in data, f"missing key {k!r}")
    stab_keys = ("stability_labels", "stability_kinds", "stability_z", "stability_mu")
    allowed = set(required) | set(FAMILIES) | {f"segments_{lab}" for lab in FAMILIES} | set(stab_keys)
    allowed |= {f"{lab}_multipliers" for lab in FAMILIES}
    unknown = sorted(set(data) - allowed)
    need(not unknown, f"unknown keys {unknown}")
    fam = {}
    seg = {}
    mult = {}
    for lab in FAMILIES:
        if lab not in data:
            continue
        a = data[lab]
        need(
            a.dtype.kind == "f" and a.ndim == 2 and a.shape[1] == 22,
            f"{lab} must be a float array (n, 22), got {a.dtype} {a.shape}",
        )
        need(np.isfinite(a).all(), f"{lab} contains NaN or inf")
        s = data.get(f"segments_{lab}")
        need(s is not None, f"missing key 'segments_{lab}'")
        need(
            s.ndim == 2 and s.shape[1] == 2 and (s.size == 0 or (s.min() >= 0 and s.max() <= len(a))),
            f"bad segments_{lab}",
        )
        mu = data.get(f"{lab}_multipliers")
        need(mu is not None, f"missing key '{lab}_multipliers'")
        need(
            mu.dtype.kind == "c" and mu.shape == (len(a), 12) and np.isfinite(mu).all(),
            f"{lab}_multipliers must be a finite complex array ({len(a)}, 12)",
        )
        fam[lab] = a
        seg[lab] = s.astype(np.int64)
        mult[lab] = mu
    need(fam, "no gait family in the file")
    hz = data["hopping"]
    need(hz.ndim == 2 and hz.shape[1] == 22 and np.isfinite(hz).all(), "hopping must be a finite (n, 22) array")
    jl, jz, jn, jk = (data[k] for k in ("junction_labels", "junction_z", "junction_names", "junction_kinds"))
    m = len(jz)
    need(jl.shape == (m, 2) and jn.shape == (m,) and jk.shape == (m,), "junction arrays disagree in length")
    need(jz.ndim == 2 and jz.shape[1] == 22 and np.isfinite(jz).all(), "junction_z must be a finite (m, 22) array")
    pv = data["params"]
    need(pv.shape == (len(fields(Params)),) and np.isfinite(pv).all(), "params must hold the 7 model parameters")
    try:
        file_params = Params(*[float(v) for v in pv])
    except ValueError as exc:
        raise ValueError(f"{path}: invalid parameters ({exc})") from None
    if params is not None and as_params(params) != file_params:
        raise ValueError(f"{path}: built for {file_params}, not {as_params(params)}")
    file_version = str(data[_VERSION_KEY])
    if version is not None and file_version != version:
        raise ValueError(f"{path}: written by quadgait {file_version}, not {version}")
    junctions = [
        Junction(str(a), str(b), str(k), z.copy(), str(n)) for (a, b), k, z, n in zip(jl, jk, jz, jn, strict=True)
    ]
    stability = []
    if any(k in data for k in stab_keys):
        need(all(k in data for k in stab_keys), f"needs all of {list(stab_keys)} or none")
        sl, sk, sz, smu = (data[k] for k in stab_keys)
        ns = len(sz)
        need(sz.ndim == 2 and sz.shape[1] == 22 and np.isfinite(sz).all(), "stability_z must be a finite (m, 22) array")
        need(sl.shape == (ns,) and sk.shape == (ns,) and smu.shape == (ns,), "stability arrays disagree in length")
        need(smu.dtype.kind == "c" and np.isfinite(smu).all(), "stability_mu must be finite complex")
        need(set(sk.tolist()) <= {"+1", "-1", "complex"}, f"unknown stability kinds {sorted(set(sk.tolist()))}")
        rows = zip(sl, sk, sz, smu, strict=True)
        stability = [StabilityChange(str(a), str(b), z.copy(), complex(m)) for a, b, z, m in rows]
    return Atlas(fam, seg, hz, junctions, file_params, file_version, multipliers=mult, stability=stability)


def cache_path(params=None) -> Path:
    """Where :func:`cached_atlas` keeps the atlas for ``params``.

    The folder is ``$QUADGAIT_CACHE`` if set, else ``~/.cache/quadgait``;
    the file name encodes the parameters.
    """
    return cache_dir() / f"atlas_{params_tag(params)}.npz"


def params_tag(params=None) -> str:
    """The parameters written into a cache file name (``k10_omega220_J2_...``)."""
    p = as_params(params)
    return "_".join(f"{f.name}{getattr(p, f.name):.12g}" for f in fields(Params))


def cached_atlas(params=None, path=None, rebuild: bool = False, progress: bool = False) -> Atlas:
    """The atlas for ``params`` from the cache, built (and saved) when missing, stale or corrupt.

    A cached file is used only if it loads, validates, and was built with
    the same parameters by the same code (:func:`build_id`: the package
    version and a hash of the modules that build the atlas).
    """
    p = as_params(params)
    path = Path(path) if path is not None else cache_path(p)
    if not rebuild and path.exists():
        try:
            return load_atlas(path, params=p, version=build_id())
        except ValueError:
            pass  # stale or corrupt: rebuild below
    atlas = build_atlas(p, progress=progress)
    save_atlas(atlas, path)
    return atlas


__all__ = [
    "PAPER_JUNCTIONS",
    "Atlas",
    "Junction",
    "StabilityChange",
    "build_atlas",
    "cache_path",
    "cached_atlas",
    "default_options",
    "load_atlas",
    "save_atlas",
]
