"""Where a figure's words go: a check that no label covers data or another label, and placement that keeps it so.

Every figure of the package and of the book is held to one rule, checked
from the drawn artists' extents (:func:`collisions`):

- no two text boxes overlap (labels, annotations, legends, titles, axis
  labels and tick labels, across all the figure's axes);
- no label, legend or inset covers data: a curve or its markers, a bar, a
  patch, a point of a scatter (contour lines and heat maps are the
  background their labels are meant to sit on, and are not data here);
- no leader line (an annotation's arrow) crosses data away from the
  point it leads to.

The figures keep to it by placing their words when they are drawn, not
when they are made, since only then are the axes' limits and the figure's
layout final: :func:`place_labels` moves each text among candidate spots
until it collides with nothing, and :func:`place_legend` tries the
corners and edges of the axes before it puts the legend below them. An
artist meant to sit on data (a letter on its junction's dot is placed
beside it, so there is none in the package) can be exempted with
:func:`allow_overlap`.
"""

from __future__ import annotations

import itertools

import numpy as np
from matplotlib.artist import Artist
from matplotlib.collections import Collection, LineCollection, PathCollection, PolyCollection, QuadMesh
from matplotlib.contour import ContourSet
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.path import Path
from matplotlib.text import Annotation, Text
from matplotlib.transforms import Bbox

#: How far apart (display pixels) two boxes, or a box and a curve, must be to count as clear.
PAD_PX = 1.0
#: The part of a leader line next to the point it leads to (display pixels) that may touch data.
LEADER_END_PX = 8.0
_FREE = "_qg_overlap_ok"
_AXIS_WORDS = ("title ", "axis label ", "tick label ")


def allow_overlap(artist: Artist) -> Artist:
    """Mark ``artist`` as meant to lie on data (or data meant to lie under words): :func:`collisions` skips it."""
    setattr(artist, _FREE, True)
    return artist


def _free(artist) -> bool:
    return bool(getattr(artist, _FREE, False))


def _all_axes(fig) -> list:
    """The figure's axes and, after each, its inset axes (``ax.inset_axes`` keeps those out of ``fig.axes``)."""
    out = []

    def add(ax):
        out.append(ax)
        for child in getattr(ax, "child_axes", []):
            child._qg_parent = ax
            add(child)

    for ax in fig.axes:
        add(ax)
    return out


def _renderer(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _text_box(t: Text, renderer):
    """The window extent of a text's words (an annotation's arrow left out), or None if it shows nothing."""
    if not t.get_visible() or not t.get_text().strip() or _free(t):
        return None
    if isinstance(t, Annotation):
        t.update_positions(renderer)  # where its offset puts it now
    return Text.get_window_extent(t, renderer)


def _labels(fig, renderer) -> list:
    """``(name, bbox, artist)`` for every word box of the figure: texts, legends, titles, axis and tick labels."""
    out = []
    for t in fig.texts:
        b = _text_box(t, renderer)
        if b is not None:
            out.append((f"figure text {t.get_text()!r}", b, t))
    for leg in fig.legends:
        if leg.get_visible() and not _free(leg):
            out.append(("figure legend", leg.get_window_extent(renderer), leg))
    for ax in _all_axes(fig):
        if not ax.get_visible():
            continue
        contour_words = {id(t) for c in ax.collections if isinstance(c, ContourSet) for t in c.labelTexts}
        for t in ax.texts:
            if id(t) in contour_words:
                continue
            b = _text_box(t, renderer)
            if b is not None:
                out.append((f"label {t.get_text()!r}", b, t))
        leg = ax.get_legend()
        if leg is not None and leg.get_visible() and not _free(leg):
            out.append(("legend", leg.get_window_extent(renderer), leg))
        for t in (ax.title, ax._left_title, ax._right_title):
            b = _text_box(t, renderer)
            if b is not None:
                out.append((f"title {t.get_text()!r}", b, t))
        if not ax.axison:  # no axis drawn: no axis labels, no tick labels
            continue
        for t in (ax.xaxis.label, ax.yaxis.label):
            b = _text_box(t, renderer)
            if b is not None:
                out.append((f"axis label {t.get_text()!r}", b, t))
        for axis in (ax.xaxis, ax.yaxis):
            if not axis.get_visible():
                continue
            lo, hi = sorted(axis.get_view_interval())
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if not lo - 1e-9 * (hi - lo) <= tick.get_loc() <= hi + 1e-9 * (hi - lo):
                    continue
                for t in (tick.label1, tick.label2):
                    b = _text_box(t, renderer)
                    if b is not None:
                        out.append((f"tick label {t.get_text()!r}", b, t))
    return out


def _insets(fig, renderer) -> list:
    """``(name, bbox, inset)`` for every axes that lies inside another axes: it covers its parent's data."""
    out = []
    for inset in _all_axes(fig):
        parent = getattr(inset, "_qg_parent", None)
        if parent is None or _free(inset) or not inset.get_visible():
            continue
        box = _drawn_extent(inset, renderer) if not inset.axison else inset.get_window_extent(renderer)
        if box is not None:
            out.append((f"inset at {tuple(np.round(inset.get_position().bounds, 2))}", box, inset, parent))
    return out


def _drawn_extent(ax, renderer):
    """The union of what an axis-less axes draws (its keyframes, say), or None if nothing."""
    boxes = [a.get_window_extent(renderer) for a in _data_artists(ax)]
    boxes = [b for b in boxes if np.all(np.isfinite(b.extents)) and b.width > 0 and b.height > 0]
    return Bbox.union(boxes) if boxes else None


def _data_artists(ax) -> list:
    """The artists of ``ax`` that show data (lines, markers, bars, patches, scatters), not background."""
    out = []
    for a in itertools.chain(ax.lines, ax.collections, ax.patches):
        if not a.get_visible() or _free(a):
            continue
        if isinstance(a, QuadMesh | ContourSet):  # a heat map or contours: the background words sit on
            continue
        out.append(a)
    return out


def _paths(artist) -> list:
    """``(path, filled, marker_radius_px)`` of a data artist, in display coordinates."""
    if isinstance(artist, Line2D):
        xy = artist.get_transform().transform(np.column_stack(artist.get_data(orig=False)).astype(float))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        out = []
        if artist.get_linestyle() not in ("None", "none", "", " ") and len(xy) > 1:
            out.append((Path(xy), False, 0.0))
        if artist.get_marker() not in ("None", "none", "", " ", None) and len(xy):
            r = 0.5 * artist.get_markersize() * artist.figure.dpi / 72.0
            out += [(Path(p[None, :]), False, r) for p in xy]
        return out
    if isinstance(artist, PathCollection):
        offsets = artist.get_offset_transform().transform(np.asarray(artist.get_offsets(), dtype=float))
        sizes = artist.get_sizes()
        r = 0.5 * np.sqrt(float(np.max(sizes))) * artist.figure.dpi / 72.0 if len(sizes) else 3.0
        return [(Path(p[None, :]), False, r) for p in offsets if np.all(np.isfinite(p))]
    if isinstance(artist, Collection):
        filled = isinstance(artist, PolyCollection) or not isinstance(artist, LineCollection)
        tr = artist.get_transform()
        return [(tr.transform_path(p), filled, 0.0) for p in artist.get_paths() if len(p.vertices)]
    if isinstance(artist, Patch):
        return [(artist.get_transform().transform_path(artist.get_path()), artist.get_fill(), 0.0)]
    return []


def _clip(artist, renderer):
    """The display box an artist is clipped to (its axes), or None."""
    if artist.get_clip_on():
        cb = artist.get_clip_box()
        if cb is not None:
            return cb
    return None


def _hits(path, filled, radius, box) -> bool:
    if radius > 0:
        (x, y) = path.vertices[0]
        return box.x0 - radius < x < box.x1 + radius and box.y0 - radius < y < box.y1 + radius
    if len(path.vertices) == 1:
        (x, y) = path.vertices[0]
        return box.x0 < x < box.x1 and box.y0 < y < box.y1
    return bool(path.intersects_bbox(box, filled=filled))


def _covers(box, fig, renderer, skip=()) -> list:
    """The data artists (any axes of ``fig``) that a display box touches."""
    out = []
    box = box.padded(PAD_PX)
    for ax in _all_axes(fig):
        if not ax.get_visible() or ax in skip:
            continue
        for a in _data_artists(ax):
            if a in skip:
                continue
            clip = _clip(a, renderer)
            region = Bbox.intersection(box, clip) if clip is not None else box
            if region is None or region.width <= 0 or region.height <= 0:
                continue
            if any(_hits(p, f, r, region) for p, f, r in _paths(a)):
                out.append(a)
    return out


def _name(artist) -> str:
    label = artist.get_gid() or (artist.get_label() if hasattr(artist, "get_label") else "")
    kind = type(artist).__name__
    return f"{kind} {label!r}" if label and not label.startswith("_") else kind


def _leader_paths(fig, renderer) -> list:
    """``(annotation, path)``: each annotation's arrow in display coordinates, without its last LEADER_END_PX."""
    out = []
    for ax in _all_axes(fig):
        for t in ax.texts:
            if not isinstance(t, Annotation) or t.arrow_patch is None or not t.get_visible() or _free(t):
                continue
            t.update_positions(renderer)
            path = t.arrow_patch.get_transform().transform_path(t.arrow_patch.get_path())
            pieces = [
                seg(np.linspace(0.0, 1.0, 24)) for seg, _ in path.iter_bezier()
            ]  # the curve, not its control points
            if not pieces:
                continue
            verts = np.vstack(pieces)
            end = np.asarray(ax.transData.transform(t.xy) if t.xycoords == "data" else verts[-1], float)
            d = np.linalg.norm(verts - end, axis=1)
            keep = verts[d > LEADER_END_PX]
            if len(keep) > 1:
                out.append((t, ax, Path(keep)))
    return out


def collisions(fig) -> list[str]:
    """Every place where ``fig``'s words overlap each other or cover data, one line each (empty: none).

    The figure is drawn first (its layout as it will be saved). Checked:
    each pair of word boxes (texts, legends, titles, axis
    and tick labels); each label, legend and inset against every data
    artist of every axes (lines with their markers, bars and patches,
    scatters; clipped to their axes); each leader line against the data
    it passes over. Artists marked with :func:`allow_overlap` are left out.
    """
    renderer = _renderer(fig)
    problems = []
    words = _labels(fig, renderer)
    for (na, ba, a), (nb, bb, b) in itertools.combinations(words, 2):
        if _inside(a, b) or _inside(b, a):
            continue
        if ba.padded(-PAD_PX / 2).overlaps(bb.padded(-PAD_PX / 2)):
            problems.append(f"{na} overlaps {nb}")
    for name, box, _art in words:
        if name.startswith(_AXIS_WORDS):  # outside the data by construction
            continue
        for d in _covers(box, fig, renderer):
            problems.append(f"{name} covers {_name(d)}")
    for name, box, inset, parent in _insets(fig, renderer):
        for d in _covers(box, fig, renderer, skip=[inset]):
            if d.axes is parent:
                problems.append(f"{name} covers {_name(d)}")
        for other, obox, art in words:
            if getattr(art, "axes", None) is inset:
                continue
            if box.overlaps(obox) and not other.startswith(_AXIS_WORDS):
                problems.append(f"{name} overlaps {other}")
    for t, ax, path in _leader_paths(fig, renderer):
        for a in _data_artists(ax):
            if any(
                not f and r == 0 and len(p.vertices) > 1 and path.intersects_path(p, filled=False)
                for p, f, r in _paths(a)
            ):
                problems.append(f"leader line of {t.get_text()!r} crosses {_name(a)}")
    return problems


def _inside(a, b) -> bool:
    """Whether artist ``a`` is part of ``b`` (a legend's own texts)."""
    return isinstance(b, Legend) and a in b.get_children()


# --------------------------------------------------------------------------- placement at draw time


class _Placer(Artist):
    """An invisible artist that moves its texts and legends to clear spots when its axes are drawn.

    It is drawn first (lowest zorder): by then the axes' limits and the
    figure's layout are final, and the texts it moves are drawn after it.
    """

    zorder = -1e9

    def __init__(self, ax):
        super().__init__()
        self.ax = ax
        self.texts = []  # (text, candidates: list of (xy_data, offset_points, ha, va))
        self.legends = []
        self.set_figure(ax.figure)
        self.set_in_layout(False)

    def draw(self, renderer):
        # the same layout as at the last draw (the check, then the PNG, which may shift the whole figure but not
        # resize it): the spots found then still hold
        key = (
            round(self.ax.bbox.width, 3),
            round(self.ax.bbox.height, 3),
            tuple(self.ax.get_xlim()),
            tuple(self.ax.get_ylim()),
            self.figure.dpi,
            len(self.texts),
            len(self.legends),
            sum(len(ax.lines) + len(ax.collections) + len(ax.patches) for ax in _all_axes(self.figure)),
        )
        if key == getattr(self, "_key", None):
            return
        self._key = key
        placed = []
        for text, candidates in self.texts:
            self._place_text(text, candidates, placed, renderer)
            b = _text_box(text, renderer)
            if b is not None:
                placed.append(b)
        for leg in self.legends:
            self._place_legend(leg, placed, renderer)

    def _clear(self, box, placed, renderer) -> bool:
        return self._cost(box, placed, renderer) == (0, 0, 0)

    def _cost(self, box, placed, renderer, stop=True) -> tuple:
        """``(words, out, data)``: how many placed words ``box`` overlaps, whether it leaves the axes (or
        covers an inset), how many data artists it covers; with ``stop``, the first nonzero count ends it."""
        words = sum(box.padded(PAD_PX).overlaps(p) for p in placed)
        if stop and words:
            return (words, 0, 0)
        a = self.ax.bbox
        out = not (a.contains(box.x0, box.y0) and a.contains(box.x1, box.y1))
        out = out or any(box.overlaps(c.get_window_extent(renderer)) for c in getattr(self.ax, "child_axes", []))
        if stop and out:
            return (words, 1, 0)
        return (words, int(out), len(_covers(box, self.ax.figure, renderer)))

    def _place_text(self, text, candidates, placed, renderer):
        inside = [c for c in candidates if self.ax.bbox.contains(*self.ax.transData.transform(c[0]))]
        text.set_visible(bool(inside))  # a label of a point out of view is not shown (a zoomed inset)
        if not inside:
            return
        best, best_cost = inside[0], None
        for cand in inside:
            self._put(text, cand)
            box = _text_box(text, renderer)
            if box is None:
                return
            cost = self._cost(box, placed, renderer, stop=best_cost is not None)
            if cost == (0, 0, 0):
                return
            if best_cost is None or cost < best_cost:  # a lower bound: the whole count decides
                full = self._cost(box, placed, renderer, stop=False)
                if best_cost is None or full < best_cost:
                    best, best_cost = cand, full
        self._put(text, best)  # nothing clear: the spot that overlaps the fewest words, then data (collisions() says)

    @staticmethod
    def _put(text, candidate):
        xy, offset, ha, va = candidate
        text.xy = xy
        text.set_position(offset)
        text.set_ha(ha)
        text.set_va(va)

    def _place_legend(self, leg, placed, renderer):
        for loc in (1, 2, 3, 4, 9, 8, 6, 7, 5, 10):  # corners, then edges, then the centre
            leg._loc = loc
            leg.set_bbox_to_anchor(None)
            box = leg.get_window_extent(renderer)
            if self._clear(box, placed, renderer):
                placed.append(box)
                return
        leg._loc = 9  # upper center of a box below the axes (under the x label)
        leg.set_bbox_to_anchor((0.0, -0.02 - _below(self.ax, renderer), 1.0, 0.0), transform=self.ax.transAxes)
        placed.append(leg.get_window_extent(renderer))


def _below(ax, renderer) -> float:
    """How far below the axes (in axes fractions) its tick labels and x label reach."""
    tight = ax.get_tightbbox(renderer, for_layout_only=True)
    return max(0.0, (ax.bbox.y0 - tight.y0) / max(ax.bbox.height, 1.0))


def _placer(ax) -> _Placer:
    for a in ax.artists:
        if isinstance(a, _Placer):
            return a
    p = _Placer(ax)
    ax.add_artist(p)
    return p


def place_labels(ax, text: Annotation, candidates) -> Annotation:
    """Put an annotation at the first of its ``candidates`` where it covers neither data nor an earlier label.

    ``candidates``: ``(xy, offset, ha, va)`` in order of preference, ``xy``
    in data coordinates, ``offset`` in points from it. The choice is made
    each time the axes are drawn, after its limits and the figure's layout
    are final; labels are placed in the order they were given.
    """
    _placer(ax).texts.append((text, list(candidates)))
    return text


def place_legend(ax, legend: Legend) -> Legend:
    """Put ``legend`` in the first corner or edge of ``ax`` where it covers no data and no label, else below ``ax``.

    Chosen at draw time, as :func:`place_labels`; a legend below the axes
    goes under their tick labels and x label (save with
    ``bbox_inches="tight"``, as the book does, to keep it in the image).
    """
    _placer(ax).legends.append(legend)
    return legend


def managed(ax) -> set:
    """The ids of the texts and legends of ``ax`` that are placed at draw time (they move out of the way)."""
    for a in ax.artists:
        if isinstance(a, _Placer):
            return {id(t) for t, _ in a.texts} | {id(leg) for leg in a.legends}
    return set()


def offsets_around(gap: float = 4.0) -> list:
    """Offsets (points) and alignments for a label beside a point: right, left, above, below, then the diagonals."""
    return [
        ((gap, 0), "left", "center"),
        ((-gap, 0), "right", "center"),
        ((0, gap), "center", "bottom"),
        ((0, -gap), "center", "top"),
        ((gap, gap), "left", "bottom"),
        ((-gap, gap), "right", "bottom"),
        ((gap, -gap), "left", "top"),
        ((-gap, -gap), "right", "top"),
    ]


__all__ = ["PAD_PX", "allow_overlap", "collisions", "offsets_around", "place_labels", "place_legend"]
