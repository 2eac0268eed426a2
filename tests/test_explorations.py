"""The online modalities' runs and the cache of their scans."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cracklib.pipeline import paths
from cracklib.pipeline.datasets import load_or_explore
from cracklib.types import Recording
from emulator.rig import MODALITIES, modality_runs


def test_modality_runs_counts_and_reproducible():
    a = modality_runs(n_orientations=2, n_multi=1, n_occluded=3, n_painted=1, rng=4)
    b = modality_runs(n_orientations=2, n_multi=1, n_occluded=3, n_painted=1, rng=4)
    mods = [r[0] for r in a]
    assert mods.count(MODALITIES[1]) == 3 and mods.count(MODALITIES[2]) == 1
    assert mods.count(MODALITIES[0]) == 2 * 9 + 1  # every crack tile twice, one board
    assert [(r[1], r[3].yaw_rad) for r in a] == [(r[1], r[3].yaw_rad) for r in b]
    with pytest.raises(ValueError, match="'n_painted' must be an integer >= 0"):
        modality_runs(n_orientations=1, n_multi=0, n_occluded=0, n_painted=-1, rng=0)


def test_load_or_explore_caches(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "PROCESSED", tmp_path)
    calls = []

    def explore():
        calls.append(1)
        rec = Recording(np.arange(4) / 400, {"P": np.ones(4)}, {"acquisition_id": "e000-d0-n0"})
        return [rec], pd.DataFrame({"exploration": ["e000"], "nodes": [1]})

    recs, table, folder = load_or_explore({"seed": 1}, explore)
    recs2, table2, folder2 = load_or_explore({"seed": 1}, explore)
    assert calls == [1] and folder == folder2 and folder.parent == tmp_path
    assert [r.name for r in recs2] == ["e000-d0-n0"]
    pd.testing.assert_frame_equal(table, table2)
    load_or_explore({"seed": 2}, explore)  # other parameters: explored again
    assert calls == [1, 1]
    (folder / "explorations.parquet").unlink()  # a run killed before the table: a miss
    load_or_explore({"seed": 1}, explore)
    assert len(calls) == 3
