"""Body maps: the grid, what a body keeps, the Zarr store, resuming after Ctrl-C or a kill, and a Dask cluster.

The bodies are balanced bodies that differ in J, with atlases up to apex
speed 5 (about a second each): five families and their junctions, enough
to exercise everything a map stores.
"""

import dataclasses
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr

import quadgait as qg
from quadgait.atlas.core import Atlas, Junction
from quadgait.maps import morphology
from quadgait.maps import store as mapfile

GRID = {"lb": 0.5, "kr": 1.0, "J": "1.8:2.2:3", "max_speed": 5.0}
CLI_GRID = ["--lb", "0.5", "--kr", "1", "--J", "1.8:2.2:3", "--max-speed", "5"]


@pytest.fixture(scope="module")
def reference_store(tmp_path_factory):
    """The store of GRID's map, computed in this process in one go."""
    store = tmp_path_factory.mktemp("reference") / "map.zarr"
    morphology.body_map(**GRID, store=store)
    return store


@pytest.fixture(scope="module")
def reference(reference_store):
    """The map of GRID as read from its store."""
    return qg.open_map(reference_store)


# -- the grid
@pytest.mark.parametrize(
    ("spec", "values"),
    [("2", [2.0]), ("0.35:0.65:31", np.linspace(0.35, 0.65, 31)), ("1:1:1", [1.0]), ([0.4, 0.5], [0.4, 0.5]), (2, [2])],
)
def test_a_grid_axis_is_a_number_a_range_with_both_ends_or_a_list(spec, values):
    assert np.array_equal(mapfile.grid_axis("lb", spec), values)


@pytest.mark.parametrize(
    ("spec", "says"),
    [
        ("0.3:0.6", "START:STOP:N"),
        ("0.3:0.6:0", "START:STOP:N"),
        ("0.3:0.6:1", "START:STOP:N"),
        ("0.3:0.6:2.5", "START:STOP:N"),
        ("a", "START:STOP:N"),
        ("nan", "finite"),
        ([0.5, 0.4], "increasing"),
        ([0.5, 0.5], "increasing"),
        ([], "at least one"),
    ],
)
def test_a_bad_grid_axis_says_what_is_allowed(spec, says):
    with pytest.raises(ValueError, match=says):
        mapfile.grid_axis("lb", spec)


def test_a_grid_with_a_body_that_is_not_allowed_is_refused_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="lb must satisfy 0 < lb < 1"):
        morphology.body_map(lb="0.5:1.2:3", store=tmp_path / "m.zarr")
    with pytest.raises(ValueError, match="max_speed must be a positive number"):
        morphology.body_map(max_speed=-1.0, store=tmp_path / "m.zarr")
    with pytest.raises(ValueError, match="max_speed must be at most"):
        morphology.body_map(max_speed=1e3, store=tmp_path / "m.zarr")
    with pytest.raises(ValueError, match="executor must be a concurrent.futures.Executor, got int"):
        morphology.body_map(executor=2, store=tmp_path / "m.zarr")
    with pytest.raises(ValueError, match="jobs must be a positive integer"):
        morphology.body_map(jobs=0, store=tmp_path / "m.zarr")
    assert not (tmp_path / "m.zarr").exists()


# -- what a body keeps
def _jz(dx: float) -> np.ndarray:
    """A junction's ``Z`` at apex speed ``dx`` (period 1, everything else 0)."""
    return np.r_[dx, np.zeros(20), 1.0]


def _hand_built_atlas():
    """Two pieces of BG (one going back in speed) and one HG point; stability set by hand."""
    bg = np.zeros((7, 22))
    bg[:, 0] = [1.0, 1.5, 2.0, 2.5, 2.2, 1.3, 1.2]  # a piece up to 2.5, a second one back down
    hg = np.zeros((2, 22))
    hg[:, 0] = [3.0, 3.2]
    gg = np.zeros((1, 22))  # one point: the label at the end of another branch, not a family
    gg[0, 0] = 3.2
    js = [
        Junction("BG", "HG", "end", _jz(3.0), "B"),
        Junction("PF", "BG", "switch", _jz(1.0), "A"),
        Junction("BG", "HG", "switch", _jz(3.0), "B"),  # the same place as the end
    ]
    flags = {"BG": np.array([1, 1, 0, 1, 1, 1, 0], bool), "HG": np.array([1, 0], bool), "GG": np.array([1], bool)}

    class _Atlas(Atlas):  # stability set by hand
        def stable(self, label):
            return flags[label]

    return _Atlas(
        families={"BG": bg, "HG": hg, "GG": gg},
        segments={"BG": np.array([[0, 4], [4, 7]]), "HG": np.array([[0, 2]]), "GG": np.array([[0, 1]])},
        hopping=np.zeros((0, 22)),
        junctions=js,
        params=qg.Params(),
        multipliers={"BG": [None] * 7, "HG": [None] * 2, "GG": [None]},
    )


def test_a_body_keeps_ranges_stable_speeds_and_each_junction_once_by_speed():
    out = mapfile.summarize(_hand_built_atlas())
    f = {lab: i for i, lab in enumerate(qg.FAMILIES)}
    assert out["exists"][f["BG"]] and out["exists"][f["HG"]] and not out["exists"][f["PF"]]
    assert not out["exists"][f["GG"]] and np.isnan(out["speed_min"][f["GG"]])
    assert (out["speed_min"][f["BG"]], out["speed_max"][f["BG"]]) == (1.0, 2.5)
    assert (out["stable_min"][f["BG"]], out["stable_max"][f["BG"]]) == (1.0, 2.5)
    # stable neighbours: 1-1.5 on the first piece (2.0 is unstable, so 2.5 has no stable neighbour there),
    # 2.2-1.3 on the second (1.2 is unstable). Their union is 1-2.2: 1.3-1.5 counts once (a sum would be 1.4).
    assert out["stable_length"][f["BG"]] == pytest.approx(1.2)
    assert out["stable_length"][f["HG"]] == 0.0  # one stable point is no interval
    assert out["stable_min"][f["HG"]] == out["stable_max"][f["HG"]] == 3.0
    assert np.isnan(out["speed_min"][f["PF"]])
    assert list(out["junction_speed"][:2]) == [1.0, 3.0] and np.isnan(out["junction_speed"][2])
    assert list(out["junction_parent"][:3]) == ["PF", "BG", ""]
    assert list(out["junction_child"][:2]) == ["BG", "HG"] and list(out["junction_name"][:2]) == ["A", "B"]


def test_a_body_with_many_junctions_keeps_them_all():
    """An unbalanced body of the 31 x 31 map has 36 junction places: more than the first cap of 32 (it failed)."""
    atlas = _hand_built_atlas()
    js = [Junction("BG", "HG", "switch", _jz(1 + 0.01 * k), "") for k in range(40)]
    out = mapfile.summarize(dataclasses.replace(atlas, junctions=js))
    assert np.isfinite(out["junction_speed"]).sum() == 40 and out["junction_speed"][39] == pytest.approx(1.39)
    js = [Junction("BG", "HG", "switch", _jz(1 + 0.01 * k), "") for k in range(mapfile.MAX_JUNCTIONS + 1)]
    with pytest.raises(ValueError, match=f"keeps at most {mapfile.MAX_JUNCTIONS}"):
        mapfile.summarize(dataclasses.replace(atlas, junctions=js))


def test_a_body_keeps_each_junction_place_once_by_the_atlas_s_rule():
    """One rule for the atlas and the map (atlas.distinct_junctions; issue 25): the same two families at the same
    point within SAME_POINT in Z, up to the pair exchanges. The map's own rule keyed on dx and dphi rounded to 6
    digits: a switch and an end 1e-9 apart across a rounding boundary were two places, and two points with the
    same rounded dx and dphi but another footfall timing were one."""
    switch, end = _jz(3.0000005 - 1e-9), _jz(3.0000005 + 1e-9)  # round(., 6) gives 3.0 and 3.000001
    other = _jz(3.5)
    other[13] = 0.3  # the same dx and dphi, another touchdown: another place
    js = [
        Junction("BG", "HG", "switch", switch, "B"),
        Junction("BG", "HG", "end", end, "B"),
        Junction("BG", "HG", "switch", _jz(3.5), ""),
        Junction("BG", "HG", "end", other, ""),
    ]
    out = mapfile.summarize(dataclasses.replace(_hand_built_atlas(), junctions=js))
    assert np.isfinite(out["junction_speed"]).sum() == 3
    assert list(out["junction_speed"][:3]) == [switch[0], 3.5, 3.5]
    # the atlas keeps a switch and an end at one place apart (by kind), the map once
    assert len(qg.atlas.distinct_junctions(js)) == 4 and len(qg.atlas.distinct_junctions(js, by_kind=False)) == 3
    mirrored = Junction("BG", "HG", "switch", qg.symmetry.swap(switch, "H"), "B")  # a pair exchange: the same
    assert len(qg.atlas.distinct_junctions([js[0], mirrored])) == 1


def test_a_failed_body_keeps_one_line():
    out = mapfile.failed("ContinuationError: no gait\n  of the balanced body")
    assert out["status"] == mapfile.FAILED and out["reason"] == "ContinuationError: no gait of the balanced body"


# -- the map
def test_every_body_of_the_map_is_its_atlas_summarized(reference):
    assert dict(reference.sizes) == {
        "lb": 1,
        "kr": 1,
        "J": 3,
        "family": len(qg.FAMILIES),
        "junction": mapfile.MAX_JUNCTIONS,
    }
    assert (reference["status"] == mapfile.DONE).all()
    assert reference.attrs["quadgait_map_format"] == mapfile.MAP_FORMAT
    assert reference.attrs["quadgait_version"] == qg.__version__ and reference.attrs["max_speed"] == 5.0
    # as a sweep builds it: its folds and stability changes not located (they would be stored points of the atlas)
    built = qg.build_atlas(qg.Params(J=2.2), max_speed=5.0, locate_changes=False, admissibility=False)
    expected = mapfile.summarize(built)
    body = reference.isel(lb=0, kr=0, J=2)
    for key, value in expected.items():
        got = body[key].values
        assert np.array_equal(got, value, equal_nan=got.dtype.kind == "f"), key
    assert body["exists"].sel(family="HG")
    # the gallops start at F and G above 5 here; below 5 they are reached where the pace crosses them (4.94)
    assert 4.9 < body["speed_min"].sel(family="GG") < body["speed_max"].sel(family="GG") <= 5.0
    assert 0 < body["speed_min"].sel(family="HG") < body["speed_max"].sel(family="HG") <= 5.0


def test_a_store_is_resumed_not_recomputed_and_refuses_another_grid(tmp_path, reference_store, reference, monkeypatch):
    store = tmp_path / "map.zarr"
    shutil.copytree(reference_store, store)

    def not_again(*args):
        raise AssertionError("a finished body was computed again")

    monkeypatch.setattr(morphology, "map_body", not_again)
    xr.testing.assert_identical(morphology.body_map(**GRID, store=store), reference)
    with pytest.raises(ValueError, match="holds a map over J = 1.8:2.2:3, not 2"):
        morphology.body_map(**{**GRID, "J": 2.0}, store=store)
    with pytest.raises(ValueError, match="up to apex speed 5, not 6"):
        morphology.body_map(**{**GRID, "max_speed": 6.0}, store=store)
    monkeypatch.setattr(mapfile, "map_id", lambda: "other code")
    with pytest.raises(ValueError, match="was made by another algorithm"):
        morphology.body_map(**GRID, store=store)


def test_open_map_refuses_what_is_not_a_readable_map(tmp_path, reference):
    with pytest.raises(ValueError, match="no body map there"):
        qg.open_map(tmp_path / "none.zarr")
    (tmp_path / "file.zarr").write_text("x")
    with pytest.raises(ValueError, match="a file is"):
        qg.open_map(tmp_path / "file.zarr")
    store = tmp_path / "map.zarr"
    reference.to_zarr(store, zarr_format=2, consolidated=True)
    (store / ".zmetadata").write_text("{not json")
    with pytest.raises(ValueError, match="not a readable body map"):
        qg.open_map(store)
    other = tmp_path / "other.zarr"
    xr.Dataset({"x": ("a", [1.0])}).to_zarr(other, zarr_format=2, consolidated=True)
    with pytest.raises(ValueError, match="not a quadgait body map"):
        qg.open_map(other)


def test_a_saved_map_is_one_chunk_per_variable_and_reads_back_the_same(tmp_path, reference):
    out = mapfile.save_map(reference, tmp_path / "shipped.zarr")
    xr.testing.assert_identical(qg.open_map(out), reference)
    assert len(list((out / "speed_min").iterdir())) <= 3  # .zarray, .zattrs and one chunk
    assert mapfile.check_bodies(out) == {}
    mapfile.save_map(reference.isel(J=[0]), out)  # replaced
    assert qg.open_map(out).sizes["J"] == 1


# -- stores checked for what they claim (issue 26, item 3)
BODY = (0, 0, 1)  # the middle body of GRID (J = 2)


def _chunk(store, name, index=BODY) -> Path:
    """The file of body ``index``'s chunk of variable ``name`` in a store with a chunk per body."""
    return store / name / ".".join(map(str, index + (0,) * (zarr.open_array(store / name, mode="r").ndim - 3)))


def _delete(store, name, index=BODY):
    _chunk(store, name, index).unlink()


def _junk(store, name, index=BODY):
    _chunk(store, name, index).write_bytes(b"these are not the bytes of a chunk")


def _truncate(store, name, index=BODY):
    f = _chunk(store, name, index)
    f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])


def _slower_than_zero(store, name, index=BODY):
    zarr.open_group(str(store), mode="r+")[name][index + (0,)] = -5.0  # PF: on every body


#: A way to damage a finished body's chunk, the variable, and what is said of it.
DAMAGE = [
    (_delete, "exists", "no exists chunk"),
    (_junk, "speed_max", "unreadable speed_max chunk"),
    (_truncate, "junction_name", "unreadable junction_name chunk"),
    (_slower_than_zero, "speed_min", "speed_min out of range"),
]
DAMAGE_IDS = [f"{damage.__name__[1:]} {name}" for damage, name, _ in DAMAGE]


def test_every_chunk_of_a_finished_body_is_stored_also_one_of_fill_values(reference_store):
    """``reason`` is ``""`` and ``stable_min`` often NaN on a done body: Zarr leaves such chunks out by default."""
    for name in (n for n, a in zarr.open_group(str(reference_store), mode="r").arrays() if a.ndim >= 3):
        assert all(_chunk(reference_store, name, (0, 0, j)).is_file() for j in range(3)), name
    assert mapfile.check_bodies(reference_store) == {}


@pytest.mark.parametrize(("damage", "name", "says"), DAMAGE, ids=DAMAGE_IDS)
def test_a_resumed_store_computes_a_damaged_body_again(
    tmp_path, reference_store, reference, monkeypatch, damage, name, says
):
    store = tmp_path / "map.zarr"
    shutil.copytree(reference_store, store)
    damage(store, name)
    computed = []

    def counted(params, max_speed=None):
        computed.append(params.J)
        return _real_map_body(params, max_speed)

    monkeypatch.setattr(morphology, "map_body", counted)
    with pytest.warns(UserWarning, match=rf"1 finished body was damaged \({says} at lb=0.5 kr=1 J=2\): computed again"):
        ran = morphology.body_map(**GRID, store=store)
    assert computed == [2.0]
    xr.testing.assert_identical(ran, reference)
    assert mapfile.check_bodies(store) == {}


@pytest.mark.parametrize(("damage", "name", "says"), DAMAGE, ids=DAMAGE_IDS)
def test_open_map_reads_a_damaged_body_as_pending_and_changes_nothing(
    tmp_path, reference_store, reference, damage, name, says
):
    store = tmp_path / "map.zarr"
    shutil.copytree(reference_store, store)
    damage(store, name)
    files = {f: f.read_bytes() for f in store.rglob("*") if f.is_file()}
    with pytest.warns(UserWarning, match=rf"1 finished body was damaged \({says} at .*\): read as pending"):
        ds = qg.open_map(store)
    assert ds["status"].values.tolist() == [[[mapfile.DONE, mapfile.PENDING, mapfile.DONE]]]
    others = {"J": [0, 2]}
    xr.testing.assert_identical(ds.isel(others), reference.isel(others))
    assert {f: f.read_bytes() for f in store.rglob("*") if f.is_file()} == files
    assert mapfile.check_bodies(store) == {BODY: says}


@pytest.mark.parametrize(("damage", "name", "says"), DAMAGE, ids=DAMAGE_IDS)
def test_a_damaged_chunk_of_a_saved_map_is_every_body_s_and_refused(tmp_path, reference, damage, name, says):
    store = mapfile.save_map(reference, tmp_path / "saved.zarr")
    damage(store, name, (0, 0, 0))  # the one chunk of the variable
    with pytest.raises(ValueError, match=rf"a damaged body map \({says}\)"):
        qg.open_map(store)


def test_a_failed_body_needs_its_status_and_reason_only(tmp_path, reference_store):
    store = tmp_path / "map.zarr"
    shutil.copytree(reference_store, store)
    group = zarr.open_group(str(store), mode="r+")
    for name in mapfile.BODY_VARS:
        if name not in mapfile.FAILED_VARS:
            _delete(store, name)  # a failed body never had them: these are the done body's
    mapfile.write_body(group, BODY, mapfile.failed("ContinuationError: no gait"))
    assert mapfile.check_bodies(group) == {}
    _delete(store, "reason")
    assert mapfile.check_bodies(group) == {BODY: "no reason chunk"}
    group["reason"].with_config({"write_empty_chunks": True})[BODY] = ""
    assert mapfile.check_bodies(group) == {BODY: "reason out of range"}


def test_junction_speeds_pick_a_pair_on_every_body(reference):
    hg = mapfile.junction_speeds(reference, "BG", "HG")
    assert hg.dims == ("lb", "kr", "J") and np.isfinite(hg).all()
    body = reference.isel(lb=0, kr=0, J=1)
    where = (body["junction_parent"] == "BG") & (body["junction_child"] == "HG")
    assert float(hg.isel(lb=0, kr=0, J=1)) == float(body["junction_speed"].where(where).min())
    assert np.isnan(mapfile.junction_speeds(reference, "GG", "PF")).all()
    with pytest.raises(ValueError, match="unknown gait family 'XX'"):
        mapfile.junction_speeds(reference, "XX", "HG")


def _status(store):
    try:
        return np.asarray(zarr.open_group(str(store), mode="r")["status"][...])
    except Exception:  # not made yet
        return None


def _sweep_until(store, n_done, sig):
    """Start the command-line sweep, send ``sig`` once ``n_done`` bodies are written; its exit code."""
    cmd = [sys.executable, "-m", "quadgait", "sweep", *CLI_GRID, "--out", str(store), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        status = _status(store)
        if status is not None and (status != 0).sum() >= n_done:
            proc.send_signal(sig)
            break
        time.sleep(0.05)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, err


@pytest.mark.slow
def test_an_interrupted_sweep_resumes_to_the_same_map(tmp_path, reference):
    """Ctrl-C after the first body, a killed client after the second: the third run gives the same map."""
    store = tmp_path / "map.zarr"
    rc, err = _sweep_until(store, 1, signal.SIGINT)
    assert rc == 130 and "interrupted; the finished bodies are kept" in err, err
    after_ctrl_c = (_status(store) != 0).sum()
    assert 1 <= after_ctrl_c < 3
    rc, _ = _sweep_until(store, after_ctrl_c + 1, signal.SIGKILL)
    assert rc == -signal.SIGKILL
    assert (_status(store) != 0).sum() < 3, "the kill came too late to test anything"
    out = subprocess.run(
        [sys.executable, "-m", "quadgait", "sweep", *CLI_GRID, "--out", str(tmp_path / "map.zarr"), "--quiet"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "3 bodies: 3 done, 0 failed" in out.stdout
    xr.testing.assert_identical(qg.open_map(store), reference)
    assert not list(tmp_path.glob(".map.zarr.*.partial")), "a half-made store was left"


def _dies_on_the_last_body(params, max_speed=None):
    if params.J > 2.1:
        os._exit(3)
    return _real_map_body(params, max_speed)


_real_map_body = morphology.map_body


@pytest.mark.slow
def test_a_dead_worker_stops_the_sweep_and_keeps_what_finished(tmp_path, reference, monkeypatch):
    store = tmp_path / "map.zarr"
    monkeypatch.setattr(morphology, "map_body", _dies_on_the_last_body)  # forked workers see it
    with pytest.raises(RuntimeError, match="a worker process died.*run again to resume"):
        morphology.body_map(**GRID, store=store, jobs=2)
    status = qg.open_map(store)["status"].values.ravel()
    assert status[2] == mapfile.PENDING
    monkeypatch.setattr(morphology, "map_body", _real_map_body)
    xr.testing.assert_identical(morphology.body_map(**GRID, store=store, jobs=2), reference)


@pytest.mark.slow
def test_the_sweep_runs_on_a_two_worker_dask_cluster(reference):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        ran = morphology.body_map(**GRID, executor=client.get_executor())  # no store: a temporary one
        workers = client.run(os.getpid)
    assert len(workers) == 2
    xr.testing.assert_identical(ran, reference)


# -- the map shipped with the book (chapter 14)
SHIPPED = Path(__file__).parents[1] / "book" / "data" / "body_map.zarr"


@pytest.fixture(scope="module")
def shipped():
    if not SHIPPED.exists():
        pytest.fail(f"{SHIPPED} is missing: make map")
    return qg.open_map(SHIPPED)


def test_the_shipped_map_is_complete_and_made_by_this_version_of_the_algorithm(shipped):
    """Stamped with the algorithm's version, not a hash of the code: an edit that changes no value keeps it valid
    (the recomputed bodies below check the values; tests/test_golden.py holds the version to them)."""
    assert dict(shipped.sizes)["lb"] >= 11 and dict(shipped.sizes)["kr"] >= 11
    assert (shipped["status"] != mapfile.PENDING).all(), "the shipped map has bodies that were never computed"
    assert mapfile.check_bodies(SHIPPED) == {}
    assert shipped.attrs["build_id"] == mapfile.map_id() == qg.atlas.build_id(), (
        "quadgait._version.ALGORITHM changed since the shipped map was made: run make map"
    )


@pytest.mark.shipped
@pytest.mark.parametrize("where", ["first", "middle", "last"])
def test_the_shipped_map_is_what_the_package_computes_on_a_coarse_grid(shipped, where):
    """A body of the coarse grid (first, middle and last lb, at the kr nearest 1) recomputed: the same values."""
    lbs = shipped["lb"].values
    lb = lbs[{"first": 0, "middle": len(lbs) // 2, "last": -1}[where]]
    kr = shipped["kr"].values[int(np.argmin(np.abs(shipped["kr"].values - 1.0)))]
    ran = morphology.body_map(lb=[lb], kr=[kr], J=shipped["J"].values, max_speed=shipped.attrs["max_speed"])
    want = shipped.sel(lb=[lb], kr=[kr])
    xr.testing.assert_identical(ran.drop_attrs(), want.drop_attrs())


def test_an_unbalanced_body_is_mapped_below_its_reference_s_speeds():
    """Seeds of the balanced body faster than the map's largest speed are left out, not an error."""
    ds = morphology.body_map(lb=0.5, kr=1.5, max_speed=3.0)
    body = ds.isel(lb=0, kr=0, J=0)
    assert int(body["status"]) == mapfile.DONE, str(body["reason"].values)
    assert body["exists"].sel(family="BE") and float(body["speed_max"].max()) <= 3.0


def test_the_map_figures_draw_on_the_current_axes_and_need_one_slice(reference):
    import inspect

    import matplotlib.pyplot as plt

    from quadgait.figures import mapplots

    assert inspect.signature(mapplots.plot_map).parameters["ax"].default is None
    assert inspect.signature(mapplots.balanced_line).parameters["ax"].default is None
    fig, ax = plt.subplots()
    mesh = mapplots.plot_map(reference["speed_min"].sel(family="BG"), x="J", y="lb", colorbar=False)
    assert mesh.axes is ax and ax.get_xlabel() == mapplots.MAP_LABELS["J"]
    with pytest.raises(ValueError, match="select one value of family"):
        mapplots.plot_map(reference["speed_min"], x="J", y="lb")
    fig2, axs = plt.subplots(3, 3)
    used = mapplots.existence_panels(
        reference.isel(lb=[0, 0], kr=[0, 0]).assign_coords(lb=[0.4, 0.5], kr=[1, 2]).isel(J=[0]),
        axs.flat,
        x="lb",
        y="kr",
    )
    assert len(used) == 9 and used[1].get_title() == "BG: 4 of 4"
    plt.close(fig)
    plt.close(fig2)
