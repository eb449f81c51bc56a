"""The interactive atlas: one self-contained piece of HTML, every gait of the atlas in it, nothing from the network."""

import dataclasses
import json
import re

import numpy as np
import pytest

import quadgait as qg
from quadgait.figures.explorer import atlas_explorer


@pytest.fixture(scope="module")
def page(atlas):
    return atlas_explorer(atlas)


def _data(html):
    return json.loads(re.search(r'<script type="application/json">(.*?)</script>', html, re.S).group(1))


def test_every_gait_is_a_point_with_its_numbers(atlas, page):
    points = _data(page)["points"]
    assert len(points) == atlas.n_points()
    assert page.count('class="qg-pt"') == len(points)
    k = next(i for i, p in enumerate(points) if p["f"] == "BG")
    z = atlas.families["BG"][0]
    p = points[k]
    assert p["dx"] == pytest.approx(z[0], abs=1e-4) and p["T"] == pytest.approx(z[21], abs=1e-4)
    np.testing.assert_allclose(p["duty"], qg.footfall(z)["duty"], atol=1e-3)
    assert p["mu"] == pytest.approx(atlas.largest_multiplier("BG")[0], abs=1e-4) and p["st"] is False
    # one pose per keyframe: the apex and every distinct event time
    assert len(p["k"]) == len(qg.simulate(z).keyframe_samples()[0])
    assert all(len(q) == 13 for q in p["k"])
    # slow pronking is stable and says so
    assert any(p["f"] == "PF" and p["st"] for p in points)


def test_the_page_is_self_contained(page):
    assert not re.search(r"""(?:src|href)=["']?(?:https?:)?//""", page)
    assert "<script>" in page and "@media print" in page
    assert page.count("qg-flabel") - 1 == len(qg.ATLAS_FAMILIES)  # each family named on its curve (and one CSS rule)


def test_bad_axes_are_refused(atlas):
    with pytest.raises(ValueError, match="an axis must be one of"):
        atlas_explorer(atlas, x="speed")
    empty = dataclasses.replace(atlas, families={}, segments={}, multipliers={}, junctions=[])
    with pytest.raises(ValueError, match="no families"):
        atlas_explorer(empty)
