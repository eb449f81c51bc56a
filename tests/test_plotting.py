"""Figures: each function draws on a given Axes and returns artists; animations need no internet."""

import matplotlib

matplotlib.use("Agg")

import re  # noqa: E402

import matplotlib.lines  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.text  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import quadgait as qg  # noqa: E402
from quadgait.figures import plotting as qp  # noqa: E402


@pytest.fixture(scope="module")
def traj():
    return qg.simulate(qg.find_pronking(2.0))


def test_each_family_has_its_own_colour():
    assert set(qp.FAMILY_COLORS) == set(qg.ATLAS_FAMILIES)
    assert len(set(qp.FAMILY_COLORS.values())) == len(qg.ATLAS_FAMILIES)


def test_drawing_functions_return_artists(traj):
    fig, axs = plt.subplots(2, 3)
    for f, ax in (
        (lambda ax: qp.plot_footfalls(traj, ax=ax), axs[0, 0]),
        (lambda ax: qp.plot_legs(traj, ax=ax, quantity="angle"), axs[0, 1]),
        (lambda ax: qp.plot_legs(traj, ax=ax, quantity="force"), axs[0, 2]),
        (lambda ax: qp.keyframes(traj, ax=ax, spacing=2.0), axs[1, 0]),
        (lambda ax: qp.draw_model_diagram(ax=ax), axs[1, 1]),
    ):
        arts = f(ax)
        assert arts and all(a.axes is ax or a.figure is fig for a in arts if hasattr(a, "axes"))
    assert axs[0, 1].get_ylabel().startswith("leg angle")
    with pytest.raises(ValueError, match="quantity"):
        qp.plot_legs(traj, ax=axs[1, 2], quantity="speed")
    plt.close(fig)


def test_plotting_functions_take_ax_none_and_draw_on_the_current_axes(traj):
    import inspect

    for name in qp.__all__:
        f = getattr(qp, name)
        if callable(f) and (name.startswith(("plot_", "draw_")) or name in ("keyframes", "family_legend")):
            assert inspect.signature(f).parameters["ax"].default is None, name
    fig, ax = plt.subplots()
    arts = qp.keyframes(traj)
    assert arts and all(a.axes is ax for a in arts if hasattr(a, "axes") and a.axes is not None)
    plt.close(fig)


def test_stance_feet_are_on_the_ground_and_the_feet_agree(traj):
    from quadgait.model.kinematics import feet, joints

    i = np.flatnonzero(traj.contacts.all(axis=1))[0]
    ft = feet(traj.state[i], lengths=traj.leg_lengths[i])
    np.testing.assert_allclose(ft[:, 1], 0, atol=1e-9)
    np.testing.assert_allclose(ft, traj.foot[i], atol=1e-12)
    # by hand: the hip is lb*L behind the COM along the torso, a foot l below its joint along the leg
    s = traj.state[i]
    x, y, phi = s[0], s[1], s[2]
    hip = np.array([x - 0.5 * np.cos(phi), y - 0.5 * np.sin(phi)])
    np.testing.assert_allclose(joints(s)[0], hip, atol=1e-15)
    th = phi + s[3]
    np.testing.assert_allclose(ft[0], hip + traj.leg_lengths[i, 0] * np.array([np.sin(th), -np.cos(th)]), atol=1e-14)
    # many states at once give the same as one at a time
    many = feet(traj.state[:5], lengths=traj.leg_lengths[:5])
    np.testing.assert_allclose(many[3], feet(traj.state[3], lengths=traj.leg_lengths[3]), atol=0)


def test_gait_sheet(atlas):
    arts = qp.gait_sheet(atlas.point("BG", dx=6.0))
    fig = plt.gcf()
    top, bottom = fig.axes
    assert arts and top.get_xlabel().startswith("keyframes") and bottom.get_xlabel().startswith("time in the stride")
    # a bounding stride: the apex and four event times (each pair lands and lifts together): 5 drawings
    torsos = [ln for ln in top.get_lines() if ln.get_linewidth() == 5]
    assert len(torsos) == 5
    assert [t.get_text() for t in bottom.get_yticklabels()] == ["RF", "LF", "RH", "LH"]
    plt.close(fig)


def test_animation_html_is_offline(traj):
    html = qp.animation_html(qp.animate_stride(traj, frames=4))
    assert "https://" not in html.split("<img")[0] and "maxcdn" not in html and 'class="fa ' not in html
    # every button icon is drawn (inline SVG), none is a glyph a font may lack
    assert not re.search(r"&#x2[35][0-9A-F]{2};", html) and html.count("<svg") >= 9


def test_stability_runs():
    assert qp.stability_runs([True, True, False, False, False, True]) == [(0, 2, True), (2, 5, False), (5, 6, True)]
    assert qp.stability_runs([False]) == [(0, 1, False)]


def test_branch_diagrams_code_the_suspension_by_line_style_and_stability_by_a_band(atlas):
    fig, ax = plt.subplots()
    arts = qp.plot_family(atlas, "PF", ax=ax)
    bands = [ln for ln in arts if ln.get_linewidth() == qp.STABLE_BAND["lw"]]
    lines = [ln for ln in arts if ln not in bands]
    assert lines and {ln.get_linestyle() for ln in lines} == {"-"}  # pronking: solid, stable or not
    # slow pronking is stable: one band over exactly its stable stretch, and none beyond it
    stable = atlas.families["PF"][atlas.stable("PF"), 0]
    assert len(bands) == 1
    xs = bands[0].get_xdata()
    assert min(xs) <= stable.min() and stable.max() <= max(xs) < stable.max() + 0.2
    assert bands[0].get_color() == qp.FAMILY_COLORS["PF"]
    arts = qp.plot_family(atlas, "BE", ax=ax)
    assert {ln.get_linestyle() for ln in arts} == {"--"}  # extended: dashed, and no band (nothing stable)
    assert all(ln.get_linewidth() != qp.STABLE_BAND["lw"] for ln in arts)
    assert {ln.get_linestyle() for ln in qp.plot_family(atlas, "BG", ax=ax)} == {"-"}
    # the family's own values can be drawn instead of apex quantities
    pts = atlas.families["BE"]
    lines = qp.plot_family(atlas, "BE", ax=ax, values=(pts[:, 0], np.arange(len(pts))))
    assert sum(len(ln.get_xdata()) for ln in lines) >= len(pts)
    with pytest.raises(ValueError, match="one per point"):
        qp.plot_family(atlas, "BE", ax=ax, values=(pts[:, 0], [1.0]))
    with pytest.raises(ValueError, match="unknown gait family"):
        qp.family_linestyle("XX")
    plt.close(fig)


def _texts(arts):
    return [a.get_text() for a in arts if isinstance(a, matplotlib.text.Text)]


def test_branch_diagrams_name_the_curves_draw_pronking_and_mark_every_junction_of_a_drawn_family(atlas):
    fig, ax = plt.subplots()
    arts = qp.plot_branches(atlas, ax=ax)
    texts = _texts(arts)
    assert set(qg.FAMILIES) <= set(texts)  # every family named on its curve
    assert set("ABCDEFG") <= set(texts)
    legend = arts[-1]
    assert [t.get_text() for t in legend.get_texts()] == ["gathered, pronking", "extended", "stable"]
    ax.cla()
    # the half-bounds: the pronking line they start from is drawn, and every junction they take part in,
    # F (to GG) and G (to GE) included, though the gallops are not drawn
    arts = qp.plot_branches(atlas, ax=ax, families=["BG", "BE", "HG", "HE", "FG", "FE"])
    assert "PF" in {ln.get_gid() for ln in ax.get_lines()}
    assert set("ABCDEFG") <= set(_texts(arts))
    ax.cla()
    # bounding alone, without pronking: its own junctions only
    arts = qp.plot_branches(atlas, ax=ax, families=["BG"], pronking=False)
    assert "PF" not in {ln.get_gid() for ln in ax.get_lines()}
    assert {t for t in _texts(arts) if len(t) == 1} == {"A", "B", "D"}
    ax.cla()
    # the names keep away from each other and from the junctions
    arts = qp.plot_branches(atlas, ax=ax)
    fig.canvas.draw()
    names = [a for a in arts if isinstance(a, matplotlib.text.Text) and a.get_text() in qg.FAMILIES]
    boxes = [a.get_window_extent() for a in names]
    overlaps = sum(boxes[i].overlaps(boxes[j]) for i in range(len(boxes)) for j in range(i))
    assert overlaps == 0, f"{overlaps} family names overlap"
    plt.close(fig)


def test_animate_strides_side_by_side(traj):
    anim = qp.animate_strides([traj, traj], titles=["a", "b"], frames=3)
    html = qp.animation_html(anim)
    player, strip = html.split('<div class="qg-print-only">')
    assert player.count("data:image/png;base64,") == 3  # one embedded picture per frame
    assert strip.count("data:image/png;base64,") == 1 and 'alt="' in strip  # and one strip of frames for print
    assert "qg-print-only" not in qp.animation_html(anim, print_frames=0)
    with pytest.raises(ValueError, match="one entry per trajectory"):
        qp.animate_strides([traj, traj], titles=["a"])
    with pytest.raises(ValueError, match="at least one"):
        qp.animate_strides([])


def test_every_family_has_a_typical_gait_on_it(atlas):
    for lab, pts in atlas.families.items():  # P2 raised a KeyError once
        z = atlas.typical(lab)
        assert np.min(np.abs(pts - z).max(axis=1)) == 0.0, lab


def test_keyframes_beside_their_branch_show_a_typical_gait(atlas):
    fig, ax = plt.subplots()
    z = atlas.typical("HG")
    split = [qg.footfall(w)["hind_split"] for w in atlas.families["HG"]]
    assert qg.footfall(z)["hind_split"] == max(split) and qg.classify(z) == "HG"
    arts = qp.keyframes_beside(atlas, "HG", (0.55, 0.6, 0.4, 0.2), ax)
    inset = arts[0]
    assert inset in ax.child_axes and not inset.axison
    dots = [a for a in arts if isinstance(a, matplotlib.lines.Line2D) and a.axes is ax]
    assert dots and dots[0].get_xdata()[0] == z[0] and dots[0].get_ydata()[0] == z[4]  # joined to its own point
    with pytest.raises(ValueError, match="ZZ"):
        atlas.typical("ZZ")
    plt.close(fig)
