"""Recordings through another mounting of the finger, for the tests."""

from __future__ import annotations

from cracklib.types import Recording


def mounted(rec: Recording, gains: dict) -> Recording:
    """``rec`` through another mounting: each channel times its gain."""
    return Recording(rec.t_s, {c: gains[c] * v for c, v in rec.channels.items()}, rec.meta)
