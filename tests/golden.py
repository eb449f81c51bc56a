"""The golden atlas: a fingerprint of the default atlas, kept with the algorithm's version that computed it.

Caches and the shipped body map are stamped with :data:`quadgait._version.ALGORITHM`, not with a hash of
the sources, so they go stale only when that number is bumped. ``tests/test_golden.py`` holds the number
to the values: it fails when the default atlas is no longer the golden one and the number was not bumped.

    python tests/golden.py           # compare the default atlas with the golden file (largest difference)
    python tests/golden.py --write   # after bumping ALGORITHM: write the golden file from the default atlas

The fingerprint has every family's point count, first and last point and column sums (so a change of any
point moves it), the hopping points, every junction, the multipliers' moduli, every stability change and
every special point of the branches.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

GOLDEN = Path(__file__).with_name("data") / "golden_atlas.json"


def _vec(a) -> list:
    return [float(v) for v in np.ravel(np.asarray(a, dtype=float))]


def fingerprint(atlas) -> dict:
    """The numbers and labels of ``atlas`` that :func:`compare` checks (plain JSON data)."""
    from quadgait._version import ALGORITHM

    fam = {
        label: {"points": len(z), "first": _vec(z[0]), "last": _vec(z[-1]), "sum": _vec(z.sum(axis=0))}
        for label, z in atlas.families.items()
    }
    return {
        "algorithm": ALGORITHM,
        "families": fam,
        "hopping": {"points": len(atlas.hopping), "sum": _vec(atlas.hopping.sum(axis=0))},
        "junctions": [
            {"parent": j.parent, "child": j.child, "kind": j.kind, "name": j.name, "z": _vec(j.z)}
            for j in atlas.junctions
        ],
        "multipliers": {label: _vec(np.abs(m).sum(axis=0)) for label, m in atlas.multipliers.items()},
        "stability": [{"label": c.label, "kind": c.kind, "z": _vec(c.z)} for c in atlas.stability],
        "special": [{"label": s.label, "kind": s.kind, "category": s.category, "z": _vec(s.z)} for s in atlas.special],
    }


def compare(got, want, rtol: float, path: str = "") -> list:
    """Where two fingerprints differ: labels, counts and kinds exactly, numbers beyond ``rtol`` (``[]`` if nowhere)."""
    if isinstance(want, dict):
        if not isinstance(got, dict) or set(got) != set(want):
            return [f"{path or 'top'}: keys {sorted(got) if isinstance(got, dict) else got} != {sorted(want)}"]
        return [d for k in want for d in compare(got[k], want[k], rtol, f"{path}.{k}".lstrip("."))]
    if isinstance(want, list) and want and all(isinstance(v, float) for v in want):
        a, b = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
        if a.shape != b.shape:
            return [f"{path}: {a.shape} values, the golden atlas has {b.shape}"]
        worst = float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b)), initial=0.0))
        return [f"{path}: differs by {worst:.3g} (relative, at least 1 absolute)"] if worst > rtol else []
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{path}: {len(got) if isinstance(got, list) else got} items, the golden atlas has {len(want)}"]
        return [d for i, (g, w) in enumerate(zip(got, want, strict=True)) for d in compare(g, w, rtol, f"{path}[{i}]")]
    return [] if got == want else [f"{path}: {got!r} != {want!r}"]


def largest_difference(got, want) -> float:
    """The largest relative difference of any number (``inf`` where the structure differs)."""
    if not compare(got, want, np.inf):
        for rtol in (0.0, *np.logspace(-16, 0, 65)):
            if not compare(got, want, rtol):
                return float(rtol)
    return float("inf")


def main(argv=None) -> int:
    import quadgait as qg

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="write the golden file from the default atlas")
    args = ap.parse_args(argv)
    got = fingerprint(qg.build_atlas())
    if args.write:
        GOLDEN.write_text(json.dumps(got, indent=1) + "\n")
        print(f"wrote {GOLDEN} (algorithm {got['algorithm']})")
        return 0
    want = json.loads(GOLDEN.read_text())
    diff = largest_difference({**got, "algorithm": 0}, {**want, "algorithm": 0})
    print(f"algorithm {got['algorithm']} (golden file: {want['algorithm']}); largest difference {diff:.3g}")
    for line in compare(got, want, 0.0)[:20]:
        print(" ", line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
