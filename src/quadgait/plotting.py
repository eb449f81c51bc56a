"""Figures: branch diagrams, footfalls, leg traces, gait sheets; every function takes ``ax=None``, returns artists.

One colour per gait family (:data:`FAMILY_COLORS`), the same in every figure
of the book, and one line style for stability (:data:`STABILITY_STYLES`):
stable gaits solid, unstable gaits dotted (from the Floquet multipliers the
atlas stores). Every branch diagram goes through :func:`plot_family`.
:func:`use_style` sets the book's matplotlib style. The drawings of the
quadruped itself and the animations are in :mod:`quadgait.drawing` and
re-exported here. Only these two modules import matplotlib.
"""

from __future__ import annotations

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from .drawing import _ax, animate_stride, animate_strides, animation_html, draw_model_diagram, draw_quadruped, keyframes
from .gaits import FAMILIES
from .layout import DPHI, DX, PERIOD, Y
from .params import IS_HIND, LEGS
from .trajectory import simulate

#: One colour per gait family, used in every figure.
FAMILY_COLORS = {
    "PF": "#1f4e9c",  # blue
    "BG": "#f28e2b",  # orange
    "BE": "#d62728",  # red
    "HG": "#b5a000",  # olive yellow
    "HE": "#e8b820",  # gold
    "FG": "#2ca02c",  # green
    "FE": "#17a2a8",  # teal
    "GG": "#7b4fa3",  # purple
    "GE": "#d46fb8",  # pink
}
#: Line style by stability (stable parts of a family solid, unstable parts dotted).
STABILITY_STYLES = {True: "-", False: ":"}
#: Colours of the four legs in time-series plots (LH, LF, RH, RF).
LEG_COLORS = {"LH": "#444444", "LF": "#c44e52", "RH": "#8c8c8c", "RF": "#f0a0a0"}

STYLE = {
    "figure.figsize": (7.0, 3.6),
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "font.size": 11,
    "axes.titlesize": 11,
    "axes.labelsize": 11,
    "legend.fontsize": 9,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.8,
    "animation.embed_limit": 30.0,
}


def use_style():
    """Apply the book's matplotlib style (fonts readable at the page width, light grid)."""
    mpl.rcParams.update(STYLE)


def family_legend(labels=FAMILIES, ax=None, stability=True, **kw):
    """A legend with one colour entry per family label and (if ``stability``) the two line styles; returns it."""
    ax = _ax(ax)
    handles = [Line2D([], [], color=FAMILY_COLORS[lab], label=lab) for lab in labels]
    if stability:
        handles += [
            Line2D([], [], color="0.35", ls=STABILITY_STYLES[True], label="stable"),
            Line2D([], [], color="0.35", ls=STABILITY_STYLES[False], label="unstable"),
        ]
    return ax.legend(handles=handles, **kw)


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
    """Draw one family of ``atlas`` in its colour, stable parts solid and unstable parts dotted.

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
        Split the line by stability (needs ``atlas.multipliers``); if False
        or unavailable, the family is drawn solid.

    Each branch piece (``atlas.segments``) is drawn separately; where the
    stability changes between two points, the line changes style halfway
    between them.

    Returns
    -------
    list of Line2D
    """
    if label not in atlas.families:
        raise ValueError(f"family {label!r} is not in this atlas (it has {', '.join(atlas.families)})")
    ax = _ax(ax)
    pts = atlas.families[label]
    if values is None:
        _check_axes(x, y)
        xs, ys = pts[:, _INDEX[x]], pts[:, _INDEX[y]]
    else:
        xs, ys = (np.asarray(v, dtype=float) for v in values)
        if xs.shape != (len(pts),) or ys.shape != (len(pts),):
            raise ValueError(f"values must be two arrays of {len(pts)} entries (one per point of {label})")
    flags = atlas.stable(label) if stability and label in atlas.multipliers else np.ones(len(pts), dtype=bool)
    kw.setdefault("color", FAMILY_COLORS[label])
    arts = []
    for a, b in atlas.segments[label]:
        for i, j, st in stability_runs(flags[a:b]):
            i, j = a + i, a + j
            px, py = list(xs[i:j]), list(ys[i:j])
            if i > a:  # start halfway from the previous point
                px.insert(0, 0.5 * (xs[i - 1] + xs[i]))
                py.insert(0, 0.5 * (ys[i - 1] + ys[i]))
            if j < b:  # end halfway to the next point
                px.append(0.5 * (xs[j - 1] + xs[j]))
                py.append(0.5 * (ys[j - 1] + ys[j]))
            (line,) = ax.plot(px, py, ls=STABILITY_STYLES[st], **kw)
            arts.append(line)
    return arts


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


def plot_branches(atlas, ax=None, x="dx", y="dphi", families=None, junctions=True, legend=True, **kw):
    """Draw the atlas's families in the plane of two apex quantities (``"dx"``, ``"dphi"``, ``"y"``, ``"T"``).

    Each family in its colour, stable parts solid and unstable parts dotted
    (:func:`plot_family`); junctions are black dots labelled with their
    letter.

    Returns
    -------
    list of matplotlib artists
    """
    _check_axes(x, y)
    ax = _ax(ax)
    ix, iy = _INDEX[x], _INDEX[y]
    arts = []
    for lab in families or FAMILIES:
        if lab not in atlas.families:
            continue
        arts += plot_family(atlas, lab, ax, x=x, y=y, **kw)
    if junctions:
        seen = set()
        for j in atlas.junctions:
            if families and not ({j.parent, j.child} & set(families)):
                continue
            key = (j.name, round(j.z[ix], 6), round(j.z[iy], 6))
            if key in seen:
                continue
            seen.add(key)
            arts.append(ax.plot(j.z[ix], j.z[iy], "o", color="k", ms=5, zorder=5)[0])
            if j.name:
                arts.append(ax.annotate(j.name, (j.z[ix], j.z[iy]), xytext=(4, 4), textcoords="offset points"))
    ax.set_xlabel(AXIS_LABELS[x])
    ax.set_ylabel(AXIS_LABELS[y])
    if legend:
        present = [lab for lab in (families or FAMILIES) if lab in atlas.families]
        arts.append(family_legend(present, ax=ax, ncol=3, loc="best"))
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
                arts.append(ax.plot([x, x], [lo, hi], color=FAMILY_COLORS[lab], lw=2.2, solid_capstyle="butt")[0])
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
    ax.legend(ncol=4, loc="best")
    return arts


def gait_sheet(z, params=None, axs=None, spacing=2.3) -> list:
    """One gait on a page: keyframes of its stride above its footfall diagram.

    The keyframes are the apex and every touchdown and lift-off in order
    (:func:`keyframes`), ``spacing`` apart; the footfall diagram is
    :func:`plot_footfalls`. ``axs`` is a pair of Axes (default: a new
    figure, 9 x 4.6 inches). Returns the artists.
    """
    if axs is None:
        fig, axs = plt.subplots(2, 1, figsize=(9, 4.6), gridspec_kw={"height_ratios": [2.2, 1]})
    tr = simulate(z, params)
    arts = keyframes(tr, params, ax=axs[0], spacing=spacing)
    axs[0].set_xlabel("keyframes: apex, then every touchdown and lift-off in order")
    arts += plot_footfalls(tr, ax=axs[1])
    axs[0].figure.tight_layout()
    return arts


__all__ = [
    "AXIS_LABELS",
    "FAMILY_COLORS",
    "LEG_COLORS",
    "STABILITY_STYLES",
    "STYLE",
    "animate_stride",
    "animate_strides",
    "animation_html",
    "draw_model_diagram",
    "draw_quadruped",
    "family_legend",
    "gait_sheet",
    "keyframes",
    "plot_branches",
    "plot_family",
    "plot_family_ranges",
    "plot_footfalls",
    "plot_legs",
    "stability_runs",
    "use_style",
]
