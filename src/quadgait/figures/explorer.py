"""The interactive atlas: the branch diagram as SVG with its own small script, for the static HTML book.

:func:`atlas_explorer` returns one self-contained piece of HTML (the drawing,
the data and the script inline: no library, no network, so it works from
``file://``). Hovering a gait shows its family, apex speed, period, duty
factors and largest Floquet multiplier; clicking it draws the keyframes of
its stride (the apex, then every touchdown and lift-off) under the diagram.
The colours and line styles are the book's (:mod:`quadgait.figures.plotting`); the
drawing is hidden when the page is printed, where the static figure stands.
The markup and style (``explorer.html``, a ``string.Template``) and the
script (``explorer.js``) are files of the package beside this module.
"""

from __future__ import annotations

import functools
import html
import json
import math
import string
from importlib.resources import files

import numpy as np

from ..gaits.families import ATLAS_FAMILIES, footfall
from ..model.kinematics import joints
from ..model.layout import DPHI, DX, PERIOD, Y
from ..model.params import LEGS, as_params
from ..stride.trajectory import simulate
from .plotting import FAMILY_COLORS, SUSPENSION_DASHES, _label_spots, junction_places

#: Axis quantities and their labels, in plain text (SVG has no MathJax).
AXES = {
    "dx": (DX, "apex forward speed [√(g l₀)]"),
    "dphi": (DPHI, "apex pitch rate [√(g/l₀)]"),
    "y": (Y, "apex height [l₀]"),
    "T": (PERIOD, "stride period [√(l₀/g)]"),
}
_W, _H, _KF_H = 720, 430, 110  # the drawing's size in its own units (it scales with the page)
_LEFT, _RIGHT, _TOP, _BOTTOM = 66, 44, 14, 50


def _ticks(lo, hi, n=6):
    step = 10 ** math.floor(math.log10((hi - lo) / n))
    step *= min((m for m in (1, 2, 2.5, 5, 10) if (hi - lo) / (m * step) <= n), default=10)
    return [k * step for k in range(math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9) + 1)]


def _poses(z, params):
    """The keyframes of a gait's stride: per pose hip, shoulder, four feet (x relative to the torso), contacts."""
    tr = simulate(z, params)
    idx, on = tr.keyframe_samples()
    out = []
    for i, c in zip(idx, on, strict=True):
        s = tr.state[i]
        hip, shoulder = joints(s, params)
        xy = np.r_[hip, shoulder, tr.foot[i].ravel()]
        xy[0::2] -= s[0]
        out.append([round(float(v), 3) for v in xy] + [int(sum(1 << k for k in range(4) if c[k]))])
    return out


def _data(atlas, params, ix, iy, sx, sy):
    points = []
    for lab in ATLAS_FAMILIES:
        if lab not in atlas.families:
            continue
        pts = atlas.families[lab]
        mu = atlas.largest_multiplier(lab) if lab in atlas.multipliers else np.full(len(pts), np.nan)
        stable = atlas.stable(lab) if lab in atlas.multipliers else np.zeros(len(pts), bool)
        for k, z in enumerate(pts):
            points.append(
                {
                    "f": lab,
                    "px": round(sx(z[ix]), 1),
                    "py": round(sy(z[iy]), 1),
                    "dx": round(float(z[DX]), 4),
                    "T": round(float(z[PERIOD]), 4),
                    "dphi": round(float(z[DPHI]), 4),
                    "duty": [round(float(d), 3) for d in footfall(z)["duty"]],
                    "mu": None if np.isnan(mu[k]) else round(float(mu[k]), 4),
                    "st": bool(stable[k]),
                    "k": _poses(z, params),
                }
            )
    return points


def atlas_explorer(atlas, params=None, x="dx", y="dphi", id="qg-atlas") -> str:
    """The atlas as an interactive diagram in the plane of two apex quantities; returns HTML.

    Parameters
    ----------
    atlas : Atlas
        With its multipliers (``atlas.multipliers``) if the largest one is to be shown.
    params : Params, optional
        The body (default: the atlas's).
    x, y : str
        ``"dx"``, ``"dphi"``, ``"y"`` or ``"T"``.
    id : str
        The HTML id of the diagram (one per page).

    Display it in a notebook with ``IPython.display.HTML``.
    """
    for name in (x, y):
        if name not in AXES:
            raise ValueError(f"an axis must be one of {', '.join(AXES)}, got {name!r}")
    if not atlas.families:
        raise ValueError("the atlas has no families to draw")
    p = as_params(atlas.params if params is None else params)
    (ix, xlabel), (iy, ylabel) = AXES[x], AXES[y]
    allpts = np.vstack(list(atlas.families.values()))
    (x0, x1), (y0, y1) = ((allpts[:, i].min(), allpts[:, i].max()) for i in (ix, iy))
    x0, x1 = x0 - 0.03 * (x1 - x0), x1 + 0.03 * (x1 - x0)
    y0, y1 = y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0)

    def sx(v):
        return _LEFT + (v - x0) / (x1 - x0) * (_W - _LEFT - _RIGHT)

    def sy(v):
        return _H - _BOTTOM - (v - y0) / (y1 - y0) * (_H - _TOP - _BOTTOM)

    svg = [_axes(x0, x1, y0, y1, sx, sy, xlabel, ylabel)]
    drawn = [lab for lab in ATLAS_FAMILIES if lab in atlas.families]
    spots = _label_spots(atlas, drawn, ix, iy)
    for lab in drawn:
        svg.append(_family(atlas, lab, ix, iy, sx, sy, spots[lab]))
    for name, jx, jy in junction_places(atlas, ix, iy, drawn):
        if not name:  # only the named junctions (A to G) are marked here
            continue
        svg.append(f'<circle cx="{sx(jx):.1f}" cy="{sy(jy):.1f}" r="4" class="qg-junction"/>')
        svg.append(f'<text x="{sx(jx) + 5:.1f}" y="{sy(jy) - 5:.1f}" class="qg-jlabel">{name}</text>')
    points = _data(atlas, p, ix, iy, sx, sy)
    for i, q in enumerate(points):
        svg.append(
            f'<circle class="qg-pt" data-i="{i}" cx="{q["px"]}" cy="{q["py"]}" r="3" fill="{FAMILY_COLORS[q["f"]]}"/>'
        )
    data = json.dumps({"legs": list(LEGS), "points": points}, separators=(",", ":"))
    return _template().substitute(
        id=html.escape(id),
        w=_W,
        h=_H,
        kh=_KF_H,
        svg="\n".join(svg),
        data=data,
        script=_resource("explorer.js").replace("ROOT_ID", json.dumps(id)),
    )


def _axes(x0, x1, y0, y1, sx, sy, xlabel, ylabel):
    out = [
        f'<rect x="{_LEFT}" y="{_TOP}" width="{_W - _LEFT - _RIGHT}" height="{_H - _TOP - _BOTTOM}" class="qg-frame"/>'
    ]
    for v in _ticks(x0, x1):
        out.append(f'<line x1="{sx(v):.1f}" x2="{sx(v):.1f}" y1="{_TOP}" y2="{_H - _BOTTOM}" class="qg-grid"/>')
        out.append(f'<text x="{sx(v):.1f}" y="{_H - _BOTTOM + 18}" text-anchor="middle">{v:g}</text>')
    for v in _ticks(y0, y1):
        out.append(f'<line x1="{_LEFT}" x2="{_W - _RIGHT}" y1="{sy(v):.1f}" y2="{sy(v):.1f}" class="qg-grid"/>')
        out.append(f'<text x="{_LEFT - 6}" y="{sy(v) + 4:.1f}" text-anchor="end">{v:g}</text>')
    out.append(f'<text x="{(_LEFT + _W - _RIGHT) / 2}" y="{_H - 10}" text-anchor="middle">{xlabel}</text>')
    mid = (_TOP + _H - _BOTTOM) / 2
    out.append(f'<text transform="translate(16 {mid}) rotate(-90)" text-anchor="middle">{ylabel}</text>')
    return "\n".join(out)


def _family(atlas, lab, ix, iy, sx, sy, spot):
    pts, color = atlas.families[lab], FAMILY_COLORS[lab]
    style = SUSPENSION_DASHES[lab[-1]]
    dashes = style[1] if isinstance(style, tuple) else ()
    dash = f' stroke-dasharray="{" ".join(f"{2 * d:g}" for d in dashes)}"' if dashes else ""
    stable = atlas.stable(lab) if lab in atlas.multipliers else np.zeros(len(pts), bool)
    out = []
    for a, b in atlas.segments[lab]:
        xy = " ".join(f"{sx(v[ix]):.1f},{sy(v[iy]):.1f}" for v in pts[a:b])
        out.append(f'<polyline points="{xy}" stroke="{color}"{dash} class="qg-line"/>')
    for k in np.flatnonzero(stable):
        out.append(
            f'<circle cx="{sx(pts[k, ix]):.1f}" cy="{sy(pts[k, iy]):.1f}" r="6" fill="{color}" class="qg-stable"/>'
        )
    tx, ty = sx(pts[spot, ix]) + 5, sy(pts[spot, iy]) + 4
    out.append(f'<text x="{tx:.1f}" y="{ty:.1f}" fill="{color}" class="qg-flabel">{lab}</text>')
    return "\n".join(out)


@functools.cache
def _resource(name: str) -> str:
    """A file of the explorer kept beside this module (package data): its markup and style, its script."""
    return files(__package__).joinpath(name).read_text(encoding="utf-8").rstrip("\n")


def _template() -> string.Template:
    return string.Template(_resource("explorer.html"))


__all__ = ["AXES", "atlas_explorer"]
