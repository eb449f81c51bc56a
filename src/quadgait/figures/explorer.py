"""The interactive atlas: the branch diagram as SVG with its own small script, for the static HTML book.

:func:`atlas_explorer` returns one self-contained piece of HTML (the drawing,
the data and the script inline: no library, no network, so it works from
``file://``). Pointing at the diagram (mouse or touch) picks the gait
nearest to the pointer on the screen, among the families shown, and the
panel under the diagram gives its family, apex speed, period, duty factors
and largest Floquet multiplier; clicking draws the keyframes of its stride
(the apex, then every touchdown and lift-off). A legend of buttons above
the diagram shows and hides each family.

The script lays the diagram out again for the width it is given, one unit
of the drawing to one CSS pixel, so that its text keeps its size on a phone;
it also places the family and junction labels where they overlap nothing.
The SVG written here is the same layout at the full width, for the moment
before the script runs. Pronking is drawn over ``P2`` and the pace, which
share its line of zero pitch rate. The colours and line styles are the
book's (:mod:`quadgait.figures.plotting`); the drawing is hidden when the
page is printed, where the static figure stands. The markup and style
(``explorer.html``, a ``string.Template``) and the script (``explorer.js``)
are files of the package beside this module.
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
from .plotting import FAMILY_COLORS, _label_spots, family_linestyle, junction_places

#: Axis quantities and their labels, in plain text (SVG has no MathJax).
AXES = {
    "dx": (DX, "apex forward speed [√(g l₀)]"),
    "dphi": (DPHI, "apex pitch rate [√(g/l₀)]"),
    "y": (Y, "apex height [l₀]"),
    "T": (PERIOD, "stride period [√(l₀/g)]"),
}
_W, _H, _KF_H = 720, 430, 110  # the drawing's size in its own units (it scales with the page)
_LEFT, _RIGHT, _TOP, _BOTTOM = 66, 44, 14, 50
#: Families drawn first, so that pronking (``PF``), on the same line of zero pitch rate, is drawn over them.
_UNDER = ("P2", "GP")


def _draw_order(atlas) -> list:
    """The atlas's families in the order they are drawn (and listed in the legend): ``_UNDER`` first."""
    drawn = [lab for lab in ATLAS_FAMILIES if lab in atlas.families]
    return [lab for lab in drawn if lab in _UNDER] + [lab for lab in drawn if lab not in _UNDER]


def _dashes(lab) -> str:
    """The family's line style as an SVG ``stroke-dasharray`` (empty for a solid line), twice matplotlib's."""
    style = family_linestyle(lab)
    return " ".join(f"{2 * d:g}" for d in style[1]) if isinstance(style, tuple) else ""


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


def _data(atlas, params, ix, iy, order):
    points = []
    for lab in order:
        pts = atlas.families[lab]
        mu = atlas.largest_multiplier(lab) if lab in atlas.multipliers else np.full(len(pts), np.nan)
        stable = atlas.stable(lab) if lab in atlas.multipliers else np.zeros(len(pts), bool)
        for k, z in enumerate(pts):
            points.append(
                {
                    "f": lab,
                    "x": float(z[ix]),
                    "y": float(z[iy]),
                    "dx": float(z[DX]),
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

    A legend of buttons shows and hides the families; pointing picks the
    gait nearest to the pointer among the families shown and describes it in
    a panel under the diagram; clicking draws its stride there too.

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

    order = _draw_order(atlas)
    points = _data(atlas, p, ix, iy, order)
    families = _families(atlas, order)
    junctions = _junctions(atlas, ix, iy, order)
    svg = [f'<g class="qg-axes">{_axes(x0, x1, y0, y1, sx, sy, xlabel, ylabel)}</g>']
    svg += [_family(atlas, lab, ix, iy, sx, sy) for lab in order]
    svg += _marks(atlas, order, ix, iy, sx, sy, points, junctions)
    legend = "\n".join(_legend_entry(lab) for lab in ATLAS_FAMILIES if lab in atlas.families)
    axes = {"x": [float(x0), float(x1), xlabel], "y": [float(y0), float(y1), ylabel]}
    data = json.dumps(
        {"legs": list(LEGS), "axes": axes, "families": families, "junctions": junctions, "points": points},
        separators=(",", ":"),
    )
    return _template().substitute(
        id=html.escape(id),
        w=_W,
        h=_H,
        kh=_KF_H,
        legend=legend,
        svg="\n".join(svg),
        data=data,
        script=_resource("explorer.js").replace("ROOT_ID", json.dumps(id)),
    )


def _families(atlas, order) -> list:
    """What the script needs of each family: colour, dashes, its gaits' place in the points, segments, stable ones."""
    out, first = [], 0
    for lab in order:
        n = len(atlas.families[lab])
        stable = atlas.stable(lab) if lab in atlas.multipliers else np.zeros(n, bool)
        out.append(
            {
                "f": lab,
                "color": FAMILY_COLORS[lab],
                "dash": _dashes(lab),
                "first": first,
                "n": n,
                "segs": [[int(a), int(b)] for a, b in atlas.segments[lab]],
                "stable": [int(k) for k in np.flatnonzero(stable)],
            }
        )
        first += n
    return out


def _marks(atlas, order, ix, iy, sx, sy, points, junctions) -> list:
    """The junctions' dots, every gait's dot, then the labels (families' names, junctions' letters), as SVG."""
    svg = ['<g class="qg-junctions">']
    for i, j in enumerate(junctions):
        svg.append(f'<circle cx="{sx(j["x"]):.1f}" cy="{sy(j["y"]):.1f}" r="4" class="qg-junction" data-j="{i}"/>')
    svg.append('</g>\n<g class="qg-pts">')
    for i, q in enumerate(points):
        svg.append(
            f'<circle class="qg-pt" data-i="{i}" cx="{sx(q["x"]):.1f}" cy="{sy(q["y"]):.1f}" r="3"'
            f' fill="{FAMILY_COLORS[q["f"]]}"/>'
        )
    svg.append('</g>\n<g class="qg-labels">')
    spots = _label_spots(atlas, order, ix, iy)  # where the script does not run; it places the labels itself
    for lab in order:
        z = atlas.families[lab][spots[lab]]
        tx, ty = sx(z[ix]) + 5, sy(z[iy]) + 4
        svg.append(
            f'<text x="{tx:.1f}" y="{ty:.1f}" fill="{FAMILY_COLORS[lab]}" class="qg-flabel" data-f="{lab}">{lab}</text>'
        )
    for i, j in enumerate(junctions):
        svg.append(
            f'<text x="{sx(j["x"]) + 5:.1f}" y="{sy(j["y"]) - 5:.1f}" class="qg-jlabel" data-j="{i}">{j["name"]}</text>'
        )
    svg.append("</g>")
    return svg


def _junctions(atlas, ix, iy, drawn) -> list:
    """The named junctions (A to G) between drawn families, each place once, with the pairs that meet there."""
    out = []
    for name, jx, jy in junction_places(atlas, ix, iy, drawn):
        if not name:  # the unnamed ones (where P2 leaves pronking at rest) are not marked
            continue
        pairs = sorted(
            {
                (j.parent, j.child)
                for j in atlas.junctions
                if j.name == name and {j.parent, j.child} <= set(drawn) and np.allclose([j.z[ix], j.z[iy]], [jx, jy])
            }
        )
        out.append({"name": name, "x": float(jx), "y": float(jy), "pairs": [list(pr) for pr in pairs]})
    return out


def _legend_entry(lab) -> str:
    """A button that shows and hides a family: a stretch of its line, in its colour and style, and its label."""
    dash = _dashes(lab)
    dash = f' stroke-dasharray="{dash}"' if dash else ""
    return (
        f'<button type="button" class="qg-key" data-f="{lab}" aria-pressed="true"'
        f' title="show or hide the family {lab}"><svg width="26" height="10" aria-hidden="true">'
        f'<line x1="1" x2="25" y1="5" y2="5" stroke="{FAMILY_COLORS[lab]}" stroke-width="2.5"{dash}/></svg>'
        f"{lab}</button>"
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


def _family(atlas, lab, ix, iy, sx, sy):
    """A family's group: its line (one polyline per segment) and a pale dot under each stable gait."""
    pts, color = atlas.families[lab], FAMILY_COLORS[lab]
    dash = _dashes(lab)
    dash = f' stroke-dasharray="{dash}"' if dash else ""
    stable = atlas.stable(lab) if lab in atlas.multipliers else np.zeros(len(pts), bool)
    out = [f'<g class="qg-fam" data-f="{lab}">']
    for a, b in atlas.segments[lab]:
        xy = " ".join(f"{sx(v[ix]):.1f},{sy(v[iy]):.1f}" for v in pts[a:b])
        out.append(f'<polyline points="{xy}" stroke="{color}"{dash} class="qg-line"/>')
    for k in np.flatnonzero(stable):
        out.append(
            f'<circle cx="{sx(pts[k, ix]):.1f}" cy="{sy(pts[k, iy]):.1f}" r="6" fill="{color}" class="qg-stable"'
            f' data-k="{k}"/>'
        )
    out.append("</g>")
    return "\n".join(out)


@functools.cache
def _resource(name: str) -> str:
    """A file of the explorer kept beside this module (package data): its markup and style, its script."""
    return files(__package__).joinpath(name).read_text(encoding="utf-8").rstrip("\n")


def _template() -> string.Template:
    return string.Template(_resource("explorer.html"))


__all__ = ["AXES", "atlas_explorer"]
