"""Tests of cracklib.pipeline.experiments' glue (the models themselves: test_models.py)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from mounting import mounted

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


def _setup(name, n, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(1600) / 400.0
    recs = []
    for k in range(n):
        crack = k % 2 == 1
        event = np.exp(-(((t - 2.0) / 0.08) ** 2)) if crack else 0.0
        chans = {c: 500 + rng.normal(0, 1, t.size) - 30 * event for c in ("D1", "D2", "D3", "P")}
        recs.append(Recording(t, chans, {"acquisition_id": f"{name}{k:02d}", "setup": name,
                                         "label": "crack" if crack else "no_crack"}))  # fmt: skip
    return experiments.prepare_setup(name, recs)


@pytest.fixture(scope="module")
def tiny_setups():
    return _setup("panda", 20, 0), _setup("rig2020", 10, 1)


def test_workers_train_the_same_models_as_one_process(tiny_setups, tmp_path, monkeypatch):
    """offline_experiment's results do not depend on how many processes trained the models."""
    import dataclasses

    import torch

    from cracklib.pipeline import paths

    train, test = tiny_setups
    kw = dict(models=("RF", "CNN"), subsets=["P", "D1,2,3+P"], seeds_rf=range(2),
              seeds_cnn=range(2), epochs=1, batch_size=4)  # fmt: skip
    out = {}
    threads = torch.get_num_threads()
    torch.set_num_threads(2)  # the workers train with this process's thread count
    for n_workers in (1, 2):
        monkeypatch.setattr(paths, "PROCESSED", tmp_path / f"w{n_workers}")
        trained = experiments.pretrain(
            [(m, s, seed) for m in kw["models"] for s in kw["subsets"] for seed in range(2)],
            train, epochs=1, batch_size=4, n_workers=n_workers)  # fmt: skip
        assert trained == (0 if n_workers == 1 else 8)
        out[n_workers] = experiments.offline_experiment(train, test, n_workers=n_workers, **kw)
        files = sorted(p.name for p in (tmp_path / f"w{n_workers}" / "models").iterdir())
        assert len([f for f in files if f.endswith((".pt", ".pkl"))]) == 8
        # a second call finds every model in the cache: nothing left to train
        assert experiments.pretrain([("CNN", "P", 0)], train, epochs=1, batch_size=4,
                                    n_workers=2) == 0  # fmt: skip
    torch.set_num_threads(threads)
    pd.testing.assert_frame_equal(out[1], out[2])
    # A warm call reads the result table: nothing is loaded or scored again, same frame.

    def fail(*args):
        raise AssertionError("scored again")

    monkeypatch.setattr(experiments, "_score_jobs", fail)
    pd.testing.assert_frame_equal(experiments.offline_experiment(train, test, **kw), out[2])
    with pytest.raises(AssertionError, match="scored again"):  # other settings: scored
        experiments.offline_experiment(train, test, **{**kw, "min_recall": 0.9})
    relabelled = dataclasses.replace(test, y=1 - test.y)  # same features, other labels
    with pytest.raises(AssertionError, match="scored again"):
        experiments.offline_experiment(train, relabelled, **kw)
    monkeypatch.undo()
    net1, _ = _trained(train, tmp_path / "w1", monkeypatch)
    net2, _ = _trained(train, tmp_path / "w2", monkeypatch)
    for (k, a), (_, b) in zip(net1.module.state_dict().items(), net2.module.state_dict().items(),
                              strict=True):  # fmt: skip
        assert torch.equal(a, b), k


def _trained(train, folder, monkeypatch):
    from cracklib.pipeline import paths

    monkeypatch.setattr(paths, "PROCESSED", folder)
    return experiments.trained_model("CNN", "D1,2,3+P", 1, train, epochs=1, batch_size=4)


def test_predictions_of_cached_models_are_cached(tiny_setups, tmp_path, monkeypatch):
    """A stored model's P(crack) on a setup's rows is read back, not recomputed; other rows,
    another setup or a model trained outside the cache are computed; a damaged entry is named."""
    from cracklib import tactile
    from cracklib.pipeline import paths
    from cracklib.pipeline.cache import CacheError

    train, test = tiny_setups
    monkeypatch.setattr(paths, "PROCESSED", tmp_path)
    net, _ = experiments.trained_model("CNN", "D1,2+P", 0, train, epochs=1, batch_size=4)
    first = experiments.predict("CNN", net, "D1,2+P", test)
    rows = np.array([3, 1])
    part = experiments.predict("CNN", net, "D1,2+P", test, rows)
    assert len(list((tmp_path / "predictions").glob("CNN_D12P-*.npy"))) == 2
    calls = []
    real = experiments._proba

    def counted(*args):
        calls.append(args[-1])
        return real(*args)

    monkeypatch.setattr(experiments, "_proba", counted)
    np.testing.assert_array_equal(experiments.predict("CNN", net, "D1,2+P", test), first)
    np.testing.assert_array_equal(experiments.predict("CNN", net, "D1,2+P", test, rows), part)
    np.testing.assert_allclose(part, first[rows], atol=1e-6)
    assert calls == []
    # the same model loaded again (another object) reads the same entry
    again, _ = experiments.trained_model("CNN", "D1,2+P", 0, train, epochs=1, batch_size=4)
    np.testing.assert_array_equal(experiments.predict("CNN", again, "D1,2+P", test), first)
    assert calls == []
    experiments.predict("CNN", net, "D1,2+P", train)  # another setup: computed
    own = tactile.fit_rf(experiments._xy(train.table, "P", slice(None)), train.y, seed=0)
    experiments.predict("RF", own, "P", test)  # not from the cache: computed, not stored
    assert len(calls) == 2 and len(list((tmp_path / "predictions").glob("*.npy"))) == 3
    for f in (tmp_path / "predictions").glob("*.npy"):
        f.write_bytes(b"not an array")
    with pytest.raises(CacheError, match="predictions"):
        experiments.predict("CNN", net, "D1,2+P", test)


def test_node_decisions_per_node_from_the_cache(tiny_setups, tmp_path, monkeypatch):
    import dataclasses

    from cracklib.pipeline import paths

    train, _ = tiny_setups
    monkeypatch.setattr(paths, "PROCESSED", tmp_path)
    recs = [_setup_recording(k) for k in range(6)]
    recs = [dataclasses.replace(r, meta={**r.meta, "exploration": f"e{k // 2}"})
            for k, r in enumerate(recs)]  # fmt: skip
    classifiers = [("RF", "P"), ("CNN", "D1,2+P")]
    first = experiments.node_decisions(recs, train, classifiers, epochs=1, batch_size=4,
                                       cache=True)  # fmt: skip
    assert list(first.columns) == ["exploration", "modality", "crack", "RF P", "CNN D1,2+P"]
    assert first.index.tolist() == [r.name for r in recs]
    assert first["exploration"].tolist() == ["e0", "e0", "e1", "e1", "e2", "e2"]
    assert len(list((tmp_path / "setups").glob("nodes-*.pkl"))) == 1

    def fail(*args):
        raise AssertionError("computed again")

    monkeypatch.setattr(experiments, "_setup_fields", fail)
    monkeypatch.setattr(experiments, "_proba", fail)
    again = experiments.node_decisions(recs, train, classifiers, epochs=1, batch_size=4,
                                       cache=True)  # fmt: skip
    pd.testing.assert_frame_equal(again, first)
    bare = [dataclasses.replace(r, meta={"acquisition_id": r.name}) for r in recs]
    with pytest.raises(ValueError, match="exploration"):
        experiments.node_decisions(bare, train, classifiers)


def test_the_level_forest_reads_a_node_alike_through_any_mounting(tmp_path, monkeypatch):
    """'RF-level': its decisions do not move with a channel's gain; its cache key holds the
    training set's levels and its predictions the tested set's."""
    from cracklib.pipeline import paths
    from cracklib.pipeline.cache import key

    monkeypatch.setattr(paths, "PROCESSED", tmp_path)
    rng = np.random.default_rng(3)
    t = np.arange(2400) / 400.0

    def recs(name, n, depth):
        out = []
        for k in range(n):
            crack = k % 2 == 1
            dip = depth * np.exp(-(((t - 4.0) / 0.08) ** 2)) if crack else 0.0
            chans = {c: (500.0 - dip) * (1 + rng.normal(0, 0.002, t.size)) for c in
                     ("D1", "D2", "D3", "P")}  # fmt: skip
            meta = {"acquisition_id": f"{name}{k:02d}", "label": "crack" if crack else "no_crack"}
            out.append(Recording(t, chans, meta))
        return out

    train_recs, test_recs = recs("tr", 40, 60.0), recs("te", 12, 60.0)
    gains = {"D1": 1.0, "D2": 1.0, "D3": 1.0, "P": 0.4}  # a mounting with 40 % of the light
    train = experiments.prepare_setup("panda", train_recs, with_images=False)
    test = experiments.prepare_setup("online", test_recs, with_images=False)
    low_recs = [mounted(r, gains) for r in test_recs]
    low = experiments.prepare_setup("online", low_recs, with_images=False)
    net, _ = experiments.trained_model("RF-level", "P", 0, train)
    plain = experiments.predict("RF-level", net, "P", test)
    np.testing.assert_allclose(experiments.predict("RF-level", net, "P", low), plain)
    assert ((plain >= 0.5) == (test.y == 1)).mean() >= 0.9  # it does tell the dips
    counts, _ = experiments.trained_model("RF", "P", 0, train)
    seen_low = experiments.predict("RF", counts, "P", low)
    assert not np.allclose(seen_low, experiments.predict("RF", counts, "P", test))
    assert len(list((tmp_path / "predictions").glob("RFlevel_P-*.npy"))) == 2
    # the same features over other levels: another model and other predictions
    relevelled = experiments.SetupData(**{**train.__dict__, "levels": train.levels * 2})
    tr = np.arange(10)

    def fit_key(model, setup):
        return key(experiments._fit_params(model, "P", 0, setup, tr, epochs=1, batch_size=1))

    assert fit_key("RF-level", train) != fit_key("RF-level", relevelled)
    assert fit_key("RF", train) == fit_key("RF", relevelled)  # the counts forest reads no level
    signed = experiments.prepare_setup("signed", [Recording(
        t, {**r.channels, "P": r.channels["P"] - 600.0}, r.meta) for r in test_recs[:2]],
        with_images=False)  # fmt: skip
    with pytest.raises(ValueError, match="channel 'P' of recording 'te00' has no positive"):
        experiments.predict("RF-level", net, "P", signed)
    # a notebook leaves the level forest out for such recordings, and says why
    assert experiments.usable_models(["RF", "RF-level"], train, None, test) == ["RF", "RF-level"]
    with pytest.warns(UserWarning, match="setup 'signed': channel.s. P have no positive"):
        assert experiments.usable_models(["RF", "RF-level"], train, signed) == ["RF"]
    with pytest.raises(ValueError, match="'models'"):
        experiments.usable_models(["RF", "SVM"], train)


def test_pretrain_errors_name_the_parameter(tiny_setups):
    train, _ = tiny_setups
    with pytest.raises(ValueError, match="'n_workers'"):
        experiments.pretrain([("RF", "P", 0)], train, n_workers=0)
    with pytest.raises(ValueError, match="'model'"):
        experiments.pretrain([("SVM", "P", 0)], train, n_workers=2)


def test_prepare_setup_cache_reads_what_it_computed(tmp_path, monkeypatch):
    from cracklib.pipeline import paths

    monkeypatch.setattr(paths, "PROCESSED", tmp_path)
    recs = [_setup_recording(k) for k in range(6)]
    fresh = experiments.prepare_setup("panda", recs)
    first = experiments.prepare_setup("panda", recs, cache=True)
    assert len(list((tmp_path / "setups").glob("panda-*.pkl"))) == 1

    def fail(*args):
        raise AssertionError("computed again")

    monkeypatch.setattr(experiments, "_setup_fields", fail)
    again = experiments.prepare_setup("panda", recs, cache=True)
    for got in (first, again):
        assert got.fingerprint == fresh.fingerprint and got.ids == fresh.ids
        pd.testing.assert_frame_equal(got.table, fresh.table)
        pd.testing.assert_frame_equal(got.time_table, fresh.time_table)
        np.testing.assert_array_equal(got.images, fresh.images)
        np.testing.assert_array_equal(got.y, fresh.y)
    # One sample changed (same ids): another entry, computed.
    changed = [*recs[:-1], _setup_recording(5, shift=1.0)]
    with pytest.raises(AssertionError, match="computed again"):
        experiments.prepare_setup("panda", changed, cache=True)
    with pytest.raises(AssertionError, match="computed again"):  # images asked for or not
        experiments.prepare_setup("panda", recs, cache=True, with_images=False)


def _setup_recording(k, shift=0.0):
    rng = np.random.default_rng(k)
    t = np.arange(1600) / 400.0
    chans = {c: 500 + shift + rng.normal(0, 1, t.size) for c in ("D1", "D2", "D3", "P")}
    return Recording(t, chans, {"acquisition_id": f"a{k}", "setup": "panda",
                                "label": "crack" if k % 2 else "no_crack"})  # fmt: skip


def test_a_workers_error_reaches_the_caller(tiny_setups, tmp_path):
    import dataclasses

    train, _ = tiny_setups
    no_images = dataclasses.replace(train, images=None)  # a network cannot train on this
    with pytest.raises(TypeError, match="NoneType"):
        experiments.pretrain([("CNN", "P", 0), ("CNN", "P", 1)], no_images, epochs=1,
                             batch_size=4, n_workers=2, folder=tmp_path)  # fmt: skip
    assert not list(tmp_path.glob("*.pt"))  # nothing half-written


NO_GUARD_SCRIPT = """
import subprocess
import sys

import numpy as np
from cracklib.pipeline import experiments
from cracklib.types import Recording

rng = np.random.default_rng(0)
t = np.arange(800) / 400.0
recs = []
for k in range(12):
    dip = 30.0 * np.exp(-(((t - 1.0) / 0.05) ** 2)) if k % 2 else 0.0
    chans = {c: 500 + rng.normal(0, 1, t.size) - dip for c in ("D1", "D2", "D3", "P")}
    recs.append(Recording(t, chans, {"acquisition_id": f"a{k:02d}", "setup": "panda",
                                     "label": "crack" if k % 2 else "no_crack"}))
train = experiments.prepare_setup("panda", recs, with_images=False)
n = experiments.pretrain([("RF", "P", 0), ("RF", "P", 1)], train, n_workers=2, folder=FOLDER)
print("trained", n)
"""


def test_workers_start_from_a_script_without_a_main_guard(tmp_path):
    """A spawned worker imports the parent's script: one that trains at its top level would
    start again in every worker (and the pool waited for ever). The workers never see it."""
    script = tmp_path / "no_guard.py"
    script.write_text(NO_GUARD_SCRIPT.replace("FOLDER", repr(str(tmp_path / "models"))))
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    assert "trained 2" in out.stdout
    assert len(list((tmp_path / "models").glob("rf_P-*"))) == 2
