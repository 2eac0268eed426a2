"""Shared fixtures, built once per session, and the order the tests run in."""

from __future__ import annotations

import os

import pytest

# Several pytest workers, each starting kernels that run torch on two threads, share the
# cores: an OpenMP thread waiting for work sleeps instead of spinning on a core another
# process needs (set before torch is imported; the arithmetic and thread counts are the same).
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

#: The xdist group of the tests that read one run of the whole quick suite
#: (tests/test_suite.py's ``quick_run`` fixture and ``QUICK_RUN``): on several workers
#: (``make test``: pytest-xdist, ``--dist loadgroup``) they all go to one, so it runs once.
QUICK_RUN = "quick_run"


def pytest_collection_modifyitems(config, items):
    """Longest first: the quick suite's tests, then the other notebook runs, then the rest.

    On several workers the long runs start at once and the short tests fill the
    other cores beside them; alone, the order changes nothing a test checks.
    """

    def rank(item):
        group = item.get_closest_marker("xdist_group")
        if group is not None and group.args and group.args[0] == QUICK_RUN:
            return 0
        return 1 if item.get_closest_marker("slow") else 2

    items.sort(key=rank)  # stable: collection order within a rank


@pytest.fixture(scope="session")
def real_cracks():
    """The 12 development photographs with their masks (loaded once)."""
    from cracklib.pipeline.io import load_real_crack, real_crack_ids

    return {i: load_real_crack(i) for i in real_crack_ids()}
