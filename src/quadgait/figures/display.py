"""How the book's figures reach the page: one PNG formatter for matplotlib figures that checks each one first.

:func:`install` (which :func:`quadgait.figures.plotting.use_style` calls under
IPython) registers :func:`figure_png` as IPython's ``image/png`` formatter
for ``matplotlib.figure.Figure``, in place of the inline backend's. It
draws the PNG as the inline backend does (``bbox_inches="tight"`` at the
figure's dpi) and first checks the figure (:func:`figure_problems`):

- its smallest text, shown at the width of the book's text column on a
  phone (:data:`PHONE_COLUMN_PX`), must be at least :data:`MIN_TEXT_PX`
  CSS pixels;
- ``quadgait.figures.layout.collisions`` (where that module exists)
  must find no label or legend over the data.

With the environment variable ``QUADGAIT_FIGURE_CHECKS=error`` (``make
book`` and ``make test`` set it) a problem raises :class:`FigureProblem`
and the cell that showed the figure fails (also when the figure is shown
after the cell's code, as the inline backend shows figures left open);
otherwise it is a warning, so that a reader who runs a chapter with other
values still gets the figure. The PNG carries the
figure's smallest font size in points and its dpi as text chunks
(:data:`META_MIN_TEXT`, :data:`META_DPI`), so that a browser test can tell
from the built page how large the text is shown.
"""

from __future__ import annotations

import os
import struct
import warnings

import matplotlib
from matplotlib.axis import Axis
from matplotlib.figure import Figure
from matplotlib.text import Text

#: Width in CSS pixels of the book's text column (where a cell's image is shown) in a 400 px wide window,
#: as Chromium lays out the built book: a figure of a cell (in its <figure>) is shown 352 px wide there, another
#: image of a cell output 368 px (tests/test_book.py measures the width of every image).
PHONE_COLUMN_PX = 352
#: The smallest text a figure may show on a phone, in CSS pixels.
MIN_TEXT_PX = 11.0
#: Environment variable that turns the figure checks' warnings into errors (value ``error``).
ENV = "QUADGAIT_FIGURE_CHECKS"
#: The key of the PNG text chunk that holds the figure's smallest font size in points.
META_MIN_TEXT = "quadgait:min-text-pt"
#: The key of the PNG text chunk that holds the dpi the PNG was drawn at.
META_DPI = "quadgait:dpi"


class FigureProblem(ValueError):
    """A figure that the book would show badly; the message has one line per problem."""


class FigureWarning(UserWarning):
    """The same problems as :class:`FigureProblem`, as a warning (outside the book's build and tests)."""


def visible_texts(fig) -> list:
    """The Text artists that drawing ``fig`` shows: visible, with their parents, and not empty.

    Axes drawn without their axes (``ax.set_axis_off()``) show no tick
    labels; of an axis only the labels of ticks inside its view count. Call
    after the figure was drawn (tick labels get their text when drawn).
    """
    found = []

    def walk(artist):
        if not artist.get_visible():
            return
        if isinstance(artist, Axis):
            axes = artist.axes
            if axes is not None and not axes.axison:
                return
            for t in (artist.label, artist.offsetText, *artist.get_ticklabels(), *artist.get_ticklabels(minor=True)):
                if t.get_visible() and t.get_text().strip():
                    found.append(t)
            return
        if isinstance(artist, Text):
            if artist.get_text().strip():
                found.append(artist)
        for child in artist.get_children():
            walk(child)

    walk(fig)
    return found


def _png_width(data: bytes) -> int:
    return struct.unpack(">I", data[16:20])[0]  # the IHDR chunk's width


def smallest_text_px(min_pt: float, dpi: float, width_px: int, column_px: float = PHONE_COLUMN_PX) -> float:
    """The on-screen size [CSS px] of ``min_pt`` point text in a PNG ``width_px`` wide drawn at ``dpi``,
    shown no wider than a column of ``column_px`` (an image narrower than the column keeps its size)."""
    return min_pt / 72.0 * dpi * min(1.0, column_px / width_px)


def _collisions(fig) -> list:
    try:
        from .layout import collisions  # start-up: the layout checks, where the package has them
    except ImportError:
        return []
    return list(collisions(fig))


def figure_problems(fig, width_px: int | None = None, min_pt: float | None = None) -> list:
    """What is wrong with ``fig`` as the book shows it: one line per problem (empty if none).

    ``width_px`` is the width of its PNG (default: drawn here at the
    figure's dpi, tight), ``min_pt`` its smallest font size (default: from
    :func:`visible_texts`).
    """
    if width_px is None:
        width_px = _png_width(_render(fig))
    if min_pt is None:
        min_pt = _min_pt(fig)
    problems = []
    if min_pt is not None:
        px = smallest_text_px(min_pt, fig.dpi, width_px)
        if px < MIN_TEXT_PX:
            small = sorted({t.get_text()[:30] for t in visible_texts(fig) if t.get_fontsize() == min_pt})
            problems.append(
                f"smallest text {min_pt:g} pt shows at {px:.1f} px on a phone (at least {MIN_TEXT_PX:g} px): the "
                f"figure is {width_px / fig.dpi:.1f} in wide, shown {PHONE_COLUMN_PX} px wide; "
                f"e.g. {', '.join(repr(s) for s in small[:3])}"
            )
    problems += [f"layout: {c}" for c in _collisions(fig)]
    return problems


def _min_pt(fig):
    sizes = [t.get_fontsize() for t in visible_texts(fig)]
    return min(sizes) if sizes else None


def _render(fig, metadata=None) -> bytes:
    from IPython.core.pylabtools import print_figure  # start-up: IPython only where figures are displayed

    return print_figure(fig, "png", bbox_inches="tight", metadata=metadata)


def figure_png(fig):
    """The PNG of ``fig`` as the inline backend draws it, after :func:`figure_problems` (raise or warn).

    Returns None for an empty figure (no Axes, no lines), as the inline backend does.
    """
    if not fig.axes and not fig.lines:
        return None
    fig.canvas.draw()  # the tick labels get their text
    min_pt = _min_pt(fig)
    meta = {META_DPI: f"{fig.dpi:g}"}
    if min_pt is not None:
        meta[META_MIN_TEXT] = f"{min_pt:g}"
    data = _render(fig, meta)
    problems = figure_problems(fig, _png_width(data), min_pt)
    if problems:
        message = "\n".join(problems)
        if os.environ.get(ENV, "").strip().lower() == "error":
            _failed.append(message)  # IPython prints what a formatter raises: the cell is failed after it ran
            raise FigureProblem(message)
        warnings.warn(message, FigureWarning, stacklevel=2)
    return data


#: The problems of the figures shown by the cell that is running, in error mode (see ``_fail_the_cell``).
_failed: list = []


def _fail_the_cell(result):
    """After a cell ran (IPython's ``post_run_cell``): a figure it showed had problems, so the cell failed.

    IPython catches what a display formatter raises and only prints it, and
    the inline backend shows the figures a cell leaves open only after the
    cell's code (``post_execute``); neither fails the cell. Setting the
    result's ``error_in_exec`` does: the kernel replies with an error.
    """
    if _failed and result is not None and result.error_in_exec is None and result.error_before_exec is None:
        result.error_in_exec = FigureProblem("\n".join(_failed))
    _failed.clear()


def png_metadata(data: bytes) -> dict:
    """The text chunks (``tEXt``) of a PNG: ``{key: value}``."""
    out, at = {}, 8
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind = data[at + 4 : at + 8]
        if kind == b"tEXt":
            key, _, value = data[at + 8 : at + 8 + length].partition(b"\0")
            out[key.decode("latin-1")] = value.decode("latin-1")
        if kind == b"IEND":
            break
        at += 12 + length
    return out


def install(shell=None) -> bool:
    """Make :func:`figure_png` IPython's PNG formatter for figures; False where there is no IPython shell."""
    if shell is None:
        try:
            from IPython import get_ipython  # start-up: only under IPython
        except ImportError:
            return False
        shell = get_ipython()
    if shell is None:
        return False
    if "inline" in str(matplotlib.get_backend(auto_select=False)):
        # start-up: the inline backend puts in its own formatter when it is loaded, so it is loaded before ours
        import matplotlib_inline.backend_inline  # noqa: F401
    shell.display_formatter.formatters["image/png"].for_type(Figure, figure_png)
    if _fail_the_cell not in shell.events.callbacks["post_run_cell"]:
        shell.events.register("post_run_cell", _fail_the_cell)
    return True


__all__ = [
    "ENV",
    "META_DPI",
    "META_MIN_TEXT",
    "MIN_TEXT_PX",
    "PHONE_COLUMN_PX",
    "FigureProblem",
    "FigureWarning",
    "figure_png",
    "figure_problems",
    "install",
    "png_metadata",
    "smallest_text_px",
    "visible_texts",
]
