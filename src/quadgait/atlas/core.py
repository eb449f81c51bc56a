"""What an atlas is: the gait families of one body, their junctions and their multipliers.

:class:`Atlas` holds the result of :func:`quadgait.build_atlas`
(:mod:`quadgait.atlas.builder`); :mod:`quadgait.atlas.storage` writes and reads it.
:data:`PAPER_JUNCTIONS` are the seed paper's junctions A to G, which the
builder names the junctions it finds after (:func:`junction_name`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._version import ALGORITHM, __version__
from ..analysis.admissible import admissibility
from ..analysis.admissible import table as admissibility_table
from ..analysis.stability import is_stable, nontrivial
from ..engine.core import Kind
from ..gaits.branching import JunctionKind
from ..gaits.families import (
    ATLAS_FAMILIES,
    BOUNDING,
    FAMILIES,
    FRONT_SPLIT,
    GALLOP,
    HIND_SPLIT,
    PRONKING,
    Family,
    check_label,
    family_of,
    fine_label,
    footfall,
    mirror_key,
)
from ..gaits.symmetry import is_near, swap
from ..model.layout import DPHI, DX
from ..model.params import Params
from ..stride.orbit import residual
from .period_two import PARENTS as PERIOD_TWO_PARENTS
from .period_two import check_period_two, mean_speed, period_two_admissibility, stride_fine_labels, stride_labels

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
#: Tolerance (in ``Z``) under which two junctions are the same point (:func:`distinct_junctions`).
SAME_POINT = 1e-4
#: The paper's letter of a junction, by (parent family or its kind, the child's kind: :class:`quadgait.gaits.Family`).
_NAMES = {(PRONKING, BOUNDING): "A", ("BG", HIND_SPLIT): "B", ("BE", HIND_SPLIT): "C", ("BG", FRONT_SPLIT): "D"}
_NAMES.update({("BE", FRONT_SPLIT): "E", (FRONT_SPLIT, GALLOP): "F", (HIND_SPLIT, GALLOP): "G"})


def build_id() -> str:
    """What cached atlases and shipped maps are stamped with (the file's ``version``): the algorithm's version.

    It is ``quadgait._version.ALGORITHM``, bumped by hand whenever the
    computed values change (``tests/test_golden.py`` holds that to a golden
    atlas), so a change that computes the same values leaves every cache
    and the shipped map valid.
    """
    return f"algorithm-{ALGORITHM}"


def junction_name(parent: str | Family, child: str) -> str:
    """The paper's letter (A to G) of a junction from family ``parent`` (a label, or a
    :class:`quadgait.gaits.families.Family`: any family of that kind) to ``child``, or ``""``."""
    kind = family_of(child)
    by_kind = family_of(parent) if isinstance(parent, str) else parent
    return _NAMES.get((parent, kind)) or _NAMES.get((by_kind, kind), "")


def _read_only(a):
    """``a`` itself, marked read-only if it is an array (the atlas's arrays are not to be changed in place)."""
    if isinstance(a, np.ndarray):
        a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Junction:
    """A point where two families meet, of a :class:`~quadgait.gaits.branching.JunctionKind`: ``SWITCH``
    (``child`` branches off ``parent`` there) or ``END`` (``child`` ends there, on ``parent``).

    Frozen, its ``z`` read-only. ``kind`` may be given as its string (``"switch"``, ``"end"``).
    """

    parent: str
    child: str
    kind: JunctionKind
    z: np.ndarray
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "kind", JunctionKind(self.kind))
        object.__setattr__(self, "z", _read_only(np.array(self.z, dtype=float)))

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.__post_init__()


@dataclass(frozen=True)
class Atlas:
    """All gait families and their junctions (the file format is in :mod:`quadgait.atlas.storage`).

    An atlas is complete when made (:func:`quadgait.build_atlas`,
    :func:`assemble`, :func:`quadgait.load_atlas`) and immutable: its fields
    cannot be reassigned, the sequences are tuples and the arrays of
    ``families``, ``segments``, ``multipliers``, ``mirrors``, ``hopping``
    and the junctions are read-only. :func:`with_admissibility` returns a
    new atlas.

    Attributes
    ----------
    families : dict
        ``label -> ndarray (n, 22)``, for the labels of :data:`quadgait.gaits.families.FAMILIES` found.
    segments : dict
        ``label -> ndarray (k, 2)``: row ranges of each branch piece in ``families[label]``.
    hopping : ndarray (n, 22)
        Hopping-in-place points from apex height 1.2 down to where pronking branches off.
    junctions : tuple of Junction
    params : Params
    version : str
    branches : tuple of Branch
        The continued branches (not saved to file).
    seconds : float
        Time to build (not saved).
    multipliers : dict
        ``label -> ndarray (n, 12) complex``: Floquet multipliers of every
        point (:func:`quadgait.analysis.stability.floquet`), sorted by modulus.
    stability : tuple of StabilityChange
        Where a multiplier crosses the unit circle, located on the branches
        (also in the branches' special points, kind :attr:`quadgait.gaits.problems.GaitKind.STABILITY`): each is
        a gait (``max |R| <= 1e-9``) with a multiplier on the unit circle.
    unlocated : tuple of StabilityChange
        Crossings found between two points but not located (each with its
        ``reason``); their ``z`` is not a gait, only where to look.
    mirrors : dict
        ``"<label>~<pair>" -> ndarray (n, 22)``: each family's image under
        every pair exchange that does not fix it (:attr:`quadgait.gaits.families.Family.mirrors`,
        :func:`mirror_families`), point for point; the same dynamics and
        multipliers, another footfall order (:meth:`fine_labels`). Made
        by :func:`assemble` (and every point's residual checked, ``<= 1e-9``,
        when the atlas has multipliers), and on load.
    special : tuple of Special
        Every special point of every branch with its category and
        explanation (:func:`quadgait.analysis.special.explain`).
    admissibility : tuple of Admissibility, or None
        Per family: stance forces, leg lengths, swing-foot clearance and the
        one-touchdown replay (:func:`quadgait.analysis.admissible.admissibility`),
        measured by the builder (about a second for the default atlas) and
        kept in the atlas file. ``None``: not measured (an atlas built with
        ``admissibility=False``, as a body map's are, or read from a file
        of format 4 or older that has none); :func:`with_admissibility`
        measures it.
    period_two : dict
        ``key -> ndarray (n, 44)``: the period-two families (``"PFx2"``,
        :mod:`quadgait.atlas.period_two`), each in branch order from the
        doubled gait at its parent's period doubling; every point solves
        :func:`quadgait.period_two_residual` (``<= 1e-9``). Apart from
        ``families``, which hold one-stride gaits (n, 22) only: :meth:`keys`
        does not list them; :meth:`gaits`, :meth:`stable`, :meth:`largest_multiplier`
        and :meth:`fine_labels` take their keys too. Empty for a body with
        no located period doubling on pronking, and in files of format 5 or older.
    period_two_multipliers : dict
        ``key -> ndarray (n, 12) complex``: the multipliers of the two-stride map at each point.
    period_two_stability : tuple of StabilityChange
        The stability changes of the period-two branches (``z`` of 44 numbers; one that is not located
        has its ``reason``).
    period_two_ends : dict
        ``key -> str``: why each period-two branch ends.
    period_two_admissibility : tuple of Admissibility, or None
        Per period-two family, both strides of every point measured
        (:func:`quadgait.atlas.period_two.period_two_admissibility`); ``None`` if not measured.
    """

    families: dict
    segments: dict
    hopping: np.ndarray
    junctions: tuple
    params: Params
    version: str = __version__
    branches: tuple = ()
    seconds: float = 0.0
    multipliers: dict = field(default_factory=dict)
    stability: tuple = ()
    unlocated: tuple = ()
    mirrors: dict = field(default_factory=dict)
    special: tuple = ()
    admissibility: tuple | None = None
    period_two: dict = field(default_factory=dict)
    period_two_multipliers: dict = field(default_factory=dict)
    period_two_stability: tuple = ()
    period_two_ends: dict = field(default_factory=dict)
    period_two_admissibility: tuple | None = None

    def __post_init__(self):
        for name in ("junctions", "branches", "stability", "unlocated", "special", "period_two_stability"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        for name in ("admissibility", "period_two_admissibility"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, tuple(getattr(self, name)))
        object.__setattr__(self, "period_two_ends", dict(self.period_two_ends))
        for name in ("families", "segments", "multipliers", "mirrors", "period_two", "period_two_multipliers"):
            object.__setattr__(self, name, {k: _read_only(v) for k, v in getattr(self, name).items()})
        _read_only(self.hopping)

    def __setstate__(self, state):
        """Unpickled (from a process pool, say) as made: its arrays read-only again."""
        self.__dict__.update(state)
        self.__post_init__()

    def gaits(self, key: str) -> np.ndarray:
        """The points of a family (``"FG"``), of a mirror image (``"FG~F"``) or of a period-two family
        (``"PFx2"``: (n, 44))."""
        for where in (self.families, self.mirrors, self.period_two):
            if key in where:
                return where[key]
        keys = ", ".join([*self.keys(), *self.period_two])
        raise ValueError(f"no family, mirror image or period-two family {key!r} in this atlas; it has {keys}")

    def keys(self) -> list:
        """Every family key, then every mirror key (one-stride gaits; the period-two keys are ``period_two``'s)."""
        return [*self.families, *self.mirrors]

    def fine_labels(self, key: str) -> list:
        """The fine label (:func:`~quadgait.gaits.fine_label`, footfall order) of every point of a family or mirror;
        of a period-two family, both strides' (``"PF|PF"``)."""
        if key in self.period_two:
            return [stride_fine_labels(z) for z in self.period_two[key]]
        return [fine_label(z) for z in self.gaits(key)]

    def period_two_labels(self, key: str) -> list:
        """Both strides' family labels (``"PF|PF"``) of every point of the period-two family ``key``."""
        return [stride_labels(z) for z in self._period_two(key)]

    def _period_two(self, key):
        if key not in self.period_two:
            raise ValueError(f"no period-two family {key!r} in this atlas; it has {', '.join(self.period_two)}")
        return self.period_two[key]

    def _multipliers(self, label: str) -> np.ndarray:
        if label in self.period_two_multipliers:
            return self.period_two_multipliers[label]
        return self.multipliers[label]

    def stable(self, label: str) -> np.ndarray:
        """Stability flag (bool, one per point) of a family or a period-two family, from its Floquet multipliers."""
        return np.array([is_stable(m) for m in self._multipliers(label)], dtype=bool)

    def largest_multiplier(self, label: str) -> np.ndarray:
        """Largest non-trivial multiplier modulus per point of a family or a period-two family."""
        return np.array([np.abs(nontrivial(m)).max() for m in self._multipliers(label)])

    @property
    def junction_labels(self) -> np.ndarray:
        """``(m, 2)`` strings: parent and child family of each junction."""
        return np.array([[j.parent, j.child] for j in self.junctions], dtype=str).reshape(-1, 2)

    @property
    def junction_z(self) -> np.ndarray:
        """``(m, 22)``: the gait at each junction."""
        return np.array([j.z for j in self.junctions], dtype=float).reshape(-1, 22)

    def junction(self, name: str) -> Junction:
        """The junction with the paper's letter ``name`` (the switch onto the new family when there are two)."""
        found = sorted((j for j in self.junctions if j.name == name), key=lambda j: j.kind is not JunctionKind.SWITCH)
        if not found:
            names = sorted({j.name for j in self.junctions if j.name})
            raise ValueError(f"no junction {name!r} in the atlas of {self.params}; it has {', '.join(names)}")
        return found[0]

    def point(self, label: str, dx: float | None = None) -> np.ndarray:
        """The gait of family ``label`` whose apex speed is closest to ``dx`` (default: the family's median speed)."""
        check_label(label)
        if label not in self.families:
            raise ValueError(f"family {label!r} is not in this atlas (it has {', '.join(self.families)})")
        pts = self.families[label]
        target = np.median(pts[:, DX]) if dx is None else dx
        return pts[int(np.argmin(np.abs(pts[:, DX] - target)))].copy()

    def typical(self, label: str) -> np.ndarray:
        """The gait of family ``label`` that shows its footfall pattern most clearly, for pictures.

        The one whose split pair is split the most (``H*``: the hind pair,
        ``F*``: the front pair, gallops: the less split of the two), bounding
        with the largest fore lead (the pace ``GP`` is scored as the gallops
        are); pronking and the second pronking family (``P2``), whose
        pattern does not change along the family, at their median speed. Near a junction a family looks like
        the one it branches off; this picks the gait farthest from looking so.
        """
        kind = family_of(label) if label in self.families else None
        if kind not in (HIND_SPLIT, FRONT_SPLIT, GALLOP, BOUNDING):
            return self.point(label)  # the median speed, or point()'s error
        ff = [footfall(z) for z in self.families[label]]
        score = {
            HIND_SPLIT: [f["hind_split"] for f in ff],
            FRONT_SPLIT: [f["fore_split"] for f in ff],
            GALLOP: [min(f["hind_split"], f["fore_split"]) for f in ff],
            BOUNDING: [abs(f["fore_lead"]) for f in ff],
        }[family_of(label)]
        return self.families[label][int(np.argmax(score))].copy()

    def n_points(self) -> int:
        """Number of gaits in all families."""
        return sum(len(v) for v in self.families.values())

    def summary(self) -> str:
        """A printable summary: families with point counts and speed ranges, then the junction table."""
        lines = [f"quadgait atlas ({self.version}), {self.n_points()} points, {self.params}"]
        lines.append(f"{'family':<7}{'points':>7}{'dx min':>9}{'dx max':>9}{'stable':>8}{'min |mu|max':>13}")
        for lab in ATLAS_FAMILIES:
            if lab not in self.families and lab not in FAMILIES:
                continue  # a family beyond the paper's nine is listed only where it is found
            if lab not in self.families:
                lines.append(f"{lab:<7}{0:>7}{'-':>9}{'-':>9}")
                continue
            pts = self.families[lab]
            stab = (
                f"{int(self.stable(lab).sum()):>8}{self.largest_multiplier(lab).min():>13.3f}"
                if self.multipliers
                else ""
            )
            lines.append(f"{lab:<7}{len(pts):>7}{pts[:, DX].min():>9.3f}{pts[:, DX].max():>9.3f}{stab}")
        lines.append("")
        lines.append(f"{'junction':<9}{'kind':<8}{'families':<12}{'dx':>9}{'dphi':>9}{'paper dx':>10}")
        default = self.params == Params()  # the paper's speeds are for the default body only
        for j in self.junctions:
            paper = f"{PAPER_JUNCTIONS[j.name][2]:.1f}" if default and j.name in PAPER_JUNCTIONS else ""
            fam = f"{j.parent}-{j.child}"
            lines.append(f"{j.name or '-':<9}{j.kind:<8}{fam:<12}{j.z[DX]:>9.4f}{j.z[DPHI]:>9.4f}{paper:>10}")
        if self.mirrors:
            lines += ["", f"{'mirror':<8}{'points':>7}  footfall order (fine labels)"]
            for key in self.mirrors:
                labels = self.fine_labels(key)
                fine = sorted(set(labels), key=labels.count, reverse=True)
                lines.append(f"{key:<8}{len(self.mirrors[key]):>7}  {', '.join(fine)}")
        if self.period_two:
            lines += ["", *self._period_two_lines()]
        if self.admissibility is not None:
            lines += ["", admissibility_table([*self.admissibility, *(self.period_two_admissibility or ())])]
        elif self.families:
            lines += ["", "admissibility: not measured (quadgait.atlas.core.with_admissibility measures it)"]
        if self.special:
            lines += ["", f"{'family':<7}{'kind':<10}{'test':<9}{'dx':>9}  {'category':<16}explanation"]
            for s in self.special:
                test = s.test if len(s.test) <= 8 else ""
                lines.append(f"{s.label:<7}{s.kind:<10}{test:<9}{s.dx:>9.4f}  {s.category:<16}{s.note}")
        if self.period_two:
            lines += ["", *self._period_two_special_lines()]
        return "\n".join(lines)

    def _period_two_lines(self) -> list:
        """The summary's table of period-two families (speeds: the mean of both strides' apex speeds)."""
        lines = [f"{'period two':<11}{'points':>7}{'mean dx min':>13}{'max':>8}{'stride-1 dx':>13}{'max':>8}"]
        lines[0] += f"{'stable':>8}{'min |mu|max':>13}  (two-stride map)"
        for key, pts in self.period_two.items():
            mean = mean_speed(pts)
            stab = f"{int(self.stable(key).sum()):>8}{self.largest_multiplier(key).min():>13.3f}"
            lines.append(
                f"{key:<11}{len(pts):>7}{mean.min():>13.4f}{mean.max():>8.4f}{pts[:, DX].min():>13.4f}"
                f"{pts[:, DX].max():>8.4f}{stab}"
            )
        return lines

    def _period_two_special_lines(self) -> list:
        """The special points of the period-two branches: start, stability changes, end (``dx``: the mean speed)."""
        lines = [f"{'family':<7}{'kind':<10}{'test':<9}{'mean dx':>9}  explanation"]
        for key, pts in self.period_two.items():
            parent = PERIOD_TWO_PARENTS.get(key, "")
            lines.append(
                f"{key:<7}{'start':<10}{'-1':<9}{mean_speed(pts[0])[0]:>9.4f}  switched at the period doubling "
                f"of {parent}: the doubled gait, stride 1 at dx = {pts[0, DX]:.4f}"
            )
            for c in (c for c in self.period_two_stability if c.label == key):
                what = {"+1": "a multiplier through +1", "-1": "a multiplier through -1 (period four)"}
                note = what.get(c.kind, "a complex pair through the unit circle (torus)")
                note += f", stride 1 at dx = {c.z[DX]:.4f}" + (f"; not located: {c.reason}" if c.reason else "")
                lines.append(f"{key:<7}{'stability':<10}{c.kind:<9}{mean_speed(c.z)[0]:>9.4f}  {note}")
            end = self.period_two_ends.get(key, "")
            lines.append(f"{key:<7}{'end':<10}{'':<9}{mean_speed(pts[-1])[0]:>9.4f}  {end}")
        return lines


def distinct_junctions(junctions, same_point: float = SAME_POINT, by_kind: bool = True) -> list:
    """The junctions without repeats, in their order: the first of those with the same parent and child family
    (and the same kind, with ``by_kind``) at the same point, within ``same_point`` in ``Z`` up to the pair exchanges
    (:func:`quadgait.gaits.symmetry.is_near`).

    The one rule for both: the builder keeps a switch and an end at one place apart (``by_kind``), a body
    map keeps each place once (:func:`quadgait.maps.store.summarize`, ``by_kind=False``).
    """
    out = []
    for j in junctions:
        if not any(
            (o.parent, o.child) == (j.parent, j.child)
            and (not by_kind or o.kind == j.kind)
            and is_near(j.z, [o.z], same_point)
            for o in out
        ):
            out.append(j)
    return out


def _pieces(branch) -> list:
    """``(label, start, stop)`` of each run of one label along ``branch``. Where the label changes at a special
    point stored as a point of the branch (:mod:`quadgait.atlas.through`), both runs hold it: the families meet
    there, with no gap between them."""
    labels = branch.labels
    at_special = {
        sp.index
        for sp in branch.special_points
        if sp.kind is not Kind.END and np.array_equal(branch.points[sp.index], sp.z)
    }
    out, start, current = [], 0, labels[0] if labels else ""
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != current:
            shared = i < len(labels) and i in at_special  # the special point at the change ends this run too
            out.append((current, start, i + 1 if shared else i))
            if i < len(labels):  # ... or, if it is the run's last point, starts the next one
                start, current = (i - 1 if i - 1 in at_special and not shared else i), labels[i]
    return out


def split_families(branches, per_point=None):
    """Points (and, if given, one aligned array per branch) split into labelled families in branch order."""
    families: dict = {}
    segments: dict = {}
    extra: dict = {}
    for b, br in enumerate(branches):
        for lab, lo, hi in _pieces(br):
            pts = br.points[lo:hi]
            prev = families.get(lab, np.zeros((0, 22)))
            segments.setdefault(lab, []).append((len(prev), len(prev) + len(pts)))
            families[lab] = np.vstack([prev, pts])
            if per_point is not None:
                extra.setdefault(lab, []).append(per_point[b][lo:hi])
    order = {lab: i for i, lab in enumerate(ATLAS_FAMILIES)}
    families = dict(sorted(families.items(), key=lambda kv: order.get(kv[0], 99)))
    segments = {k: np.array(segments[k], dtype=np.int64).reshape(-1, 2) for k in families}  # in the same order
    per_family = {lab: np.concatenate(extra[lab]) for lab in families} if per_point is not None else None
    return families, segments, per_family


def assemble(
    branches,
    hopping,
    junctions,
    params,
    multipliers=None,
    *,
    stability=(),
    unlocated=(),
    special=(),
    measure_admissibility: bool = True,
    seconds: float = 0.0,
    period_two: dict | None = None,
) -> Atlas:
    """The complete atlas of continued ``branches``: their points split into labelled families, and their mirror
    images (:func:`mirror_families`).

    With ``multipliers`` (one array per branch, aligned with its points) the
    atlas has them per family, every stored point (families and mirror
    images) is checked to be a gait (:func:`check_points`) and, with
    ``measure_admissibility``, each family's admissibility is measured
    (:func:`quadgait.analysis.admissible.admissibility`; ``None`` without);
    without multipliers it is a reference body's, used only for its branches.
    ``stability``, ``unlocated``, ``special`` and ``seconds`` are stored as given; ``period_two``, the
    period-two fields of the atlas (:func:`quadgait.atlas.period_two.follow_doublings`), too, once each of
    their points is checked to solve the period-two equations (:func:`quadgait.atlas.period_two.check_period_two`).
    """
    families, segments, per_family = split_families(branches, multipliers)
    mirrors = mirror_families(families)
    measured = None
    if multipliers is not None:
        check_points(params, families)
        check_points(params, mirrors)
        measured = admissibility(families, params) if measure_admissibility else None
    return Atlas(
        families,
        segments,
        hopping,
        junctions,
        params,
        build_id(),
        branches,
        seconds,
        multipliers=per_family or {},
        stability=stability,
        unlocated=unlocated,
        mirrors=mirrors,
        special=special,
        admissibility=measured,
        **_checked_period_two(params, period_two),
    )


def _checked_period_two(params, period_two) -> dict:
    """The period-two fields for :class:`Atlas` (none if ``period_two`` is ``None``), every point checked."""
    if not period_two:
        return {}
    check_period_two(params, period_two["period_two"])
    return dict(period_two)


def with_admissibility(atlas: Atlas) -> Atlas:
    """A new atlas, ``atlas`` with each family's admissibility measured (:func:`.admissible.admissibility`).

    For an atlas that has none (``Atlas.admissibility`` is ``None``); the
    values are those :func:`quadgait.build_atlas` measures (the period-two families' too).
    """
    two = tuple(period_two_admissibility(k, pts, atlas.params) for k, pts in atlas.period_two.items())
    measured = admissibility(atlas.families, atlas.params)
    return replace(atlas, admissibility=measured, period_two_admissibility=two if atlas.period_two else None)


def mirror_families(families: dict) -> dict:
    """The images of every family under the pair exchanges that do not fix it: ``{"<label>~<pair>": points}``."""
    out = {}
    for key, pts in families.items():
        for pair in family_of(key).mirrors:
            out[mirror_key(key, pair)] = np.array([swap(z, pair) for z in pts], dtype=float).reshape(-1, 22)
    return out


def check_points(params, families: dict, limit: float = 1e-9):
    """Measure the residual of every point of ``families`` (``key -> points``); refuse one above ``limit``."""
    for lab, pts in families.items():
        for k, z in enumerate(pts):
            r = np.abs(residual(z, params)).max()
            if not r <= limit:
                raise RuntimeError(f"atlas point {lab}[{k}] has max|R| = {r:.2e} > {limit:g}; not stored")


__all__ = [
    "PAPER_JUNCTIONS",
    "SAME_POINT",
    "Atlas",
    "Junction",
    "assemble",
    "build_id",
    "check_points",
    "distinct_junctions",
    "junction_name",
    "mirror_families",
    "split_families",
    "with_admissibility",
]
