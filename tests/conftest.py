"""Shared fixtures, built once per session."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def real_cracks():
    """The 12 development photographs with their masks (loaded once)."""
    from cracklib.pipeline.io import load_real_crack, real_crack_ids

    return {i: load_real_crack(i) for i in real_crack_ids()}
