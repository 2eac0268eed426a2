"""Tests of cracklib.pipeline.experiments' glue (the models themselves: test_models.py)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cracklib.pipeline import experiments
from cracklib.types import Recording


def _recording(name, group):
    return Recording(np.arange(4) / 400.0, {"P": np.ones(4)},
                     {"acquisition_id": name, "group": group})  # fmt: skip


def test_score_groups_scores_each_group_once(monkeypatch):
    seen = []

    def fake_prepare(name, recordings, **kw):
        seen.append((name, [r.name for r in recordings]))
        return recordings

    def fake_score(test, train, **kw):
        return pd.DataFrame([{"model": "RF", "sensors": "P", "n": len(test), **kw}])

    monkeypatch.setattr(experiments, "prepare_setup", fake_prepare)
    monkeypatch.setattr(experiments, "score_models", fake_score)
    recs = [_recording("a", "textile"), _recording("b", "screws"), _recording("c", "textile")]
    out = experiments.score_groups(
        recs, lambda r: r.meta["group"], None, column="cover", seeds=(0,)
    )
    assert seen == [("screws", ["b"]), ("textile", ["a", "c"])]  # sorted groups, order kept
    assert list(out.columns[:2]) == ["cover", "model"]
    assert out["cover"].tolist() == ["screws", "textile"] and out["n"].tolist() == [1, 2]
    assert out["seeds"].tolist() == [(0,), (0,)]  # keyword arguments reach score_models
    assert out.index.tolist() == [0, 1]


def test_score_groups_rejects_nothing_to_score():
    with pytest.raises(ValueError, match="'recordings' is empty"):
        experiments.score_groups([], str, None)
