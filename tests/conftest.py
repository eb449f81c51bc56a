import pytest

import quadgait as qg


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
