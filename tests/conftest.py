"""Shared packings, generated once per test session."""

import pytest

from packings import generate_packing


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "readme: runs a document's commands end to end (select with -m readme)"
    )


@pytest.fixture(scope="module")
def plt():
    """matplotlib's pyplot on the Agg backend (nothing reaches a screen); every figure a
    module left open is closed after it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


@pytest.fixture(scope="session")
def packings_by_kind():
    """Packings of both protocols and conventions at the sizes the tests need.

    The paper protocol is run at N = 64 (it needs ~1000 LPs there); slp at N = 128.
    """
    cache = {}

    def get(protocol, convention, n=None, seed=0):
        n = n or (64 if protocol == "paper" else 128)
        key = (protocol, convention, n, seed)
        if key not in cache:
            cache[key] = generate_packing(
                n=n, rng=seed, protocol=protocol, convention=convention, call="pytest"
            )
        return cache[key]

    return get


# property tests: a fixed, derandomised example budget, so that CI is reproducible
# and its time bounded (scipy's profile)
from hypothesis import settings  # noqa: E402

settings.register_profile("ci", max_examples=30, derandomize=True, database=None, deadline=None)
settings.load_profile("ci")
