"""The atlas on the model: pronking from hopping, the junctions, every family, the file format."""

import dataclasses
import numbers
import pickle
import zipfile

import numpy as np
import pytest

import quadgait as qg
from helpers import rewrite_npz
from quadgait.atlas.builder import AtlasBuilder
from quadgait.atlas.storage import ATLAS_FORMAT, cache_path, cached_atlas, load_atlas, save_atlas
from quadgait.gaits.branching import switch, switch_direction
from quadgait.gaits.problems import GaitProblem, gait_options
from quadgait.gaits.symmetry import is_near

#: The seed paper's map of junctions (its Figs 3-5 and text): families, and the apex speed it states.
PAPER = {
    "A": ({"PF"}, {"BG", "BE"}, 4.4),
    "B": ({"BG"}, {"HG"}, 4.6),
    "C": ({"BE"}, {"HE"}, 6.1),
    "D": ({"BG"}, {"FG"}, 5.7),
    "E": ({"BE"}, {"FE"}, 4.8),
    "F": ({"FG"}, {"GG"}, 6.0),
    "G": ({"HE"}, {"GE"}, 6.2),
}
#: The text gives the speeds to one decimal: a speed within this of the text's rounds to it.
TEXT_ROUNDING = 0.05
#: The junctions whose speed lies beyond the text's rounding, all below the text (chapter 10: 0.05 to 0.09 below;
#: B at 4.506 against 4.6). The model and parameters are the paper's; it is the numbers in the text that are off.
#: The atlas's own speeds are checked without the paper: B to F are where a multiplier passes +1, located apart
#: from the junctions (test_stability.test_plus_one_crossings_are_the_junctions, to 1e-5).
BELOW_THE_TEXT = {"B", "C", "D", "F", "G"}


def test_pronking_from_hopping_reaches_speed_10(atlas):
    pf = atlas.families["PF"]
    assert abs(pf[0, 0]) < 1e-9 and pf[:, 0].max() == pytest.approx(10.0, abs=1e-9)  # from dx = 0 to 10
    np.testing.assert_allclose(pf[:, [3, 4]], 0, atol=1e-9)  # no pitch on pronking
    hop = atlas.hopping
    np.testing.assert_allclose(hop[:, 0], 0, atol=1e-12)  # hopping in place: no forward speed
    assert hop[0, 1] == pytest.approx(1.2)


def test_first_branch_point_is_the_multiple_point(atlas):
    pf = atlas.branches[0]
    bps = pf.of_kind("bp")
    first = min(bps, key=lambda s: s.z[0])
    assert 4.2 < first.z[0] < 4.6
    at_a = [s for s in bps if abs(s.z[0] - first.z[0]) < 1e-5]
    assert {s.info["test"] for s in at_a} == {"sym", "hind", "front"}
    speeds = [s.z[0] for s in at_a]
    assert max(speeds) - min(speeds) < 1e-6  # the three crossings coincide
    assert all(s.info["du"] <= 1e-6 for s in at_a)


def _at_junctions(atlas, label):
    """Which points of a family are junctions (stored where it starts or ends, :mod:`quadgait.atlas.through`)."""
    return np.array([is_near(z, atlas.junction_z, 1e-12) for z in atlas.families[label]], dtype=bool)


def test_switching_at_a_lands_on_bg_and_be(atlas):
    pf = atlas.branches[0]
    a = next(s for s in pf.of_kind("bp") if s.info["test"] == "sym")
    prob = GaitProblem(symmetry="both")
    sw = switch_direction(prob, a.z, prob.embed(pf.tangents[a.index]), "sym")
    opts = qg.ContinuationOptions(max_points=6)
    labels = {switch(sw, options=opts, sign=s).labels[-1] for s in (1, -1)}
    assert labels == {"BG", "BE"}
    bg = atlas.families["BG"][~_at_junctions(atlas, "BG")]  # junction A, its first point, is a pronk
    assert np.all(np.mod(bg[:, 13], bg[:, 21]) < np.mod(bg[:, 15], bg[:, 21]))  # hind legs land first
    assert np.all(bg[:, 4] > 0) and np.all(atlas.families["BE"][:, 4] < 0)


def test_all_nine_families_and_every_point_converged(atlas):
    assert set(atlas.families) == set(qg.FAMILIES) | {"GP", "P2"}  # the nine, the pace from A, the 2nd pronking
    for lab, pts in atlas.families.items():
        assert len(pts) >= 5, lab
        for z in pts:
            assert np.abs(qg.residual(z)).max() <= 1e-9
            if lab in qg.FAMILIES and not is_near(z, atlas.junction_z, 1e-12):
                shared = [k for k, o in atlas.families.items() if k != lab and is_near(z, o, 1e-12)]
                assert qg.classify(z) in {lab, *shared}  # where two families meet on one branch, both hold it
    for j in atlas.junctions:  # a stored junction is a gait of the family it lies on
        assert qg.classify(j.z) == j.parent or j.parent == "PF" and j.child == "P2", j
    # the pace has the coarse label of a gallop, whose suspension letter the pitch at rest leaves to rounding
    assert {qg.classify(z) for z in atlas.families["GP"][~_at_junctions(atlas, "GP")]} <= {"GG", "GE"}
    # no pitch on the pace, but where the gallop crosses it: that point is located to |du| <= 1e-6 between both
    gp = next(b for b in atlas.branches if b.labels[0] == "GP")
    crossing = [s.index for s in gp.of_kind("bp")]
    assert np.abs(np.delete(gp.points, crossing, axis=0)[:, 3:5]).max() < 1e-9
    assert crossing and np.abs(gp.points[crossing][:, 3:5]).max() < 1e-8


def test_junction_table_matches_the_papers_map(atlas):
    # every junction has the paper's letter, but where P2 leaves hopping in place (the paper has no P2)
    assert {j.name for j in atlas.junctions if j.child != "P2"} == set(PAPER)
    for name, (parents, children, speed) in PAPER.items():
        j = atlas.junction(name)  # the switch onto the new family (G is where GE ends on HE)
        assert j.parent in parents and j.child in children, (name, j.parent, j.child)
        if name in BELOW_THE_TEXT:  # off by less than one in the text's last digit, and below it
            assert -2 * TEXT_ROUNDING < j.z[0] - speed < -TEXT_ROUNDING, (name, j.z[0], speed)
        else:  # rounds to the text's value
            assert abs(j.z[0] - speed) <= TEXT_ROUNDING, (name, j.z[0], speed)
    # every family through the multiple point A is started there (quadgait.gaits.multiple), the gallops at F
    switches = {(j.parent, j.child) for j in atlas.junctions if j.kind == "switch"}
    assert switches == {("PF", lab) for lab in ("BG", "BE", "FG", "FE", "HG", "HE", "GP", "P2")} | {("FG", "GG")}
    a = atlas.junction("A").z
    at_a = [j for j in atlas.junctions if j.parent == "PF" and j.child != "P2"]
    assert all(np.linalg.norm(j.z - a) < 1e-12 and j.name == "A" for j in at_a)
    p2 = next(j for j in atlas.junctions if j.child == "P2")  # the second branch point of hopping in place
    assert abs(p2.z[0]) < 1e-9 and 1.0 < p2.z[1] < atlas.families["PF"][0, 1] and not p2.name
    for j in atlas.junctions:
        assert np.abs(qg.residual(j.z)).max() <= 1e-9
    # the half-bounds run from A to where they meet bounding: B to E
    ends = {(j.name, j.parent, j.child) for j in atlas.junctions if j.kind == "end"}
    assert ends == {("B", "BG", "HG"), ("C", "BE", "HE"), ("D", "BG", "FG"), ("E", "BE", "FE"), ("G", "HE", "GE")}


@pytest.mark.slow
def test_atlas_is_deterministic(atlas):
    again = qg.build_atlas(jobs=2)
    assert atlas.families.keys() == again.families.keys()
    for lab in atlas.families:
        assert np.array_equal(atlas.families[lab], again.families[lab])
    assert np.array_equal(atlas.junction_z, again.junction_z)


def test_save_load_roundtrip(atlas, tmp_path):
    path = save_atlas(atlas, tmp_path / "a.npz")
    with np.load(path) as f:
        assert int(f["format"]) == ATLAS_FORMAT
    back = load_atlas(path, params=qg.Params(), version=atlas.version)
    assert atlas.version == back.version == qg.atlas.build_id()
    for lab in atlas.families:
        assert np.array_equal(back.families[lab], atlas.families[lab])
        assert np.array_equal(back.segments[lab], atlas.segments[lab])
    assert np.array_equal(back.junction_labels, atlas.junction_labels)
    assert [j.name for j in back.junctions] == [j.name for j in atlas.junctions]
    for lab in atlas.families:
        assert np.array_equal(back.multipliers[lab], atlas.multipliers[lab])
        assert back.stable(lab).shape == (len(atlas.families[lab]),)
    assert not list(tmp_path.glob("*.tmp*"))


def test_load_rejects_bad_files(atlas, tmp_path):
    good = save_atlas(atlas, tmp_path / "good.npz")
    with pytest.raises(ValueError, match="no atlas file"):
        load_atlas(tmp_path / "missing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"this is not a zip file")
    with pytest.raises(ValueError, match="not a readable"):
        load_atlas(junk)
    truncated = tmp_path / "trunc.npz"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(ValueError, match="not a readable"):
        load_atlas(truncated)
    cases = {
        "shape": (lambda d: d.__setitem__("BG", d["BG"][:, :21]), "(n, 22)"),
        "nan": (lambda d: d["PF"].__setitem__((3, 5), np.nan), "NaN"),
        "missing": (lambda d: d.pop("junction_z"), "missing key"),
        "unknown": (lambda d: d.__setitem__("XX", np.zeros(3)), "unknown keys"),
        "junctions": (lambda d: d.__setitem__("junction_names", d["junction_names"][:-1]), "disagree"),
        "params": (lambda d: d.__setitem__("params", np.array([10, 20, 2, 1.5, 1, 1, 1.0])), "invalid parameters"),
        "multipliers": (lambda d: d.pop("BG_multipliers"), "missing key 'BG_multipliers'"),
        "future format": (lambda d: d.__setitem__("format", np.array(ATLAS_FORMAT + 1)), "format [0-9]+ is not one"),
        "bad format": (lambda d: d.__setitem__("format", np.array("two")), "'format' must be an integer"),
        "special kind": (lambda d: d["special_kinds"].__setitem__(0, "kink"), "unknown kinds of special point"),
        "junction kind": (lambda d: d["junction_kinds"].__setitem__(0, "swap"), "unknown junction kinds"),
        "category": (lambda d: d["special_categories"].__setitem__(0, "odd"), "unknown categories"),
        "hopping shifted": (lambda d: d["hopping"].__setitem__(slice(None), d["hopping"] + 0.1), "hopping.* not a"),
        "hopping zero": (lambda d: d["hopping"].__setitem__(slice(None), 0.0), "hopping.* not a stride"),
        "mirror shifted": (lambda d: d["HG~H"].__setitem__(slice(None), d["HG~H"] * 1.01), "HG~H is not the image"),
        "change shifted": (lambda d: d["stability_z"].__setitem__(0, d["stability_z"][0] * 1.01), "stability change"),
    }
    for name, (change, match) in cases.items():
        bad = tmp_path / f"{name}.npz"
        rewrite_npz(good, bad, change)
        with pytest.raises(ValueError, match=match):
            load_atlas(bad)
    with pytest.raises(ValueError, match="built for"):
        load_atlas(good, params=qg.Params(k=12))
    with pytest.raises(ValueError, match="written by"):
        load_atlas(good, version="0.0.0")
    # a file of version 0.1 (no format key) is format 1, which has the same layout
    old = tmp_path / "old.npz"
    rewrite_npz(good, old, lambda d: d.pop("format"))
    assert load_atlas(old).n_points() == atlas.n_points()
    # a pickled object array is refused (allow_pickle stays off)
    pickled = tmp_path / "pickled.npz"
    with zipfile.ZipFile(good) as zin, zipfile.ZipFile(pickled, "w") as zout:
        for item in zin.namelist():
            zout.writestr(item, zin.read(item))
    rewrite_npz(good, pickled, lambda d: d.__setitem__("version", np.array([{"a": 1}], dtype=object)))
    with pytest.raises(ValueError, match="not a readable"):
        load_atlas(pickled)


def _contents(path) -> dict:
    with np.load(path) as f:
        return {k: f[k] for k in f.files}


def _same(a, b) -> bool:
    """Whether two values of atlas fields are equal: arrays to the bit, dicts, sequences and dataclasses field by
    field."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(
            _same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
        )  # fmt: skip
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    if isinstance(a, numbers.Number) and not isinstance(a, bool):  # numpy's scalars or Python's, a NaN the same NaN
        return isinstance(b, numbers.Number) and np.array_equal(a, b, equal_nan=True)
    return type(a) is type(b) and a == b


def test_what_save_atlas_writes_does_not_depend_on_what_was_asked_before(tmp_path):
    # issue 25: the admissibility was measured when first asked for (summary() asks), and saved only once measured
    small = qg.build_atlas(max_speed=3.0)
    before = _contents(save_atlas(small, tmp_path / "before.npz"))
    small.summary()
    after = _contents(save_atlas(small, tmp_path / "after.npz"))
    assert "admissibility_values" in before
    same = [np.array_equal(before[k], after[k], equal_nan=before[k].dtype.kind in "fc") for k in before]  # NaN width
    assert list(before) == list(after) and all(same)  # (of an unlocated change) is the same NaN in both


def test_a_loaded_atlas_has_every_field_of_the_built_one(atlas, tmp_path):
    back = load_atlas(save_atlas(atlas, tmp_path / "a.npz"))
    assert atlas.admissibility is not None and atlas.mirrors and atlas.special and atlas.junctions
    unsaved = {"branches", "seconds"}  # the continued branches and the time to build are not in the file
    for f in dataclasses.fields(qg.Atlas):
        if f.name not in unsaved:
            assert _same(getattr(back, f.name), getattr(atlas, f.name)), f.name
    assert back.branches == () and atlas.branches
    assert back.summary() == atlas.summary()


def test_an_atlas_is_immutable(atlas):
    for f in dataclasses.fields(qg.Atlas):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(atlas, f.name, getattr(atlas, f.name))
    with pytest.raises(dataclasses.FrozenInstanceError):
        atlas.junctions[0].name = "Z"
    with pytest.raises(AttributeError):
        atlas.junctions.append(atlas.junctions[0])  # a tuple
    for br in atlas.branches:  # its branches and their special points too
        with pytest.raises(dataclasses.FrozenInstanceError):
            br.special_points = ()
        with pytest.raises(dataclasses.FrozenInstanceError):
            br.special_points[0].located = True
        with pytest.raises(AttributeError):
            br.special_points.append(br.end)  # a tuple
    for one in (atlas, pickle.loads(pickle.dumps(atlas))):  # the same after a process pool's pickling
        arrays = [one.families["BG"], one.segments["BG"], one.multipliers["BG"], one.mirrors["GG~H"]]
        for a in [*arrays, one.hopping, one.junctions[0].z]:
            with pytest.raises(ValueError, match="read-only"):
                a[0] = 0


def test_admissibility_is_measured_by_the_builder_or_by_an_explicit_function(atlas):
    assert len(atlas.admissibility) == len(atlas.families)
    small = qg.build_atlas(max_speed=3.0, admissibility=False)  # as a body map's atlases are
    assert small.admissibility is None
    assert "admissibility: not measured" in small.summary() and small.admissibility is None
    measured = qg.atlas.with_admissibility(small)
    assert small.admissibility is None and measured is not small
    assert _same(measured.admissibility, qg.build_atlas(max_speed=3.0).admissibility)


def test_an_old_file_without_admissibility_loads_with_a_message_and_the_cache_never_reads_it(atlas, tmp_path, caplog):
    good = save_atlas(atlas, tmp_path / "good.npz")
    old = tmp_path / "old.npz"

    def format4_unmeasured(d):
        d["format"] = np.array(4)
        d.pop("admissibility_labels")
        d.pop("admissibility_values")

    rewrite_npz(good, old, format4_unmeasured)
    with caplog.at_level("WARNING", logger="quadgait"):
        back = load_atlas(old)
    assert back.admissibility is None and "format 4 without the admissibility" in caplog.text
    assert f"atlas_f{ATLAS_FORMAT}_" in cache_path().name  # an old format's cache file has another name
    # a file of the current format without it is an atlas built without it: no message
    caplog.clear()
    rewrite_npz(good, old, lambda d: [d.pop(k) for k in ("admissibility_labels", "admissibility_values")])
    with caplog.at_level("WARNING", logger="quadgait"):
        assert load_atlas(old).admissibility is None
    assert not caplog.text


def test_cached_atlas_rebuilds_a_corrupt_cache(tmp_path, monkeypatch, atlas):
    path = tmp_path / "cache.npz"
    save_atlas(atlas, path)
    assert cached_atlas(path=path).n_points() == atlas.n_points()  # loaded, not rebuilt
    path.write_bytes(b"garbage")
    calls = []
    monkeypatch.setattr(
        "quadgait.atlas.storage.build_atlas", lambda p, progress=False, reference=None, **kw: calls.append(p) or atlas
    )
    assert cached_atlas(path=path).n_points() == atlas.n_points()
    assert calls, "a corrupt cache must be rebuilt"
    assert load_atlas(path).n_points() == atlas.n_points()  # and rewritten


def test_cached_atlas_of_an_unbalanced_body_takes_its_reference_from_the_cache_only(tmp_path, monkeypatch, atlas):
    # the balanced body's atlas seeds an unbalanced one: used when cached, else the builder makes its branches alone
    monkeypatch.setenv("QUADGAIT_CACHE", str(tmp_path))
    given = []
    monkeypatch.setattr(
        "quadgait.atlas.storage.build_atlas",
        lambda p, progress=False, reference=None, **kw: given.append(reference) or atlas,
    )
    soft = qg.Params(kr=0.75)
    cached_atlas(soft, path=tmp_path / "soft.npz")
    assert given == [None] and not cache_path(qg.Params()).exists()  # no reference built and kept on the way
    save_atlas(atlas, cache_path(qg.Params()))
    cached_atlas(soft, path=tmp_path / "soft2.npz")
    assert given[-1] is not None and given[-1].params == qg.Params()


def test_an_atlas_without_admissibility_is_the_same_whatever_the_cache_held(tmp_path, monkeypatch, atlas):
    # a study over bodies asks for atlases without admissibility (a replay per point); what it gets must not depend
    # on whether the complete atlas was cached before, and asking for the complete one must measure it, not drop it
    monkeypatch.setenv("QUADGAIT_CACHE", str(tmp_path))
    built = []
    monkeypatch.setattr("quadgait.atlas.storage.build_atlas", lambda p, **kw: built.append(kw) or atlas)
    save_atlas(atlas, cache_path())
    partial = cached_atlas(admissibility=False)
    assert partial.admissibility is None and not built  # taken from the complete one, not built again
    assert cache_path(admissibility=False).name.endswith("_without-admissibility.npz")
    assert load_atlas(cache_path(admissibility=False)).admissibility is None
    assert partial.n_points() == atlas.n_points() and len(partial.junctions) == len(atlas.junctions)
    assert all(
        np.array_equal(a.z, b.z) and a.name == b.name for a, b in zip(partial.junctions, atlas.junctions, strict=True)
    )
    cache_path().unlink()
    assert cached_atlas(admissibility=False).admissibility is None and not built  # its own file now
    complete = cached_atlas()  # only the one without is cached: its admissibility is measured
    assert not built and _admissibility_values(complete) == _admissibility_values(atlas)
    assert _admissibility_values(load_atlas(cache_path())) == _admissibility_values(atlas)


def _admissibility_values(atlas):
    return [(a.label, np.asarray(a.values()).tobytes()) for a in atlas.admissibility]


def test_a_morphology_sweep_builds_its_atlases_without_admissibility(tmp_path, monkeypatch, atlas):
    from quadgait.maps import morphology

    monkeypatch.setenv("QUADGAIT_CACHE", str(tmp_path))
    asked = []

    def build(p, admissibility=True, **kw):
        asked.append(admissibility)
        return atlas if admissibility else dataclasses.replace(atlas, admissibility=None)

    monkeypatch.setattr("quadgait.atlas.storage.build_atlas", build)
    assert [a.admissibility for a in morphology.morphology_sweep([qg.Params()])] == [None]
    assert asked == [False]


def test_every_body_has_a_cache_file_of_its_own():
    # a grid made by linspace holds lb = 0.39999999999999997 next to a body given as 0.4: in 12 digits both were
    # "lb0.4", so each one's atlas was rebuilt over the other's
    grid = float(np.linspace(0.35, 0.65, 13)[2])
    assert grid != 0.4
    a, b = cache_path(qg.Params(lb=grid, kr=1.5)), cache_path(qg.Params(lb=0.4, kr=1.5))
    assert a != b and b.name == f"atlas_f{ATLAS_FORMAT}_k10_omega220_J2_lb0.4_kr1.5_L1_l01.npz"
    short = f"atlas_f{ATLAS_FORMAT}_k10_omega220_J2_lb0.5_kr1_L1_l01.npz"
    assert cache_path(qg.Params()).name == short  # short names stay short


def test_build_atlas_checks_arguments(atlas):
    with pytest.raises(ValueError, match="max_speed"):
        qg.build_atlas(max_speed=-1)
    with pytest.raises(ValueError, match="jobs"):
        qg.build_atlas(jobs=0)
    with pytest.raises(ValueError, match="not both"):
        qg.build_atlas(max_speed=5.0, options=qg.ContinuationOptions())
    with pytest.raises(ValueError, match="options must be"):
        qg.build_atlas(options={"p_max": 5})
    with pytest.raises(ValueError, match="balanced body with lb = 0.4"):
        qg.build_atlas(qg.Params(lb=0.4), reference=atlas)
    # the engine's default p_min (unbounded) or the gait problems' (-0.5) would let backward gaits in: refused, not
    # raised to 0 behind the caller
    with pytest.raises(ValueError, match="forward gaits only: options.p_min must be at least 0, got -inf"):
        qg.build_atlas(options=qg.ContinuationOptions(p_max=5.0))
    with pytest.raises(ValueError, match="forward gaits only: options.p_min must be at least 0, got -0.5"):
        qg.build_atlas(options=gait_options(p_max=5.0))
    with pytest.raises(ValueError, match="got -0.1"):
        AtlasBuilder(qg.Params(), qg.ContinuationOptions(p_min=-0.1)).build()


def test_plot_branches(atlas):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from quadgait.figures import plotting as qp

    fig, ax = plt.subplots()
    arts = qp.plot_branches(atlas, ax=ax)
    colours = {line.get_color() for line in ax.get_lines() if line.get_linestyle() in ("-", "--")}
    assert {qp.FAMILY_COLORS[lab] for lab in qg.FAMILIES} <= colours
    # the families are named on their curves; the legend explains the two line styles and the stable band
    assert ax.get_legend() is not None and len(ax.get_legend().get_texts()) == 2 + 1
    ax.cla()
    qp.plot_branches(atlas, ax=ax, labels=False)  # without names on the curves, the legend lists the families
    assert len(ax.get_legend().get_texts()) == 9 + 1  # the paper's nine (chapter 13 draws the pace too)
    assert arts
    plt.close(fig)


def test_energy_conserved_over_strides_of_every_family(atlas):
    """Every family conserves energy over a whole stride to 1e-10 (the energy test, on the atlas)."""
    for lab, pts in atlas.families.items():
        for z in pts[:: max(1, len(pts) // 6)]:
            tr = qg.simulate(z, samples=200)
            assert np.ptp(tr.energy) < 1e-10, (lab, z[0], np.ptp(tr.energy))
