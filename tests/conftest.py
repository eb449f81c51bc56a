import os
from pathlib import Path

import pytest

import quadgait as qg
from quadgait.atlas.storage import cache_path, save_atlas


def pytest_collection_modifyitems(items):
    # the cache folder must be the test run's own (see the conftest.py at the top of the repository)
    home = Path.home() / ".cache" / "quadgait"
    assert Path(os.environ["QUADGAIT_CACHE"]).resolve() != home.resolve(), "tests must not use ~/.cache/quadgait"


@pytest.fixture(scope="session")
def params():
    return qg.Params()


@pytest.fixture(scope="session")
def hop():
    return qg.hopping_in_place(apex_height=1.2)


@pytest.fixture(scope="session")
def pronking():
    """Pronking solutions at apex speeds 1 to 10.5 (found from hopping in place, one from the other)."""
    out = {}
    z = None
    for dx in (1.0, 3.0, 5.0, 7.5, 10.5):
        z = qg.find_pronking(dx, z0=z)
        out[dx] = z
    return out


@pytest.fixture(scope="session")
def atlas():
    """The default atlas, built once (with its branches) and put in the run's cache for everyone else."""
    a = qg.cached_atlas()
    if not a.branches:  # loaded from a kept cache: rebuild once for the branches, which files do not hold
        a = qg.build_atlas()
        save_atlas(a, cache_path())
    return a


@pytest.fixture(scope="session")
def unbalanced():
    """The atlas of the body with soft hind legs (kr = 0.75), without admissibility, from the run's cache."""
    return qg.cached_atlas(qg.Params(kr=0.75), admissibility=False)
