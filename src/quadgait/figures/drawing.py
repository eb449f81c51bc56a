"""The quadruped drawn: one state, keyframes of a stride, the model diagram, and animations.

Stance feet are black and the left legs transparent, as in the paper; a
swinging foot is drawn where the model puts it, also below the ground (the
book's chapter on reproducibility explains why). Every drawing function
takes ``ax=None`` (the current Axes) and returns its artists;
:mod:`quadgait.figures.plotting` re-exports them.
"""

from __future__ import annotations

import base64
import io
import math
import re

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg

from ..model.kinematics import feet, joints
from ..model.params import IS_HIND, as_params
from . import layout


def _ax(ax):
    return plt.gca() if ax is None else ax


def draw_quadruped(
    state, params=None, lengths=None, contacts=None, ax=None, color="#333333", alpha=1.0, ground=True
) -> list:
    """Draw the quadruped in one state: torso, four legs, feet (stance feet black, left legs transparent).

    Parameters
    ----------
    state : array (14,)
        Layout :data:`quadgait.model.layout.STATE_NAMES`.
    params : Params, optional
    lengths : array (4,), optional
        Leg lengths (rest length ``l0`` if omitted).
    contacts : array of bool (4,), optional
        Legs on the ground; their feet are drawn black.
    ax : Axes, optional
        Where to draw (default: the current Axes).

    Returns
    -------
    list of matplotlib artists
    """
    if np.shape(state) != (14,):
        raise ValueError(f"state must have 14 entries (layout STATE_NAMES), got shape {np.shape(state)}")
    ax = _ax(ax)
    p = as_params(params)
    lengths = np.full(4, p.l0) if lengths is None else np.asarray(lengths)
    contacts = np.zeros(4, bool) if contacts is None else np.asarray(contacts, bool)
    hip, shoulder = joints(state, p)
    ft = feet(state, p, lengths)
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


def _around(gap):
    """Sixteen offsets (points) ``gap`` from a point, from the right counter-clockwise."""
    return [
        ((gap * math.cos(a), gap * math.sin(a)), "center", "center")
        for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)
    ]


def draw_model_diagram(params=None, ax=None) -> list:
    """An annotated drawing of the model with the symbols of the parameter table; returns its artists."""
    ax = _ax(ax)
    p = as_params(params)
    s = np.zeros(14)
    s[1], s[2] = 0.95, 0.12
    s[3:7] = [0.35, -0.3, 0.2, -0.1]  # LH, LF, RH, RF
    hip, shoulder = joints(s, p)
    lengths = np.full(4, p.l0)
    lengths[2] = hip[1] / math.cos(s[2] + s[5])  # the right hind foot is on the ground
    arts = draw_quadruped(s, p, lengths, contacts=[False, False, True, False], ax=ax)
    ft = feet(s, p, lengths)
    com = np.array([s[0], s[1]])
    labels = [  # (text, where it points, first offset in points): each goes to the first clear spot near it
        (r"$(x, y)$, $M$, $J$", com, (0, 16)),
        (r"hip", hip, (-22, 4)),
        (r"shoulder", shoulder, (30, -4)),
        (r"$l_b L$", 0.5 * (hip + com), (0, -18)),
        (r"$(1-l_b) L$", 0.5 * (shoulder + com), (0, -18)),
        (r"pitch $\phi$", com, (70, 34)),
        (r"torso length $L$", 0.5 * (hip + shoulder), (0, 44)),
        (r"$l_{RH} < l_0$", 0.5 * (hip + ft[2]), (-30, 0)),
        (r"$\alpha_{RF}$, $\omega^2$", 0.5 * (shoulder + ft[3]), (36, 8)),
        (r"rest length $l_0$", 0.5 * (shoulder + ft[3]), (48, -12)),
        ("stance foot (black)", ft[2], (-40, -22)),
        ("swing foot", ft[3], (34, -22)),
    ]
    for text, xy, off in labels:
        t = ax.annotate(text, xy, xytext=off, textcoords="offset points", fontsize=11, ha="center", va="center")
        gap = max(12.0, float(np.hypot(*off)))
        spots = [(off, "center", "center")] + [
            ((k * dx, k * dy), "center", "center") for k in (0.6, 1.0, 1.5) for (dx, dy), _, _ in _around(gap)
        ]
        arts.append(layout.place_labels(ax, t, [(tuple(xy), o, ha, va) for o, ha, va in spots]))
    note = "\n".join(
        [
            r"hind legs: $k_{\rm hind} = 2k\,k_r/(1+k_r)$",
            r"front legs: $k_{\rm front} = 2k/(1+k_r)$",
            "left legs drawn transparent",
        ]
    )
    arts.append(ax.text(0.0, -0.2, note, fontsize=11, va="top", transform=ax.transAxes))  # below: narrow figures
    # the torso's downward normal, from which the leg angle is measured
    n = np.array([math.sin(s[2]), -math.cos(s[2])])
    arts += ax.plot(*np.c_[shoulder, shoulder + 0.45 * n], color="0.5", ls=":", lw=1)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-0.45, 1.45)
    ax.set_xlabel(r"$x$ [$l_0$]")
    ax.set_ylabel(r"$y$ [$l_0$]")
    return arts


def keyframes(traj, params=None, ax=None, times=None, spacing=None, color="#333333") -> list:
    """Draw the quadruped at several instants of a stride side by side (default: the apex and every event).

    ``spacing`` puts the drawings that far apart along ``x`` (default: where
    the torso is). Returns the artists.
    """
    ax = _ax(ax)
    p = as_params(params)
    arts = []
    for k, (i, on) in enumerate(zip(*traj.keyframe_samples(times), strict=True)):
        st = traj.state[i].copy()
        if spacing is not None:
            st[0] = k * spacing
        arts += draw_quadruped(st, p, traj.leg_lengths[i], on, ax=ax, color=color, ground=k == 0)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x$ [$l_0$]")
    ax.set_ylabel(r"$y$ [$l_0$]")
    return arts


def animate_stride(traj, params=None, frames=60, interval=50, figsize=(6.4, 2.8)):
    """An animation of one stride (use :func:`animation_html` in a notebook); the camera follows the torso.

    Feet are drawn where the model puts them, also when a swinging foot
    passes below the ground (see the book's chapter on reproducibility).
    """
    return animate_strides([traj], params=params, frames=frames, interval=interval, figsize=figsize)


def animate_strides(trajs, params=None, titles=None, frames=60, interval=50, figsize=None):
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
            draw_quadruped(st, p, tr.leg_lengths[i], tr.contacts[i], ax=ax)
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
    anim._qg_frames = (fig, draw, frames)  # for the print strip of animation_html (matplotlib keeps fig privately)
    plt.close(fig)
    return anim


def _svg(path: str, label: str) -> str:
    return (
        f'<svg width="14" height="14" viewBox="0 0 16 16" role="img" aria-label="{label}" '
        f'style="vertical-align: middle"><path d="{path}" fill="currentColor"/></svg>'
    )


#: The player's buttons as inline SVG: no icon font, and no glyph (U+23EE and the like) that a font may lack.
_ICONS = {
    "fast-backward": _svg("M15 2 9 8l6 6zM9 2 3 8l6 6zM1 2h2v12H1z", "first frame"),
    "step-backward": _svg("M14 2 6 8l8 6zM2 2h3v12H2z", "previous frame"),
    "pause": _svg("M3 2h4v12H3zm6 0h4v12H9z", "pause"),
    "play": _svg("M4 2l10 6-10 6z", "play"),
    "play-backward": _svg("M12 2 2 8l10 6z", "play backwards"),
    "step-forward": _svg("M2 2l8 6-8 6zm9 0h3v12h-3z", "next frame"),
    "fast-forward": _svg("M1 2l6 6-6 6zm6 0 6 6-6 6zm6 0h2v12h-2z", "last frame"),
    "minus": _svg("M2 7h12v2H2z", "slower"),
    "plus": _svg("M7 2h2v5h5v2H9v5H7V9H2V7h5z", "faster"),
}


def animation_html(anim, print_frames: int = 6) -> str:
    """``anim.to_jshtml()`` made self-contained, with a strip of its frames for print.

    matplotlib's player links Font Awesome from the internet for its button
    icons; the book must work offline, so the link is dropped and each icon
    replaced by a small inline SVG drawing (Unicode media symbols would need
    a font that has them). After the player comes a strip of
    ``print_frames`` evenly spaced frames (class ``qg-print-only``): the
    book's style sheet shows it instead of the player when a page is
    printed, so the PDF edition has keyframes where the screen has an
    animation. ``print_frames=0`` leaves it out.
    """
    html = anim.to_jshtml()
    html = re.sub(r"<link[^>]*font-awesome[^>]*>", "", html)

    def icon(m):
        names = m.group(1).split()
        if "fa-flip-horizontal" in names:  # "play backwards"
            return _ICONS["play-backward"]
        return _ICONS.get(names[0].removeprefix("fa-"), names[0])

    html = re.sub(r'<i class="fa ([a-z -]+)">\s*</i>', icon, html)
    if print_frames:
        html += _frame_strip(anim, print_frames)
    return html


def _frame_strip(anim, n, columns=3, dpi=72):
    """``n`` evenly spaced frames of a FuncAnimation as one PNG in an <img> (rows of ``columns``)."""
    if not hasattr(anim, "_qg_frames"):  # not one of ours: no strip
        return ""
    fig, draw, total = anim._qg_frames
    canvas = FigureCanvasAgg(fig)  # the figure was closed: draw it off screen
    old_dpi = fig.dpi
    fig.set_dpi(dpi)
    try:
        shots = []
        for k in np.linspace(0, total, n, endpoint=False).astype(int):
            draw(k)
            canvas.draw()
            shots.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    finally:
        fig.set_dpi(old_dpi)
    blank = np.full_like(shots[0], 255)
    shots += [blank] * (-len(shots) % columns)
    rows = [np.concatenate(shots[i : i + columns], axis=1) for i in range(0, len(shots), columns)]
    buf = io.BytesIO()
    plt.imsave(buf, np.concatenate(rows, axis=0), format="png")
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    alt = f"{n} frames of the animation, evenly spaced over its clock, left to right and top to bottom"
    return (
        f'<div class="qg-print-only"><img src="data:image/png;base64,{data}" alt="{alt}" style="max-width:100%"></div>'
    )


__all__ = ["animate_stride", "animate_strides", "animation_html", "draw_model_diagram", "draw_quadruped", "keyframes"]
