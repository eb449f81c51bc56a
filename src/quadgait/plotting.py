"""Figures and animations. Every function draws on a given Axes (or makes one) and returns its artists.

One colour per gait family (:data:`FAMILY_COLORS`), the same in every figure
of the book, and one line style for stability (:data:`STABILITY_STYLES`):
stable gaits solid, unstable gaits dotted (from the Floquet multipliers the
atlas stores). Every branch diagram goes through :func:`plot_family`.
:func:`use_style` sets the book's matplotlib style. Only this module imports
matplotlib.
"""

from __future__ import annotations

import math

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation
from matplotlib.lines import Line2D

from .gaits import FAMILIES
from .params import IS_HIND, LEGS, as_params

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
#: Line style by stability: stable parts of a family solid, unstable parts dotted.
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


def _ax(ax):
    return plt.gca() if ax is None else ax


def family_legend(ax, labels=FAMILIES, stability=True, **kw):
    """A legend with one colour entry per family label and (if ``stability``) the two line styles."""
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
    ax = _ax(ax)
    pts = atlas.families[label]
    if values is None:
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
_INDEX = {"dx": 0, "y": 1, "dphi": 4, "T": 21}


def plot_branches(atlas, ax=None, x="dx", y="dphi", families=None, junctions=True, legend=True, **kw):
    """Draw the atlas's families in the plane of two apex quantities (``"dx"``, ``"dphi"``, ``"y"``, ``"T"``).

    Each family in its colour, stable parts solid and unstable parts dotted
    (:func:`plot_family`); junctions are black dots labelled with their
    letter.

    Returns
    -------
    list of matplotlib artists
    """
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
        arts.append(family_legend(ax, present, ncol=3, loc="best"))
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
                lo, hi = pts[i:j, 0].min(), pts[i:j, 0].max()
                arts.append(ax.plot([x, x], [lo, hi], color=FAMILY_COLORS[lab], lw=2.2, solid_capstyle="butt")[0])
            if a.multipliers:
                st = a.stable(lab)
                if st.any():
                    arts.append(ax.plot(np.full(st.sum(), x), pts[st, 0], "o", color="k", ms=2.5, zorder=5)[0])
    ax.set_xticks(values)
    ax.set_ylabel(AXIS_LABELS["dx"])
    return arts


# --------------------------------------------------------------------------- the quadruped


def joints(state, params=None):
    """Hip and shoulder positions ``(2, 2)`` of a state (layout ``STATE_NAMES``)."""
    p = as_params(params)
    x, y, phi = state[0], state[1], state[2]
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[x - p.lb * p.L * c, y - p.lb * p.L * s], [x + (1 - p.lb) * p.L * c, y + (1 - p.lb) * p.L * s]])


def feet(state, lengths, params=None):
    """Foot positions ``(4, 2)`` for leg lengths ``lengths`` (4,), in LEGS order."""
    hip, shoulder = joints(state, params)
    out = np.empty((4, 2))
    for i in range(4):
        j = hip if IS_HIND[i] else shoulder
        th = state[2] + state[3 + i]
        out[i] = j + lengths[i] * np.array([math.sin(th), -math.cos(th)])
    return out


def draw_quadruped(ax, state, lengths=None, contacts=None, params=None, color="#333333", alpha=1.0, ground=True):
    """Draw the quadruped in one state: torso, four legs, feet (stance feet black, left legs transparent).

    Parameters
    ----------
    state : array (14,)
        Layout :data:`quadgait.STATE_NAMES`.
    lengths : array (4,), optional
        Leg lengths (rest length ``l0`` if omitted).
    contacts : array of bool (4,), optional
        Legs on the ground; their feet are drawn black.
    """
    p = as_params(params)
    lengths = np.full(4, p.l0) if lengths is None else np.asarray(lengths)
    contacts = np.zeros(4, bool) if contacts is None else np.asarray(contacts, bool)
    hip, shoulder = joints(state, p)
    ft = feet(state, lengths, p)
    arts = []
    # right legs first (behind), then torso, then left legs (transparent, in front), as in the paper
    order = [2, 3, 0, 1]
    for i in order[:2]:
        arts += _leg(ax, hip if IS_HIND[i] else shoulder, ft[i], contacts[i], color, alpha)
    arts += ax.plot(
        [hip[0], shoulder[0]], [hip[1], shoulder[1]], color=color, lw=5, alpha=alpha, solid_capstyle="round"
    )
    arts += ax.plot(state[0], state[1], "o", ms=5, mfc="white", mec=color, alpha=alpha)
    for i in order[2:]:
        arts += _leg(ax, hip if IS_HIND[i] else shoulder, ft[i], contacts[i], color, 0.35 * alpha)
    if ground:
        arts.append(ax.axhline(0.0, color="#8b6f47", lw=1.2, zorder=0))
    return arts


def _leg(ax, joint, foot, stance, color, alpha):
    line = ax.plot([joint[0], foot[0]], [joint[1], foot[1]], color=color, lw=2, alpha=alpha)
    dot = ax.plot(foot[0], foot[1], "o", ms=6, color="k" if stance else "white", mec=color, alpha=alpha)
    return line + dot


def draw_model_diagram(ax=None, params=None):
    """An annotated drawing of the model with the symbols of the parameter table."""
    ax = _ax(ax)
    p = as_params(params)
    s = np.zeros(14)
    s[1], s[2] = 0.95, 0.12
    s[3:7] = [0.35, -0.3, 0.2, -0.1]  # LH, LF, RH, RF
    hip, shoulder = joints(s, p)
    lengths = np.full(4, p.l0)
    lengths[2] = hip[1] / math.cos(s[2] + s[5])  # the right hind foot is on the ground
    arts = draw_quadruped(ax, s, lengths, contacts=[False, False, True, False], params=p)
    ft = feet(s, lengths, p)
    kw = dict(fontsize=11, ha="center", textcoords="offset points")
    com = (s[0], s[1])
    arts.append(ax.annotate(r"$(x, y)$, $M$, $J$", com, xytext=(0, 16), **kw))
    arts.append(ax.annotate(r"hip", hip, xytext=(-22, 4), **kw))
    arts.append(ax.annotate(r"shoulder", shoulder, xytext=(36, -4), **kw))
    arts.append(ax.annotate(r"$l_b L$", 0.5 * (hip + np.array(com)), xytext=(0, -18), **kw))
    arts.append(ax.annotate(r"$(1-l_b) L$", 0.5 * (shoulder + np.array(com)), xytext=(0, -18), **kw))
    arts.append(ax.annotate(r"pitch $\phi$", com, xytext=(70, 34), **kw))
    arts.append(ax.annotate(r"torso length $L$", 0.5 * (hip + shoulder), xytext=(0, 44), **kw))
    arts.append(ax.annotate(r"$l_{RH} < l_0$", 0.5 * (hip + ft[2]), xytext=(-30, 0), **kw))
    arts.append(ax.annotate(r"$\alpha_{RF}$, $\omega^2$", 0.5 * (shoulder + ft[3]), xytext=(36, 8), **kw))
    arts.append(ax.annotate(r"rest length $l_0$", 0.5 * (shoulder + ft[3]), xytext=(48, -12), **kw))
    arts.append(ax.annotate("stance foot (black)", ft[2], xytext=(-40, -22), **kw))
    arts.append(ax.annotate("swing foot", ft[3], xytext=(34, -22), **kw))
    note = "\n".join(
        [
            r"hind legs: $k_{\rm hind} = 2k\,k_r/(1+k_r)$",
            r"front legs: $k_{\rm front} = 2k/(1+k_r)$",
            "left legs drawn transparent",
        ]
    )
    arts.append(ax.text(1.03, 0.98, note, fontsize=10, va="top", transform=ax.transAxes))
    # the torso's downward normal, from which the leg angle is measured
    n = np.array([math.sin(s[2]), -math.cos(s[2])])
    arts += ax.plot(*np.c_[shoulder, shoulder + 0.45 * n], color="0.5", ls=":", lw=1)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-0.25, 1.45)
    ax.set_xlabel(r"$x$ [$l_0$]")
    ax.set_ylabel(r"$y$ [$l_0$]")
    return arts


def keyframes(ax, traj, params=None, times=None, spacing=None, color="#333333"):
    """Draw the quadruped at several instants of a stride side by side (default: events and apex)."""
    p = as_params(params)
    if times is None:
        times = np.unique(np.r_[0.0, np.sort(traj.event_times)])
    arts = []
    for k, t in enumerate(times):
        i = int(np.searchsorted(traj.t, t, side="right") - 1)
        st = traj.state[i].copy()
        # at an event the sample appears twice: a foot on the ground on either side counts as stance
        on = traj.contacts[i] | (traj.contacts[i - 1] if i > 0 and traj.t[i - 1] == traj.t[i] else False)
        if spacing is not None:
            st[0] = k * spacing
        arts += draw_quadruped(ax, st, traj.leg_lengths[i], on, p, color=color, ground=k == 0)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x$ [$l_0$]")
    ax.set_ylabel(r"$y$ [$l_0$]")
    return arts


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


def animate_stride(traj, params=None, frames=60, interval=50, figsize=(6.4, 2.8)):
    """An animation of one stride (use :func:`animation_html` in a notebook); the camera follows the torso.

    Feet are drawn where the model puts them, also when a swinging foot
    passes below the ground (see the book's chapter on reproducibility).
    """
    return animate_strides([traj], params=params, frames=frames, interval=interval, figsize=figsize)


def animate_strides(trajs, titles=None, params=None, frames=60, interval=50, figsize=None):
    """Several trajectories animated side by side on a common clock, each with its own camera.

    The clock runs from 0 to the shortest trajectory's duration. With one
    trajectory this is :func:`animate_stride` (its clock shown as ``t/T``).
    ``params`` is one :class:`quadgait.Params` for all, or one per trajectory.
    """
    trajs = list(trajs)
    n = len(trajs)
    if n == 0:
        raise ValueError("animate_strides needs at least one trajectory")
    if titles is not None and len(titles) != n:
        raise ValueError(f"titles must have one entry per trajectory ({n}), got {len(titles)}")
    ps = list(params) if isinstance(params, (list, tuple)) else [params] * n
    ps = [as_params(q) for q in ps]
    fig, axs = plt.subplots(1, n, figsize=figsize or (6.4 if n == 1 else 4.2 * n, 2.8), squeeze=False)
    axs = axs[0]
    duration = min(tr.T for tr in trajs)
    times = np.linspace(0.0, duration, frames, endpoint=False)

    def draw(k):
        arts = []
        for m, (ax, tr, p) in enumerate(zip(axs, trajs, ps, strict=True)):
            ax.clear()
            i = int(np.searchsorted(tr.t, times[k], side="right") - 1)
            st = tr.state[i]
            draw_quadruped(ax, st, tr.leg_lengths[i], tr.contacts[i], p)
            ax.set_xlim(st[0] - 1.6, st[0] + 1.6)
            ax.set_ylim(-0.3, 1.5)
            ax.set_aspect("equal")
            ax.set_xlabel(r"$x$ [$l_0$]")
            if m == 0:
                ax.set_ylabel(r"$y$ [$l_0$]")
            clock = f"t/T = {times[k] / tr.T:.2f}" if n == 1 else f"t = {times[k]:.2f}"
            ax.text(0.02, 0.92, clock, transform=ax.transAxes)
            if titles is not None:
                ax.set_title(titles[m], fontsize=10)
            arts += ax.get_children()
        return arts

    # fixed margins (the axes are redrawn every frame): room for the axis labels and titles
    fig.subplots_adjust(left=0.1 if n == 1 else 0.07, right=0.98, bottom=0.2, top=0.86 if titles else 0.95, wspace=0.2)
    anim = animation.FuncAnimation(fig, draw, frames=frames, interval=interval, blit=False)
    plt.close(fig)
    return anim


_ICONS = {
    "fast-backward": "&#x23EE;",
    "step-backward": "&#x23F4;&#x23F4;",
    "pause": "&#x23F8;",
    "play": "&#x25B6;",
    "step-forward": "&#x23F5;&#x23F5;",
    "fast-forward": "&#x23ED;",
    "minus": "&#x2212;",
    "plus": "+",
}


def animation_html(anim) -> str:
    """``anim.to_jshtml()`` made self-contained: no icon font from a CDN, Unicode symbols on the buttons.

    matplotlib's player links Font Awesome from the internet for its button
    icons; the book must work offline, so the link is dropped and each icon
    replaced by a symbol.
    """
    import re

    html = anim.to_jshtml()
    html = re.sub(r"<link[^>]*font-awesome[^>]*>", "", html)

    def icon(m):
        names = m.group(1).split()
        if "fa-flip-horizontal" in names:  # "play backwards"
            return "&#x25C0;"
        return _ICONS.get(names[0].removeprefix("fa-"), names[0])

    return re.sub(r'<i class="fa ([a-z -]+)">\s*</i>', icon, html)


__all__ = [
    "AXIS_LABELS",
    "animation_html",
    "FAMILY_COLORS",
    "STABILITY_STYLES",
    "LEG_COLORS",
    "animate_stride",
    "animate_strides",
    "draw_model_diagram",
    "draw_quadruped",
    "family_legend",
    "feet",
    "joints",
    "keyframes",
    "stability_runs",
    "plot_branches",
    "plot_family",
    "plot_family_ranges",
    "plot_footfalls",
    "plot_legs",
    "use_style",
]
