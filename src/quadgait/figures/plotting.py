"""Figures: branch diagrams, footfalls, leg traces, gait sheets; every function takes ``ax=None``, returns artists.

The book's figure conventions, the same in every figure:

- one colour per gait family (:data:`FAMILY_COLORS`): one hue per footfall
  pattern (pronking near-black, bounding vermilion, the two half-bounds blue
  and green, galloping purple), dark for gathered and light for extended
  suspension, chosen from the Okabe-Ito colours so that colour-blind readers
  can tell them apart;
- the suspension also by line style, as in the paper: gathered (and
  pronking) solid, extended dashed (:data:`SUSPENSION_DASHES`), so that a
  greyscale print keeps the pairs apart;
- stability by a wide pale band under the stable stretches
  (:data:`STABLE_BAND`): the line stays the same whether a gait is stable or
  not, which keeps a figure readable where almost everything is unstable;
- families named on their curve (:func:`label_family`), junctions as white
  dots with their letter, drawn only where both families that meet are drawn.

Every branch diagram goes through :func:`plot_family`. :func:`use_style`
sets the book's matplotlib style. The drawings of the quadruped itself and
the animations are in :mod:`quadgait.figures.drawing` and re-exported here; the
figures of body maps are in :mod:`quadgait.figures.mapplots`; where the words of
every figure go (and the check that they cover nothing) in
:mod:`quadgait.figures.layout`; every figure a cell shows passes the check of
:mod:`quadgait.figures.display`. Only these modules import matplotlib.
"""

from __future__ import annotations

import warnings

import matplotlib as mpl
import matplotlib.patheffects
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from scipy.interpolate import PchipInterpolator

from ..gaits.families import FAMILIES
from ..model.layout import DPHI, DX, PERIOD, Y
from ..model.params import IS_HIND, LEGS
from ..stride.trajectory import simulate
from . import layout
from .drawing import _ax, animate_stride, animate_strides, animation_html, draw_model_diagram, draw_quadruped, keyframes

#: One colour per gait family, used in every figure (a hue per footfall pattern, gathered dark, extended light).
FAMILY_COLORS = {
    "PF": "#222222",  # pronking: near-black
    "BG": "#c24e00",  # bounding: vermilion, dark
    "BE": "#f2a05c",  # light
    "FG": "#00795c",  # hind pair together: bluish green, dark
    "FE": "#5ec8a6",  # light
    "HG": "#0b5ea8",  # front pair together: blue, dark
    "HE": "#74bdf0",  # light
    "GG": "#8e3b82",  # gallop: reddish purple, dark
    "GE": "#dc94c8",  # light
    "P2": "#777777",  # the second pronking family: grey, dotted
    "GP": "#9a7d00",  # the pace from A (no pitching, so no suspension kind): dark yellow, dash-dotted
}
#: Line style by suspension, from the last letter of the label (gathered and pronking solid, extended dashed).
SUSPENSION_DASHES = {"G": "-", "E": (0, (5.0, 2.5)), "F": "-", "P": (0, (6.0, 2.0, 1.5, 2.0)), "2": (0, (1.5, 1.5))}
#: How the stable stretch of a family is marked (a wide pale band under its line).
STABLE_BAND = {"lw": 8.0, "alpha": 0.28, "solid_capstyle": "round"}
#: Colours of the four legs in time-series plots (LH, LF, RH, RF).
LEG_COLORS = {"LH": "#444444", "LF": "#c44e52", "RH": "#8c8c8c", "RF": "#f0a0a0"}
#: Colours for figures that are not about gait families (iterations, tolerances), away from the families' hues.
SERIES_COLORS = ("#333333", "#888888", "#b8860b", "#5d3a9b")


def family_linestyle(label: str):
    """The line style of a family: solid for gathered suspension and pronking, dashed for extended, dash-dotted
    for the pace (``GP``), which does not pitch, dotted for the second pronking family (``P2``)."""
    if label not in FAMILY_COLORS:
        raise ValueError(f"unknown gait family {label!r}: one of {', '.join(FAMILY_COLORS)}")
    return SUSPENSION_DASHES[label[-1]]


#: The book's matplotlib style. A figure is drawn for the text column on a phone, where it is shown 352 px
#: wide (:data:`quadgait.figures.display.PHONE_COLUMN_PX`): 4.6 in wide with text of at least 11 pt, it shows its
#: smallest text at 11 px or more there, and at its own size (about 17 px) in a laptop's wider column.
STYLE = {
    "figure.figsize": (4.6, 3.2),
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "font.size": 12,
    "axes.titlesize": 12,
    "axes.labelsize": 12,
    "legend.fontsize": 11,
    "xtick.labelsize": 11,
    "ytick.labelsize": 11,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.8,
    "animation.embed_limit": 30.0,
}


def use_style():
    """Apply the book's matplotlib style (fonts readable at the page width, light grid).

    Under IPython it also puts in the book's figure check
    (:func:`quadgait.figures.display.install`): every figure a cell shows
    goes through it.
    """
    mpl.rcParams.update(STYLE)
    from . import display  # start-up: the display hook, only where figures are shown

    display.install()


def family_legend(labels=FAMILIES, ax=None, stability=True, **kw):
    """A legend: one entry per family label (its colour and line style) and, if ``stability``, the stable band."""
    ax = _ax(ax)
    handles = [Line2D([], [], color=FAMILY_COLORS[lab], ls=family_linestyle(lab), label=lab) for lab in labels]
    if stability:
        handles.append(Line2D([], [], color="0.35", label="stable", **STABLE_BAND))
    return _legend(ax, handles, kw)


def _legend(ax, handles, kw):
    """A legend of ``handles``; without ``loc``, in the first spot of ``ax`` where it covers nothing."""
    leg = ax.legend(handles=handles, **kw)
    if "loc" not in kw and "bbox_to_anchor" not in kw:
        layout.place_legend(ax, leg)
    return leg


def suspension_legend(ax=None, stability=True, **kw):
    """A legend of the conventions, for figures whose families are named on their curves."""
    ax = _ax(ax)
    handles = [
        Line2D([], [], color="0.3", ls=SUSPENSION_DASHES["G"], label="gathered, pronking"),
        Line2D([], [], color="0.3", ls=SUSPENSION_DASHES["E"], label="extended"),
    ]
    if stability:
        handles.append(Line2D([], [], color="0.3", label="stable", **STABLE_BAND))
    return _legend(ax, handles, kw)


def stability_runs(stable) -> list:
    """Split point indices into runs of equal stability: ``[(start, stop, stable), ...]`` with ``stop`` exclusive."""
    stable = np.asarray(stable, dtype=bool)
    runs, start = [], 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            runs.append((start, i, bool(stable[start])))
            start = i
    return runs


def plot_family(atlas, label, ax=None, x="dx", y="dphi", values=None, stability=True, **kw):
    """Draw one family of ``atlas`` in its colour and line style, its stable stretches on a pale band.

    Parameters
    ----------
    atlas : Atlas
    label : str
        Family label.
    x, y : str
        Apex quantities on the axes (``"dx"``, ``"dphi"``, ``"y"``, ``"T"``),
        unless ``values`` is given.
    values : (array, array), optional
        Values to plot instead, one pair per point of the family (for
        example the fore lead against speed).
    stability : bool
        Mark the stable stretches (needs ``atlas.multipliers``) with
        :data:`STABLE_BAND`; where the stability changes between two
        points, the band starts or ends halfway between them.

    Each branch piece (``atlas.segments``) is drawn separately. Keywords go
    to ``ax.plot`` for the line (``color``, ``ls``, ``lw``, ``marker``, ...).

    Returns
    -------
    list of Line2D
        The family's lines first, then its stable bands.
    """
    if label not in atlas.families:
        raise ValueError(f"family {label!r} is not in this atlas (it has {', '.join(atlas.families)})")
    ax = _ax(ax)
    pts = atlas.families[label]
    xs, ys = _values(atlas, label, x, y, values)
    flags = atlas.stable(label) if stability and label in atlas.multipliers else np.zeros(len(pts), dtype=bool)
    kw.setdefault("color", FAMILY_COLORS[label])
    kw.setdefault("gid", label)
    if "linestyle" not in kw:
        kw.setdefault("ls", family_linestyle(label))
    extra = _special_points(atlas, label, x, y) if values is None else np.empty((0, 2))
    lines, bands = [], []
    for a, b in atlas.segments[label]:
        px, py, where = smooth_path(xs[a:b], ys[a:b], extra)
        lines += ax.plot(px, py, **kw)
        # a drawn point is stable as the stored point nearest along the branch (so a band starts or ends halfway)
        st = flags[a:b][np.clip(np.floor(where + 0.5).astype(int), 0, b - a - 1)]
        for i, j, on in stability_runs(st):
            if on:
                bands += ax.plot(px[i:j], py[i:j], color=kw["color"], zorder=1, gid=label, **STABLE_BAND)
    return lines + bands


def _special_points(atlas, label, x, y) -> np.ndarray:
    """The family's stored folds and junctions in the plane ``(x, y)``: the places a drawn branch must pass."""
    keep = {"fold", "junction", "at a fold"}
    zs = [s.z for s in getattr(atlas, "special", ()) if s.label == label and str(s.category) in keep]
    zs += [j.z for j in atlas.junctions if label in (j.parent, j.child)]
    if not zs:
        return np.empty((0, 2))
    z = np.asarray(zs, dtype=float)
    return np.column_stack([z[:, _INDEX[x]], z[:, _INDEX[y]]])


def smooth_path(xs, ys, extra=(), per_step: int = 8):
    """A branch's points joined by a smooth curve through them, with the ``extra`` points it passes inserted.

    ``extra`` are points known to lie on the branch between stored points
    (its folds and junctions, :attr:`quadgait.Atlas.special`): each goes
    into the interval where it lengthens the polyline least, if that is
    less than half the interval's length (else it is elsewhere and left
    out). The curve is a monotone cubic (PCHIP) in each coordinate against
    the length along the polyline, ``per_step`` pieces per interval, in
    units of the points' ranges: it passes through every point, does not
    overshoot, and turns smoothly at a fold (where the speed stops
    growing, its derivative is zero).

    Returns ``(x, y, where)``: the drawn points and, for each, its place
    among the stored points (``2.5`` is halfway between the third and the
    fourth).
    """
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    n = len(xs)
    where = np.arange(n, dtype=float)
    if n < 2:
        return xs, ys, where
    scale = np.array([np.ptp(xs), np.ptp(ys)])
    scale[scale == 0] = 1.0
    p = np.column_stack([xs, ys]) / scale
    for q in np.asarray(extra, dtype=float).reshape(-1, 2) / scale:
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        if np.min(np.linalg.norm(p - q, axis=1)) < 1e-9 * max(1.0, seg.max()):
            continue
        excess = np.linalg.norm(p[:-1] - q, axis=1) + np.linalg.norm(p[1:] - q, axis=1) - seg
        k = int(np.argmin(excess))
        if excess[k] < 0.5 * seg[k]:
            p = np.insert(p, k + 1, q, axis=0)
            where = np.insert(where, k + 1, 0.5 * (where[k] + where[k + 1]))
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    ok = np.r_[True, np.diff(s) > 0]
    p, s, where = p[ok], s[ok], where[ok]
    if len(s) < 3:
        return p[:, 0] * scale[0], p[:, 1] * scale[1], where
    t = np.concatenate([np.linspace(s[i], s[i + 1], per_step, endpoint=False) for i in range(len(s) - 1)] + [s[-1:]])
    fx, fy, fw = (PchipInterpolator(s, c) for c in (p[:, 0], p[:, 1], where))
    return fx(t) * scale[0], fy(t) * scale[1], fw(t)


def _values(atlas, label, x, y, values):
    pts = atlas.families[label]
    if values is None:
        _check_axes(x, y)
        return pts[:, _INDEX[x]], pts[:, _INDEX[y]]
    xs, ys = (np.asarray(v, dtype=float) for v in values)
    if xs.shape != (len(pts),) or ys.shape != (len(pts),):
        raise ValueError(f"values must be two arrays of {len(pts)} entries (one per point of {label})")
    return xs, ys


def label_family(atlas, label, ax=None, x="dx", y="dphi", values=None, at="end", offset=(4, 0), **kw):
    """Write a family's label beside its curve, in its colour, where it covers no data and no other label.

    ``at``: the point to start from, ``"end"`` (the fastest) or an index.
    When the figure is drawn, the label goes to the first clear spot: beside
    that point (``offset`` points away, then the other sides of it), then
    beside the family's other points, nearest first
    (:func:`quadgait.figures.layout.place_labels`). Returns the Text.
    """
    ax = _ax(ax)
    xs, ys = _values(atlas, label, x, y, values)
    k = int(np.nanargmax(xs)) if at == "end" else int(at)
    order = np.argsort(np.abs(np.arange(len(xs)) - k), kind="stable")
    return _place_beside(ax, label, [(xs[i], ys[i]) for i in order], offset, color=FAMILY_COLORS[label], **kw)


def _place_beside(ax, text, points, offset=(4, 0), **kw):
    """An annotation of ``text`` beside the first of ``points`` (data) where it is clear, placed at draw time."""
    kw.setdefault("fontsize", mpl.rcParams["font.size"])
    kw.setdefault("fontweight", "bold")
    gap = float(np.hypot(*offset)) or 4.0
    first = ((float(offset[0]), float(offset[1])), "left" if offset[0] >= 0 else "right", "center")
    sides = [first] + [o for k in (1, 2, 3) for o in layout.offsets_around(k * gap) if o[0] != first[0]]
    candidates = [(tuple(map(float, xy)), off, ha, va) for xy in points for off, ha, va in sides]
    xy, off, ha, va = candidates[0]
    t = _halo(ax.annotate(text, xy, xytext=off, textcoords="offset points", ha=ha, va=va, **kw))
    return layout.place_labels(ax, t, candidates)


AXIS_LABELS = {
    "dx": r"apex forward speed $\dot x$ [$\sqrt{g l_0}$]",
    "dphi": r"apex pitch rate $\dot\phi$ [$\sqrt{g/l_0}$]",
    "y": r"apex height $y$ [$l_0$]",
    "T": r"stride period $T$ [$\sqrt{l_0/g}$]",
}
_INDEX = {"dx": DX, "y": Y, "dphi": DPHI, "T": PERIOD}


def _check_axes(*names):
    for n in names:
        if n not in _INDEX:
            raise ValueError(f"an axis must be one of {', '.join(_INDEX)}, got {n!r}")


def plot_branches(
    atlas, ax=None, x="dx", y="dphi", families=None, junctions=True, legend=True, labels=True, pronking=True, **kw
):
    """Draw the atlas's families in the plane of two apex quantities (``"dx"``, ``"dphi"``, ``"y"``, ``"T"``).

    Each family in its colour and line style, from the junction it starts
    at to where it ends, smooth through its folds, stable stretches on a
    pale band (:func:`plot_family`), and (if ``labels``) named beside its
    curve where the name covers nothing (:func:`label_family`). With
    ``pronking`` the pronking family ``PF``, which every other family
    branches off, is drawn too. Junctions (if ``junctions``) are white dots
    with their letter, at every junction of a drawn family. The legend (if
    ``legend``) explains the line styles and the band (without labels on
    the curves, it lists the families), in a corner where it covers no data
    or else below the axes.

    A name that finds no clear spot beside any point of its curve (a family
    inside a bundle of others, in a view of the whole atlas) stays beside
    its first point, and :func:`quadgait.figures.layout.collisions` reports
    it: zoom on the bundle (``ax.set_xlim``), or name the families in the
    legend (``labels=False``).

    Returns
    -------
    list of matplotlib artists
    """
    _check_axes(x, y)
    ax = _ax(ax)
    ix, iy = _INDEX[x], _INDEX[y]
    wanted = list(families or FAMILIES)
    if pronking and "PF" not in wanted:
        wanted.insert(0, "PF")
    drawn = [lab for lab in wanted if lab in atlas.families]
    arts = []
    for lab in drawn:
        arts += plot_family(atlas, lab, ax, x=x, y=y, **kw)
    if junctions:
        arts += _junction_dots(atlas, ax, ix, iy, drawn)
    if labels:
        spots = _label_spots(atlas, drawn, ix, iy)
        for lab in drawn:
            arts.append(label_family(atlas, lab, ax, x=x, y=y, at=spots[lab]))
    ax.set_xlabel(AXIS_LABELS[x])
    ax.set_ylabel(AXIS_LABELS[y])
    if legend:
        stability = bool(atlas.multipliers)
        if labels:
            arts.append(suspension_legend(ax=ax, stability=stability))
        else:
            arts.append(family_legend(drawn, ax=ax, stability=stability, ncol=3))
    return arts


def _label_spots(atlas, drawn, ix, iy) -> dict:
    """Where to name each drawn family: its point farthest from the junctions, the other families and the labels.

    Distances are measured in units of the data's ranges; the labels are
    placed one family after the other, each keeping away from those before.
    """
    pts = {lab: atlas.families[lab][:, [ix, iy]] for lab in drawn}
    every = np.vstack(list(pts.values()))
    scale = np.ptp(every, axis=0)
    scale[scale == 0] = 1.0
    junctions = np.array([[j.z[ix], j.z[iy]] for j in atlas.junctions]).reshape(-1, 2) / scale
    placed, out = [], {}
    for lab in drawn:
        mine = pts[lab] / scale
        others = [pts[o] / scale for o in drawn if o != lab]
        avoid = np.vstack([junctions, *others, *placed, np.empty((0, 2))])
        if len(avoid):
            d = np.min(np.linalg.norm(mine[:, None, :] - avoid[None, :, :], axis=2), axis=1)
        else:
            d = np.zeros(len(mine))
        inner = (mine - every.min(axis=0) / scale)[:, 0] < 0.93  # room for the text to the right
        k = int(np.argmax(np.where(inner, d, -1.0)))
        out[lab] = k
        placed.append(np.repeat(mine[k : k + 1], 4, axis=0))
    return out


def zoom_inset(atlas, ax, xlim, ylim, families=None, x="dx", y="dphi", size=(0.36, 0.36), **kw):
    """An inset of a branch diagram that zooms on ``xlim`` x ``ylim``, put where it covers no data.

    The inset is :func:`plot_branches` of the same families (its
    junctions lettered, no legend and no family names: the colours are
    those of the main diagram) in a box ``size`` (axes fractions) at the
    first spot of ``ax``, from the top right, whose box covers none of
    ``ax``'s curves and none of their labels as they stand when it is
    called (draw the main diagram first, and set its limits). The zoomed
    region is outlined on ``ax``. Keywords go to :func:`plot_branches`.
    Returns the inset Axes (``None`` if no spot is clear: then no inset is
    drawn, and a warning says so).
    """
    ax = _ax(ax)
    w, h = size
    spot = _clear_box(ax, w, h)
    if spot is None:
        warnings.warn("zoom_inset: no clear spot of that size in these axes; no inset drawn", stacklevel=2)
        return None
    inset = ax.inset_axes([spot[0], spot[1], w, h])
    kw.setdefault("legend", False)
    kw.setdefault("labels", False)
    plot_branches(atlas, inset, x=x, y=y, families=families, **kw)
    inset.set_xlim(*xlim)
    inset.set_ylim(*ylim)
    inset.set_xlabel("")
    inset.set_ylabel("")
    inset.tick_params(labelleft=False, labelbottom=False, length=0)
    inset.grid(False)
    inset.set_facecolor("white")
    for side in inset.spines.values():
        side.set_visible(True)
        side.set_color("0.45")
    ax.add_patch(
        mpl.patches.Rectangle(
            (xlim[0], ylim[0]), xlim[1] - xlim[0], ylim[1] - ylim[0], fill=False, ec="0.45", lw=1, ls=":", zorder=4
        )
    )
    return inset


def _clear_box(ax, w, h, step=0.02):
    """The lower-left corner (axes fractions) of the first box ``w`` x ``h`` from the top right that covers no data."""
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    to_axes = ax.transAxes.inverted()
    data, words = [], []
    for a in layout._data_artists(ax):
        for path, filled, r in layout._paths(a):
            data.append((mpl.path.Path(to_axes.transform(path.vertices)), filled, r / max(ax.bbox.width, 1.0)))
    moving = layout.managed(ax)  # labels and legends placed at draw time keep out of the inset's way
    fixed = [t for t in ax.texts if id(t) not in moving]
    if ax.get_legend() is not None and id(ax.get_legend()) not in moving:
        fixed.append(ax.get_legend())
    for t in fixed:
        b = layout._text_box(t, renderer) if hasattr(t, "get_text") else t.get_window_extent(renderer)
        if b is not None:
            words.append(b.transformed(to_axes))
    margin = 0.02
    for y0 in np.arange(1 - margin - h, margin - 1e-9, -step):
        for x0 in np.arange(1 - margin - w, margin - 1e-9, -step):
            box = mpl.transforms.Bbox.from_bounds(x0 - margin, y0 - margin, w + 2 * margin, h + 2 * margin)
            if any(layout._hits(p, f, r, box) for p, f, r in data) or any(box.overlaps(b) for b in words):
                continue
            return float(x0), float(y0)
    return None


def junction_places(atlas, ix, iy, drawn) -> list:
    """Each junction of a ``drawn`` family, once per place: ``[(name, x, y), ...]``.

    A named junction (A to G) is listed when either of its families is
    drawn, an unnamed one (where P2 leaves pronking, at zero speed) only
    when both are. ``x`` and ``y`` are the junction's ``Z`` entries ``ix``
    and ``iy``.
    """
    out, seen = [], set()
    for j in atlas.junctions:
        key = (j.name, round(j.z[ix], 6), round(j.z[iy], 6))
        shown = {j.parent, j.child} & set(drawn) if j.name else {j.parent, j.child} <= set(drawn)
        if shown and key not in seen:
            seen.add(key)
            out.append((j.name, j.z[ix], j.z[iy]))
    return out


def _halo(text):
    """A white outline behind a text, so that it reads over the curves."""
    text.set_path_effects([mpl.patheffects.withStroke(linewidth=3, foreground="white")])
    return text


def _junction_dots(atlas, ax, ix, iy, drawn):
    """A white dot and its letter per junction of a drawn family (each place once), the letter where it is clear."""
    arts = []
    places = junction_places(atlas, ix, iy, drawn)
    for name, jx, jy in places:
        arts += ax.plot(jx, jy, "o", mfc="white", mec="k", mew=1.4, ms=6.5, zorder=5, gid=f"junction {name}")
    for name, jx, jy in places:
        if name:
            arts.append(_place_beside(ax, name, [(jx, jy)], offset=(5, 5), color="k"))
    return arts


def plot_family_ranges(atlases, parameter, ax=None, families=FAMILIES, width=None):
    """Which families exist on each body of a sweep, and at which apex speeds.

    For every atlas (one body each) and every family found there, each
    branch piece is drawn as a vertical bar over its apex-speed range, at
    the body's value of ``parameter`` (``"lb"``, ``"kr"``, ...) shifted
    slightly per family; stable gaits are overdrawn as black dots.

    Returns
    -------
    list of matplotlib artists
    """
    ax = _ax(ax)
    values = sorted({float(getattr(a.params, parameter)) for a in atlases})
    if width is None:
        width = 0.8 * (min(np.diff(values)) if len(values) > 1 else 1.0)
    arts = []
    for a in atlases:
        v = float(getattr(a.params, parameter))
        for k, lab in enumerate(families):
            if lab not in a.families:
                continue
            pts = a.families[lab]
            x = v + (k - (len(families) - 1) / 2) * width / len(families)
            for i, j in a.segments[lab]:
                if j - i < 2:
                    continue
                lo, hi = pts[i:j, DX].min(), pts[i:j, DX].max()
                arts += ax.plot(
                    [x, x], [lo, hi], color=FAMILY_COLORS[lab], ls=family_linestyle(lab), lw=3, solid_capstyle="butt"
                )
            if a.multipliers:
                st = a.stable(lab)
                if st.any():
                    arts.append(ax.plot(np.full(st.sum(), x), pts[st, DX], "o", color="k", ms=2.5, zorder=5)[0])
    ax.set_xticks(values)
    ax.set_ylabel(AXIS_LABELS["dx"])
    return arts


# --------------------------------------------------------------------------- time series of one stride


def plot_footfalls(traj, ax=None, color="k"):
    """Footfall diagram: a bar per leg over the stance intervals, time in units of the stride."""
    ax = _ax(ax)
    arts = []
    T = traj.T
    for row, i in enumerate([3, 1, 2, 0]):  # RF, LF, RH, LH from top to bottom
        td, lo = traj.event_times[2 * i], traj.event_times[2 * i + 1]
        spans = [(td, lo)] if td < lo else [(0.0, lo), (td, T)]
        for a, b in spans:
            arts.append(ax.broken_barh([(a / T, (b - a) / T)], (row - 0.35, 0.7), color=color))
    ax.set_yticks(range(4), [LEGS[i] for i in [3, 1, 2, 0]])
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.6, 3.6)
    ax.set_xlabel(r"time in the stride $t/T$")
    ax.grid(False)
    return arts


def plot_legs(traj, ax=None, quantity="angle"):
    """Leg angles [rad], lengths [l0] or vertical ground reaction forces [Mg] against time."""
    ax = _ax(ax)
    arts = []
    for i, leg in enumerate(LEGS):
        if quantity == "angle":
            y, lab = traj.state[:, 3 + i], r"leg angle $\alpha$ [rad]"
        elif quantity == "length":
            y, lab = traj.leg_lengths[:, i], r"leg length $l$ [$l_0$]"
        elif quantity == "force":
            y, lab = traj.grf[:, i, 1], r"vertical ground force $F_y$ [$Mg$]"
        else:
            raise ValueError(f"quantity must be 'angle', 'length' or 'force', got {quantity!r}")
        arts += ax.plot(traj.t, y, color=LEG_COLORS[leg], label=leg, ls="-" if IS_HIND[i] else "--")
    ax.set_xlabel(r"time $t$ [$\sqrt{l_0/g}$]")
    ax.set_ylabel(lab)
    layout.place_legend(ax, ax.legend(ncol=4))
    return arts


def keyframes_beside(atlas, label, box, ax=None, z=None, x="dx", y="dphi", params=None) -> list:
    """One gait of a family drawn as keyframes in a box of a branch diagram, joined to its point on the branch.

    As in the paper's figures: the apex and every touchdown of the stride,
    side by side in the family's colour. ``box`` is ``(x0, y0, width,
    height)`` in axes fractions; ``z`` the gait (default:
    :meth:`quadgait.Atlas.typical`). Returns the inset Axes and the artists.
    """
    _check_axes(x, y)
    ax = _ax(ax)
    z = atlas.typical(label) if z is None else np.asarray(z, dtype=float)
    color = FAMILY_COLORS[label]
    params = atlas.params if params is None else params
    tr = simulate(z, params)
    times = np.unique(np.r_[0.0, np.sort(tr.event_times[0::2])])  # the apex and the touchdowns
    inset = ax.inset_axes(list(box))
    arts = [inset]
    arts += keyframes(tr, params, ax=inset, times=times, spacing=1.8, color=color)
    inset.set_axis_off()
    inset.patch.set_alpha(0.0)
    px, py = z[_INDEX[x]], z[_INDEX[y]]
    arts += ax.plot(px, py, "o", color=color, ms=6, mec="k", mew=0.8, zorder=6)
    anchor = (box[0] + (0.0 if box[0] > 0.5 else box[2]), box[1] + box[3] / 2)
    arts.append(
        ax.annotate(
            "",
            xy=(px, py),
            xytext=anchor,
            textcoords="axes fraction",
            arrowprops=dict(arrowstyle="-", color=color, lw=1),
        )
    )
    arts.append(
        ax.text(
            anchor[0],
            box[1] + box[3],
            f"{label}, {z[DX]:.2f}",
            transform=ax.transAxes,
            color=color,
            ha="left" if box[0] > 0.5 else "right",
            va="bottom",
            fontsize=mpl.rcParams["font.size"] - 1,
        )
    )
    return arts


def gait_sheet(z, params=None, axs=None, spacing=2.3, per_row=3) -> list:
    """One gait on a page: keyframes of its stride above its footfall diagram.

    The keyframes are the apex and every touchdown and lift-off in order
    (:func:`keyframes`), ``spacing`` apart; the footfall diagram is
    :func:`plot_footfalls`. By default a new figure as wide as the book's
    others (4.6 in) holds the keyframes in rows of ``per_row``, read left to
    right and top to bottom, so that a gallop's nine drawings stay large on
    a phone; ``axs``, a pair of Axes, puts them all in ``axs[0]`` instead.
    Returns the artists.
    """
    tr = simulate(z, params)
    if axs is not None:
        arts = keyframes(tr, params, ax=axs[0], spacing=spacing)
        axs[0].set_xlabel("keyframes: apex, then every touchdown and lift-off in order")
        arts += plot_footfalls(tr, ax=axs[1])
        axs[0].figure.tight_layout()
        return arts
    times = np.unique(np.r_[0.0, np.sort(tr.event_times)])
    rows = [times[k : k + per_row] for k in range(0, len(times), per_row)]
    fig, axs = plt.subplots(
        len(rows) + 1,
        1,
        figsize=(4.6, 1.05 * len(rows) + 1.9),
        gridspec_kw={"height_ratios": [1.0] * len(rows) + [1.5]},
    )
    arts = []
    for ax, row in zip(axs[:-1], rows, strict=True):
        arts += keyframes(tr, params, ax=ax, times=row, spacing=spacing)
        ax.set_xlim(-1.6, (per_row - 1) * spacing + 1.6)
        ax.set_ylim(-0.3, 1.5)
        ax.set_axis_off()
    axs[0].set_title("keyframes: the apex, then each touchdown and lift-off", fontsize=mpl.rcParams["font.size"])
    arts += plot_footfalls(tr, ax=axs[-1])
    fig.tight_layout(h_pad=0.2)
    return arts


__all__ = [
    "AXIS_LABELS",
    "FAMILY_COLORS",
    "LEG_COLORS",
    "SERIES_COLORS",
    "STABLE_BAND",
    "SUSPENSION_DASHES",
    "STYLE",
    "animate_stride",
    "animate_strides",
    "animation_html",
    "draw_model_diagram",
    "draw_quadruped",
    "family_legend",
    "family_linestyle",
    "gait_sheet",
    "junction_places",
    "keyframes",
    "keyframes_beside",
    "label_family",
    "plot_branches",
    "plot_family",
    "plot_family_ranges",
    "plot_footfalls",
    "plot_legs",
    "stability_runs",
    "suspension_legend",
    "smooth_path",
    "use_style",
    "zoom_inset",
]
