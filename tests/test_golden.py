"""The algorithm's version moves with the values it computes (tests/golden.py says why and how)."""

import json

import numpy as np

import golden
from quadgait._version import ALGORITHM

#: How far a number may move and still be the same value: the stored gaits solve their equations to a
#: residual of 1e-9, and a machine with other floating-point instructions (fused multiply-adds) can round
#: the last bits differently; a change of the algorithm moves points by far more (a point of a branch
#: moves by its step, about 1e-2).
RTOL = 1e-9


def test_the_default_atlas_is_the_golden_one_unless_the_algorithm_s_version_was_bumped(atlas):
    want = json.loads(golden.GOLDEN.read_text())
    got = golden.fingerprint(atlas)
    if want["algorithm"] != ALGORITHM:
        raise AssertionError(
            f"ALGORITHM is {ALGORITHM}, the golden atlas is of {want['algorithm']}: "
            "write it again (make golden) and commit tests/data/golden_atlas.json"
        )
    diff = golden.compare(got, want, RTOL)
    assert not diff, (
        "the default atlas is not the golden one, and quadgait._version.ALGORITHM was not bumped. If the change "
        "is meant, bump it (caches and the shipped map go stale: make map) and run make golden; where it differs:\n  "
        + "\n  ".join(diff[:10])
    )


def test_the_comparison_sees_a_moved_point_a_lost_point_and_a_renamed_junction(atlas):
    want = golden.fingerprint(atlas)
    assert golden.compare(want, want, 0.0) == []
    label = next(iter(atlas.families))
    moved = json.loads(json.dumps(want))
    moved["families"][label]["sum"][0] *= 1 + 1e-7
    assert golden.compare(moved, want, RTOL) and not golden.compare(moved, want, 1e-6)
    lost = json.loads(json.dumps(want))
    lost["families"][label]["points"] -= 1
    assert golden.compare(lost, want, np.inf)
    renamed = json.loads(json.dumps(want))
    renamed["junctions"][0]["name"] += "x"
    assert golden.compare(renamed, want, np.inf)
    fewer = json.loads(json.dumps(want))
    fewer["special"].pop()
    assert golden.compare(fewer, want, np.inf)
