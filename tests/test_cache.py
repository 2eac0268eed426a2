"""pipeline.cache and pipeline.datasets: keys, read / write pairs, damaged and killed entries."""

from __future__ import annotations

import hashlib
import json
import pickle

import numpy as np
import pandas as pd
import pytest

from cracklib.pipeline import cache, datasets, io, paths
from cracklib.types import Recording
from emulator import acquire

IDS = [f"panda-{i:04d}" for i in range(300)]


def _rec(name="a"):
    return Recording(np.arange(4) / 400, {"P": np.ones(4)}, {"acquisition_id": name})


# ---------------------------------------------------------------------------
# Keys: the entries written before the cache module keep their names
# ---------------------------------------------------------------------------
def _old_key(params):
    """cracklib.pipeline.io.dataset_key as of version 0.13.0 (the keys of existing caches)."""
    text = json.dumps(io._to_jsonable(params), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _old_dataset_params(setup, n_per_class, seed, px_per_m, noise_scale, physics):
    """The parameters emulator.acquire.load_or_make_dataset hashed (0.13.0)."""
    params = {
        "setup": setup, "n_per_class": n_per_class, "seed": seed, "px_per_m": px_per_m,
        "finger_yaml": (paths.ROOT / "emulator" / "finger.yaml").read_text(),
        "tiles_yaml": (paths.SAMPLES / "tiles.yaml").read_text(),
        "version": 3,
    }  # fmt: skip
    if noise_scale != 1.0:
        params["noise_scale"] = float(noise_scale)
    physics = acquire._physics(physics)
    if physics:
        params["physics"] = dict(sorted(physics.items()))
    return params


def _old_explore_params(key_params):
    """The parameters emulator.rig.load_or_explore hashed (0.13.0; the format tag of 0.19.0)."""
    return {
        **dict(key_params),
        "finger_yaml": (paths.ROOT / "emulator" / "finger.yaml").read_text(),
        "tiles_yaml": (paths.SAMPLES / "tiles.yaml").read_text(),
        "format": "online/9",
    }


# Entry names written by 0.13.0 (features.cached_table, models.cached_fit,
# detect.load_or_train_detector) for the notebooks' parameters; computed with that
# version's code, which these names must never drift from. The two model entries are
# those of cracklib-models/3 (0.18.0: the key hashes the training labels too; 0.20.0: the
# network's fused blocks and one thread per training).
@pytest.mark.parametrize(
    ("params", "name"),
    [
        (cache.cache_params(IDS, table="rf_panda", wavelet="db11"), "097bb8dbf51cbd0f"),
        (
            cache.cache_params(IDS, table="sweep_discrete", sensors="D1,2,3", max_k=None, cv=5,
                               seed=0),
            "9bdf3ed74bf06a54",
        ),
        (
            cache.model_params("rf_D12P", train_ids=IDS[:240], model="RF", sensors="D1,2+P",
                               seed=0, data="0123456789abcdef"),
            "0fdcacf53b183991",
        ),
        (
            cache.model_params("cnn_D12P", train_ids=IDS[:240], model="CNN", sensors="D1,2+P",
                               seed=1, data="0123456789abcdef", epochs=50, batch_size=16),
            "4d6960e243521572",
        ),
        (
            cache.detector_params(dataset_params={"generator": "emulator.scenes/1", "n": 400,
                                                  "seed": 0}, epochs=10, learning_rate=0.002),
            "0437fd7e11cc9a06",
        ),
        (
            cache.detector_params(dataset_params={"generator": "emulator.scenes/1", "n": 160,
                                                  "seed": 0}, epochs=8, learning_rate=3e-3),
            "23d7b4471ec2bc92",
        ),
    ],
)  # fmt: skip
def test_keys_of_existing_entries_are_unchanged(params, name):
    assert cache.key(params) == _old_key(params) == name


@pytest.mark.parametrize("setup", ["panda", "rig2020"])
@pytest.mark.parametrize("n_per_class", [150, 30, 8])
@pytest.mark.parametrize("noise_scale", [1.0, 0.5])
@pytest.mark.parametrize("physics", [None, "", "rig2020.weight_n=3; finger.tip_radius_m=5e-3"])
def test_dataset_keys_match_the_old_ones(setup, n_per_class, noise_scale, physics):
    new = datasets.dataset_params(setup, n_per_class=n_per_class, seed=0,
                                  noise_scale=noise_scale, physics=physics)  # fmt: skip
    old = _old_dataset_params(setup, n_per_class, 0, 4000.0, noise_scale, physics)
    assert new == old and cache.key(new) == _old_key(old)
    assert datasets.dataset_folder(setup, new) == paths.RAW / f"{setup}-{_old_key(old)}"


@pytest.mark.parametrize("detector", ["0437fd7e11cc9a06", "23d7b4471ec2bc92", None])
def test_exploration_keys_match_the_old_ones(detector):
    nb60 = {"seed": 0, "n_orientations": 10, "n_multi": 10, "n_occluded": 10, "n_painted": 10,
            "detector": detector, "online_model": "RF", "online_sensors": "D1,2+P",
            "n_per_class": 150, "epochs": 50, "emulator_noise": 1.0}  # fmt: skip
    new = datasets.explorations_params(nb60)
    assert new == _old_explore_params(nb60) and cache.key(new) == _old_key(new)


def test_model_key_tag_is_the_trained_nets_state_format():
    from cracklib.tactile import models

    assert cache.MODEL_FORMAT == models._MODEL_FORMAT == "cracklib-models/3"


def test_key_checks_its_input():
    assert cache.key({"b": 1, "a": [1, 2]}) == cache.key({"a": [1, 2], "b": 1})
    assert cache.key({"a": np.float64(0.5)}) == cache.key({"a": 0.5})
    with pytest.raises(TypeError, match="'params' must be a mapping"):
        cache.key([1, 2])


# ---------------------------------------------------------------------------
# Read / write pairs
# ---------------------------------------------------------------------------
def test_table_round_trip_and_miss(tmp_path):
    path = tmp_path / "t.parquet"
    assert cache.read_table(path) is None
    frame = pd.DataFrame({"a": [1.5, 2.5]}, index=["x", "y"])
    cache.write_table(path, frame)
    pd.testing.assert_frame_equal(cache.read_table(path), frame)


def test_model_round_trip_and_miss(tmp_path):
    path = tmp_path / "m.pkl"
    assert cache.read_model(path) is None
    cache.write_model(path, {"w": [1, 2]}, params={"seed": 0})
    assert cache.read_model(path) == ({"w": [1, 2]}, {"seed": 0})


def test_detector_entry_of_other_parameters_is_a_miss(tmp_path):
    path = tmp_path / "detector-x.pt"
    pytest.importorskip("torch")
    params = {"epochs": 1}
    cache.write_detector(path, {"w": [1.0]}, params=params, meta={"steps": 3})
    state, stored = cache.read_detector(path, cache.key(params))
    assert state == {"w": [1.0]} and stored == {"params": params, "meta": {"steps": 3}}
    assert cache.read_detector(path, cache.key({"epochs": 2})) is None
    assert cache.read_detector(tmp_path / "none.pt", cache.key(params)) is None


def test_dataset_round_trip_and_misses(tmp_path):
    folder = tmp_path / "ds"
    params = {"seed": 1}
    assert cache.read_dataset(folder, cache.key(params)) is None
    cache.write_dataset(folder, [_rec("a"), _rec("b")], params=params)
    assert [r.name for r in cache.read_dataset(folder, cache.key(params))] == ["a", "b"]
    assert cache.read_dataset(folder, cache.key({"seed": 2})) is None  # other parameters


def test_explorations_round_trip_and_half_written_entry(tmp_path):
    folder = tmp_path / "online-k"
    params = {"seed": 1}
    table = pd.DataFrame({"exploration": ["e000"], "nodes": [1]})
    cache.write_explorations(folder, [_rec("e000-d0-n0")], table, params=params)
    recs, back = cache.read_explorations(folder, cache.key(params))
    assert [r.name for r in recs] == ["e000-d0-n0"]
    pd.testing.assert_frame_equal(back, table)
    (folder / cache.EXPLORATIONS_TABLE).unlink()  # killed between the two writes
    assert cache.read_explorations(folder, cache.key(params)) is None


# ---------------------------------------------------------------------------
# Damaged entries: a clear error naming the entry
# ---------------------------------------------------------------------------
def test_damaged_table_is_named(tmp_path):
    params = cache.cache_params(["a"], table="rf")
    path = tmp_path / f"rf-{cache.key(params)}.parquet"
    path.write_bytes(b"not parquet")
    with pytest.raises(cache.CacheError, match=r"rf-.*\.parquet cannot be read.*delete it"):
        cache.cached_table(params, lambda: pd.DataFrame({"a": [1]}), folder=tmp_path)


@pytest.mark.parametrize("suffix", [".pkl", ".pt"])
def test_damaged_model_is_named(tmp_path, suffix):
    if suffix == ".pt":
        pytest.importorskip("torch")
    params = cache.model_params("rf_P", train_ids=["a"])
    (tmp_path / f"rf_P-{cache.key(params)}{suffix}").write_bytes(b"\x80\x05garbage")
    with pytest.raises(cache.CacheError, match=rf"rf_P-.*\{suffix} cannot be read"):
        cache.cached_fit(params, lambda: 1 / 0, folder=tmp_path)


def test_foreign_pickle_is_named(tmp_path):
    path = tmp_path / "m.pkl"
    path.write_bytes(pickle.dumps({"not": "a cracklib model"}))
    with pytest.raises(cache.CacheError, match="not a model written by cracklib"):
        cache.read_model(path)


def test_damaged_dataset_is_named(tmp_path):
    folder = tmp_path / "ds"
    params = {"seed": 1}
    cache.write_dataset(folder, [_rec()], params=params)
    (folder / "recordings.parquet").write_bytes(b"broken")
    with pytest.raises(cache.CacheError, match="ds cannot be read"):
        cache.read_dataset(folder, cache.key(params))
    (folder / "manifest.json").write_text("{not json")
    with pytest.raises(cache.CacheError, match="JSONDecodeError"):
        cache.read_dataset(folder, cache.key(params))
    (folder / "manifest.json").write_text("{}")
    with pytest.raises(cache.CacheError, match="the manifest has no 'key'"):
        cache.read_dataset(folder, cache.key(params))


# ---------------------------------------------------------------------------
# Killed writes leave no partial entry
# ---------------------------------------------------------------------------
def test_killed_model_write_leaves_nothing(tmp_path, monkeypatch):
    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pickle, "dump", killed)
    with pytest.raises(KeyboardInterrupt):
        cache.write_model(tmp_path / "m.pkl", {"w": 1}, params={})
    assert list(tmp_path.iterdir()) == []


def test_killed_dataset_write_leaves_the_previous_entry(tmp_path, monkeypatch):
    folder = tmp_path / "ds"
    cache.write_dataset(folder, [_rec("old")], params={"seed": 1})

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pd.DataFrame, "to_parquet", killed)
    with pytest.raises(KeyboardInterrupt):
        cache.write_dataset(folder, [_rec("new")], params={"seed": 2})
    assert [p.name for p in tmp_path.iterdir()] == ["ds"]  # no temporary folder left
    monkeypatch.undo()
    assert [r.name for r in cache.read_dataset(folder, cache.key({"seed": 1}))] == ["old"]


# ---------------------------------------------------------------------------
# The pipeline's wrappers
# ---------------------------------------------------------------------------
def test_load_or_make_dataset_in_a_folder(tmp_path, monkeypatch):
    made = []

    def make(setup, **kwargs):
        made.append(kwargs)
        return [_rec(f"{setup}-0")]

    monkeypatch.setattr(acquire, "make_dataset", make)
    a = datasets.load_or_make_dataset("rig2020", n_per_class=2, folder=tmp_path,
                                      physics="rig2020.weight_n=3")  # fmt: skip
    b = datasets.load_or_make_dataset("rig2020", n_per_class=2, folder=tmp_path,
                                      physics={"rig2020.weight_n": 3.0})  # fmt: skip
    assert len(made) == 1 and made[0]["physics"] == {"rig2020.weight_n": 3.0}
    assert [r.name for r in a] == [r.name for r in b] == ["rig2020-0"]
    (folder,) = tmp_path.iterdir()
    assert folder.name == "rig2020-" + cache.key(
        datasets.dataset_params("rig2020", n_per_class=2, physics="rig2020.weight_n=3")
    )
    with pytest.raises(TypeError, match="'seed' must be an int"):
        datasets.load_or_make_dataset("rig2020", seed=np.random.default_rng(0))


def test_load_or_explore_checks_its_inputs(tmp_path):
    with pytest.raises(TypeError, match="'explore_fn' must be callable"):
        datasets.load_or_explore({"seed": 1}, None, folder=tmp_path)
    with pytest.raises(TypeError, match="'key_params' must be a mapping"):
        datasets.load_or_explore([1], lambda: None, folder=tmp_path)


def test_detector_params_check_inputs():
    with pytest.raises(TypeError, match="'dataset_params' must be a mapping"):
        cache.detector_params(dataset_params=[1])
    with pytest.raises(ValueError, match="epochs"):
        cache.detector_params(dataset_params={}, epochs=0)


def test_no_cache_left_in_the_core():
    """The caches live in the pipeline; the core's modules lost theirs."""
    from cracklib.tactile import features, models
    from cracklib.vision import detector as detect

    for mod, gone in ((features, ("cached_table", "cache_params")),
                      (models, ("cached_fit", "model_params")),
                      (detect, ("load_or_train_detector",))):  # fmt: skip
        assert not any(hasattr(mod, g) for g in gone)
    # the emulator's imports: tests/test_layers.py


def test_a_relabelled_training_row_is_a_new_training(tmp_path):
    """The model key hashes the labels: relabelled truth never reads the old model."""
    import dataclasses

    from cracklib.pipeline import experiments
    from cracklib.pipeline.evaluate import split_indices

    rng = np.random.default_rng(0)
    table = pd.DataFrame(rng.normal(size=(40, 3)), columns=["P_fft_max", "P_fft_mean", "P_a"],
                         index=[f"acq{i:03d}" for i in range(40)])  # fmt: skip
    y = np.tile([0, 1], 20)
    levels = pd.DataFrame({"P": 500.0}, index=table.index)
    ids = tuple(table.index)
    setup = experiments.SetupData("panda", ids, y, table, table, None, "f" * 16, levels)
    tr, va, _ = split_indices(y, fractions=(0.6, 0.2, 0.2), seed=0)
    params = experiments._fit_params("RF", "P", 0, setup, tr, epochs=1, batch_size=16)
    relabelled = y.copy()
    relabelled[tr[0]] = 1 - relabelled[tr[0]]
    other = dataclasses.replace(setup, y=relabelled)
    changed = experiments._fit_params("RF", "P", 0, other, tr, epochs=1, batch_size=16)
    assert params["train_ids"] == changed["train_ids"]  # the same acquisitions, in order
    assert cache.key(params) != cache.key(changed)
    calls = []

    def fit():
        from cracklib import tactile

        calls.append(1)
        return tactile.fit_rf(table.to_numpy()[tr], y[tr], seed=0)

    cache.cached_fit(params, fit, folder=tmp_path)
    cache.cached_fit(params, fit, folder=tmp_path)
    assert len(calls) == 1  # the same labels: read back
    assert cache.has_model(params, folder=tmp_path) and not cache.has_model(
        changed, folder=tmp_path
    )
    cache.cached_fit(changed, fit, folder=tmp_path)
    assert len(calls) == 2  # one relabelled training row: trained again


def test_missing_data_sets_made_side_by_side_are_the_ones_made_alone(tmp_path):
    specs = [("rig2020", 0), ("panda", 3), ("rig2020", 0)]
    made = datasets.make_missing_datasets(specs, n_per_class=1, px_per_m=2000,
                                          folder=tmp_path / "two", n_workers=2)  # fmt: skip
    assert made == 2  # the repeated spec once
    assert datasets.make_missing_datasets(specs, n_per_class=1, px_per_m=2000,
                                          folder=tmp_path / "two") == 0  # fmt: skip
    for setup, seed in specs[:2]:
        got = datasets.load_or_make_dataset(setup, n_per_class=1, seed=seed, px_per_m=2000,
                                            folder=tmp_path / "two")  # fmt: skip
        alone = acquire.make_dataset(setup, n_per_class=1, seed=seed, px_per_m=2000)
        assert [r.name for r in got] == [r.name for r in alone]
        for a, b in zip(got, alone, strict=True):
            for ch in a.channels:
                np.testing.assert_array_equal(a.channels[ch], b.channels[ch])
