"""No word over data, no word over word: figures.layout.collisions, and every figure function held to it."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import quadgait as qg  # noqa: E402
from quadgait.figures import drawing, layout, mapplots  # noqa: E402
from quadgait.figures import plotting as qp  # noqa: E402


@pytest.fixture(autouse=True)
def _style_and_close():
    qp.use_style()
    yield
    plt.close("all")


# --------------------------------------------------------------------------- the check itself


def test_a_label_on_a_curve_is_found():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], gid="BG")
    ax.text(0.5, 0.5, "on it")
    assert layout.collisions(fig) == ["label 'on it' covers Line2D 'BG'"]


def test_a_label_off_the_curve_is_clear_and_an_exempt_one_is_skipped():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    ax.text(0.8, 0.1, "off it")
    layout.allow_overlap(ax.text(0.5, 0.5, "meant to be on it"))
    assert layout.collisions(fig) == []


def test_two_labels_on_each_other_and_a_legend_on_markers_are_found():
    fig, ax = plt.subplots()
    ax.plot([0.1, 0.9], [0.9, 0.9], "o", label="points")
    ax.text(0.3, 0.3, "one")
    ax.text(0.31, 0.31, "two")
    ax.legend(loc="upper right")
    ax.set_ylim(0, 1)
    found = layout.collisions(fig)
    assert "label 'one' overlaps label 'two'" in found
    assert any(p.startswith("legend covers Line2D") for p in found)


def test_a_leader_line_across_a_curve_is_found_but_not_at_its_own_point():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0.5, 0.5])
    ax.annotate("", xy=(0.5, 0.5), xytext=(0.5, 0.9), arrowprops=dict(arrowstyle="-"))
    assert layout.collisions(fig) == []  # it ends on the curve: allowed
    ax.annotate("", xy=(0.5, 0.1), xytext=(0.5, 0.9), arrowprops=dict(arrowstyle="-"))
    assert layout.collisions(fig) == ["leader line of '' crosses Line2D"]


def test_an_inset_over_data_is_found():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    ax.inset_axes([0.3, 0.3, 0.4, 0.4]).plot([0, 1], [1, 0])
    assert any(p.startswith("inset at") and "covers Line2D" in p for p in layout.collisions(fig))


def test_placement_moves_a_label_off_the_data():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    t = ax.annotate("x", (0.5, 0.5), xytext=(0, 0), textcoords="offset points")
    assert layout.collisions(fig) == ["label 'x' covers Line2D"]
    layout.place_labels(ax, t, [((0.5, 0.5), off, ha, va) for off, ha, va in layout.offsets_around(4)])
    assert layout.collisions(fig) == []


def test_without_placement_the_branch_diagram_collides(atlas, monkeypatch):
    """The guard works: with placement switched off, the default diagram's words land on its curves."""
    monkeypatch.setattr(layout, "place_labels", lambda ax, t, c: t)
    monkeypatch.setattr(layout, "place_legend", lambda ax, leg: leg)
    fig, ax = plt.subplots()
    qp.plot_branches(atlas, ax)
    assert len(layout.collisions(fig)) >= 3


# --------------------------------------------------------------------------- every figure function of the package

HALF_BOUNDS = ["BG", "BE", "HG", "HE", "FG", "FE"]


def _branches(atlas, **kw):
    fig, ax = plt.subplots()
    qp.plot_branches(atlas, ax, **kw)
    return fig


def _zoom(atlas):
    fig, ax = plt.subplots(figsize=(5.2, 5.2))
    qp.plot_branches(atlas, ax, families=HALF_BOUNDS)
    ax.set_ylim(-0.036, 0.045)
    assert qp.zoom_inset(atlas, ax, (4.2, 4.8), (-0.01, 0.01), families=HALF_BOUNDS, size=(0.3, 0.26)) is not None
    return fig


def _family_and_legends(atlas):
    fig, axs = plt.subplots(2, 1, figsize=(5, 7))
    for lab in ("HG", "FG"):
        qp.plot_family(atlas, lab, axs[0])
        qp.label_family(atlas, lab, axs[0])
    qp.family_legend(["HG", "FG"], ax=axs[0])
    qp.plot_family(atlas, "BG", axs[1])
    qp.suspension_legend(ax=axs[1])
    fig.tight_layout()
    return fig


def _keyframes_beside(atlas):
    fig, ax = plt.subplots(figsize=(5.2, 5.2))
    qp.plot_branches(atlas, ax, families=["BG"], legend=False)
    ax.set_ylim(-0.01, 0.09)
    qp.keyframes_beside(atlas, "BG", (0.5, 0.7, 0.45, 0.2), ax)
    return fig


def _ranges(atlas):
    fig, ax = plt.subplots()
    qp.plot_family_ranges([atlas], "lb", ax)
    return fig


def _time_series(quantity):
    def draw(atlas):
        fig, ax = plt.subplots()
        tr = qg.simulate(atlas.point("BG", dx=6.0))
        if quantity == "footfalls":
            qp.plot_footfalls(tr, ax)
        else:
            qp.plot_legs(tr, ax, quantity)
        return fig

    return draw


def _sheet(atlas):
    qp.gait_sheet(atlas.point("GG", dx=5.5))
    return plt.gcf()


def _drawings(atlas):
    fig, ax = plt.subplots(figsize=(5, 3.6))
    drawing.draw_model_diagram(ax=ax)
    assert layout.collisions(fig) == []
    fig, axs = plt.subplots(2, 1, figsize=(5, 5))
    tr = qg.simulate(atlas.point("HG", dx=4.0))
    drawing.draw_quadruped(tr.state[0], ax=axs[0])
    drawing.keyframes(tr, ax=axs[1])
    fig.tight_layout()
    return fig


def _maps(atlas):
    ds = qg.open_map("book/data/body_map.zarr")
    fig, ax = plt.subplots(figsize=(5, 4))
    mapplots.plot_map(ds["exists"].sum("family"), ax=ax, label="families found")
    fig.tight_layout()
    assert layout.collisions(fig) == []
    fig, axs = plt.subplots(3, 3, figsize=(7.5, 7.8))
    mapplots.existence_panels(ds, axs.flat, families=list(ds["family"].values))
    fig.tight_layout()
    return fig


FIGURES = {
    "plot_branches": lambda a: _branches(a),
    "plot_branches, half-bounds": lambda a: _branches(a, families=HALF_BOUNDS),
    "plot_branches, gallops": lambda a: _branches(a, families=["FG", "HE", "GG", "GE"]),
    "plot_branches, period": lambda a: _branches(a, y="T"),
    "plot_branches, period-height": lambda a: _branches(a, x="T", y="y", junctions=False),
    "plot_branches, no labels": lambda a: _branches(a, labels=False),
    "zoom_inset": _zoom,
    "plot_family, label_family, family_legend, suspension_legend": _family_and_legends,
    "keyframes_beside": _keyframes_beside,
    "plot_family_ranges": _ranges,
    "plot_footfalls": _time_series("footfalls"),
    "plot_legs, angle": _time_series("angle"),
    "plot_legs, length": _time_series("length"),
    "plot_legs, force": _time_series("force"),
    "gait_sheet": _sheet,
    "draw_model_diagram, draw_quadruped, keyframes": _drawings,
    "plot_map, existence_panels": _maps,
}


@pytest.mark.parametrize("name", list(FIGURES))
def test_no_figure_function_puts_words_over_data_or_words(atlas, name):
    fig = FIGURES[name](atlas)
    assert layout.collisions(fig) == []


def test_every_figure_function_is_in_the_collision_test():
    """A new figure function must join FIGURES (named in one of its keys)."""
    drawers = {
        n
        for mod in (qp, drawing, mapplots)
        for n in getattr(mod, "__all__", dir(mod))
        if not n.startswith("_")
        and callable(getattr(mod, n))
        and n.startswith(("plot_", "draw_", "label_", "keyframes", "gait_", "zoom_", "family_legend", "suspension_"))
    }
    covered = {n for key in FIGURES for n in key.replace(",", " ").split()}
    assert drawers - covered == set()


def test_smooth_path_passes_through_the_points_and_the_fold():
    xs = np.array([0.0, 1.0, 1.9, 1.0, 0.0])
    ys = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    px, py, where = qp.smooth_path(xs, ys, extra=[(2.0, 2.0)])
    assert px.max() == pytest.approx(2.0)  # the fold, not the stored point before it, is the turning point
    for x, y in zip(xs, ys, strict=True):
        assert np.min(np.hypot(px - x, py - y)) < 1e-12
    assert np.all(np.diff(where) >= 0) and where[0] == 0 and where[-1] == len(xs) - 1
