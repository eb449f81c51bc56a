"""The book's figure check (quadgait.figures.display): every figure a chapter shows passes through it."""

import matplotlib

matplotlib.use("Agg")

import warnings  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from IPython.core.interactiveshell import InteractiveShell  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from quadgait.figures import display  # noqa: E402
from quadgait.figures import plotting as qp  # noqa: E402


def _figure(width, fontsize, dpi=110):
    fig, ax = plt.subplots(figsize=(width, 0.6 * width), dpi=dpi)
    ax.plot(np.linspace(0, 10, 50), np.sin(np.linspace(0, 10, 50)))
    ax.set_xlabel("time [s]", fontsize=fontsize + 1)
    ax.set_ylabel("height [m]", fontsize=fontsize + 1)
    ax.tick_params(labelsize=fontsize)
    return fig


@pytest.fixture
def error_mode(monkeypatch):
    monkeypatch.setenv(display.ENV, "error")


def test_a_figure_with_tiny_text_fails(error_mode):
    # 9 pt tick labels on a figure 9 inches wide: shown in a phone's column they are about 5 px high
    fig = _figure(9.0, 9)
    with pytest.raises(display.FigureProblem, match=r"smallest text 9 pt shows at \d") as err:
        display.figure_png(fig)
    assert len(str(err.value).splitlines()) == 1  # one line per problem
    plt.close(fig)


def test_a_figure_drawn_for_the_column_passes_and_carries_its_text_size(error_mode):
    fig = _figure(4.8, 11)
    data = display.figure_png(fig)
    assert data.startswith(b"\x89PNG")
    meta = display.png_metadata(data)
    assert float(meta[display.META_MIN_TEXT]) == 11 and float(meta[display.META_DPI]) == 110
    width = display._png_width(data)
    assert display.smallest_text_px(11, 110, width) >= display.MIN_TEXT_PX
    plt.close(fig)


def test_the_check_warns_outside_the_books_build(monkeypatch):
    # a reader running a chapter with other values gets the figure and a warning, not an error
    monkeypatch.delenv(display.ENV, raising=False)
    fig = _figure(9.0, 9)
    with pytest.warns(display.FigureWarning, match="smallest text"):
        data = display.figure_png(fig)
    assert data.startswith(b"\x89PNG")
    plt.close(fig)


def test_only_visible_text_counts(error_mode):
    fig = _figure(4.8, 11)
    ax = fig.axes[0]
    ax.text(0.5, 0.5, "hidden", fontsize=4, visible=False)
    ax.text(0.5, 0.5, "   ", fontsize=4)  # empty: nothing to read
    inset = fig.add_axes((0.6, 0.6, 0.2, 0.2))
    inset.tick_params(labelsize=4)
    inset.set_axis_off()  # its tick labels are not drawn
    fig.canvas.draw()
    assert min(t.get_fontsize() for t in display.visible_texts(fig)) == 11
    display.figure_png(fig)
    # a visible small text is seen, also in a legend
    ax.plot([0, 1], [0, 1], label="a line")
    ax.legend(fontsize=6)
    with pytest.raises(display.FigureProblem, match="6 pt"):
        display.figure_png(fig)
    plt.close(fig)


def test_a_narrow_figure_keeps_its_size_on_the_page():
    # an image narrower than the column is not enlarged: its text shows at its own size
    assert display.smallest_text_px(8, 110, 200) == pytest.approx(8 / 72 * 110)
    assert display.smallest_text_px(11, 110, 2 * display.PHONE_COLUMN_PX) == pytest.approx(11 / 72 * 110 / 2)


def test_an_empty_figure_shows_nothing():
    fig = plt.figure()
    assert display.figure_png(fig) is None
    plt.close(fig)


def test_layout_problems_are_reported(monkeypatch, error_mode):
    # the layout check's findings (quadgait.figures.layout.collisions) are problems too, one line each
    monkeypatch.setattr(display, "_collisions", lambda fig: ["legend over the data of 'BG'", "'A' over 'B'"])
    fig = _figure(4.8, 11)
    with pytest.raises(display.FigureProblem) as err:
        display.figure_png(fig)
    assert str(err.value).splitlines() == ["layout: legend over the data of 'BG'", "layout: 'A' over 'B'"]
    plt.close(fig)


def test_use_style_puts_the_check_in_ipython(monkeypatch):
    shell = InteractiveShell.instance()
    try:
        monkeypatch.setattr("IPython.get_ipython", lambda: shell)
        qp.use_style()
        png = shell.display_formatter.formatters["image/png"]
        assert png.lookup_by_type(Figure) is display.figure_png
        fig = _figure(4.8, 11)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            data, _ = shell.display_formatter.format(fig)
        assert display.META_MIN_TEXT in display.png_metadata(data["image/png"])
        plt.close(fig)
    finally:
        InteractiveShell.clear_instance()
    monkeypatch.setattr("IPython.get_ipython", lambda: None)
    assert display.install() is False  # outside IPython: nothing to install into


def test_the_books_style_passes_the_check(error_mode):
    # a figure of the book's default size and fonts (plotting.STYLE) is readable on a phone
    with matplotlib.rc_context(qp.STYLE):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1], label="a line")
        ax.set_xlabel(qp.AXIS_LABELS["dx"])
        ax.set_ylabel(qp.AXIS_LABELS["dphi"])
        ax.legend()
        ax.set_title("a title")
        display.figure_png(fig)
        plt.close(fig)


def test_in_error_mode_a_cell_that_shows_a_bad_figure_fails(error_mode):
    # IPython prints what a formatter raises and goes on: the check marks the cell's result as failed instead
    shell = InteractiveShell.instance()
    try:
        display.install(shell)
        bad = shell.run_cell(
            "import matplotlib.pyplot as plt\nfig, ax = plt.subplots(figsize=(9, 3))\nax.tick_params(labelsize=9)\n"
            "from IPython.display import display as show\nshow(fig)"
        )
        assert not bad.success and isinstance(bad.error_in_exec, display.FigureProblem)
        good = shell.run_cell("fig, ax = plt.subplots(figsize=(4.6, 3))\nshow(fig)")
        assert good.success  # the next cell starts clean
    finally:
        plt.close("all")
        InteractiveShell.clear_instance()
