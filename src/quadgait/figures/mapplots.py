"""Figures of body maps (:func:`~quadgait.maps.morphology.body_map`): a quantity over the grid, where each family is.

They follow the book's conventions (:mod:`quadgait.figures.plotting`): each family
in its colour, the balanced bodies as a dashed grey line on every map over
``(lb, kr)``. Every function that draws on one axis takes ``ax=None``
(the current axis) and returns what it drew.
"""

from __future__ import annotations

import matplotlib as mpl
import numpy as np

from ..gaits.families import FAMILIES
from .drawing import _ax
from .plotting import FAMILY_COLORS

#: Axis labels of a body map's grid parameters (matplotlib mathtext), by grid dimension.
#:
#: :meta hide-value:
MAP_LABELS = {
    "lb": r"COM position $l_b$ (hip $l_b L$ behind the COM)",
    "kr": r"stiffness ratio $k_r$ (hind / front)",
    "J": r"pitch inertia $J$ [$M L^2$]",
}


def _map_plane(da, x, y):
    """``da`` as a 2-D array over ``(y, x)`` (rows ``y``), and the axes' values; other dimensions must be single."""
    extra = [d for d in da.dims if d not in (x, y)]
    many = [d for d in extra if da.sizes[d] != 1]
    if many:
        raise ValueError(f"select one value of {', '.join(many)} first (e.g. ds.sel(J=2.0)); got {dict(da.sizes)}")
    da = da.squeeze(extra, drop=True).transpose(y, x)
    return da.values, da[x].values, da[y].values


def balanced_line(ax=None, **kw):
    """The balanced bodies ``kr = (1 - lb)/lb`` across an ``(lb, kr)`` map, as a dashed grey line; limits kept."""
    ax = _ax(ax)
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    x = np.linspace(max(xlim[0], 1e-3), min(xlim[1], 1 - 1e-3), 200)
    kw = {"color": "0.35", "ls": (0, (4, 2)), "lw": 1.2, "label": "balanced bodies", **kw}
    arts = ax.plot(x, (1 - x) / x, **kw)
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)
    return arts


def plot_map(da, ax=None, x="lb", y="kr", cmap="viridis", label="", colorbar=True, balanced=True, **kw):
    """One quantity of a body map over two grid parameters, a cell per body (NaN cells left white).

    ``da`` is a variable of :func:`quadgait.open_map`'s dataset (or derived
    from it) with single values of the other dimensions. Returns the mesh.
    """
    ax = _ax(ax)
    values, xs, ys = _map_plane(da, x, y)
    mesh = ax.pcolormesh(xs, ys, np.ma.masked_invalid(values.astype(float)), shading="nearest", cmap=cmap, **kw)
    ax.set_xlabel(MAP_LABELS[x])
    ax.set_ylabel(MAP_LABELS[y])
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=label)
    if balanced and (x, y) == ("lb", "kr"):
        balanced_line(ax)
    return mesh


def existence_panels(ds, axs, families=FAMILIES, x="lb", y="kr"):
    """Small multiples: where each family exists on the map (cells in the family's colour; failed bodies crossed).

    ``axs``: one axis per family (e.g. ``plt.subplots(3, 3)[1].flat``).
    Returns the axes used.
    """
    used = []
    failed = ds["status"] == 2
    for ax, lab in zip(axs, families, strict=False):
        on, xs, ys = _map_plane(ds["exists"].sel(family=lab), x, y)
        cmap = mpl.colors.ListedColormap(["#f2f2f2", FAMILY_COLORS[lab]])
        ax.pcolormesh(xs, ys, on.astype(float), shading="nearest", cmap=cmap, vmin=0, vmax=1)
        bad, _, _ = _map_plane(failed, x, y)
        if bad.any():
            yy, xx = np.nonzero(bad)
            ax.plot(xs[xx], ys[yy], "x", color="k", ms=4)
        if (x, y) == ("lb", "kr"):
            balanced_line(ax, label=None)
        ax.set_title(f"{lab}: {int(on.sum())} of {on.size}")
        used.append(ax)
    return used


__all__ = ["MAP_LABELS", "balanced_line", "existence_panels", "plot_map"]
