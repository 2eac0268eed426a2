"""cracklib.tactile.recordings and the data set / CSV formats of cracklib.pipeline.io."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cracklib.pipeline import io
from cracklib.types import CHANNELS, Recording


def make(n=50, name="a", **meta):
    t = np.arange(n) / 400.0
    rng = np.random.default_rng(len(name))
    chans = {c: rng.normal(500, 5, n) for c in CHANNELS}
    pose = np.column_stack([t * 0.005, np.zeros(n), np.zeros(n)])
    return Recording(t, chans, {"acquisition_id": name, "sample_rate_hz": 400.0, **meta}, pose)


def test_dataset_round_trip(tmp_path):
    recs = [make(name="a", label="crack", truth={"width_m": 0.002}), make(30, name="b")]
    folder = io.write_dataset(tmp_path / "ds", recs, params={"seed": 3})
    back = io.read_dataset(folder)
    assert [r.name for r in back] == ["a", "b"]
    for r, b in zip(recs, back, strict=True):
        assert np.array_equal(r.t_s, b.t_s) and np.array_equal(r.pose_m, b.pose_m)
        for c in CHANNELS:
            assert np.array_equal(r.channels[c], b.channels[c])
    assert back[0].meta["truth"] == {"width_m": 0.002} and back[0].label == "crack"
    manifest = io.read_manifest(folder)
    assert manifest["key"] == io.dataset_key({"seed": 3}) and manifest["n_acquisitions"] == 2


def test_dataset_write_is_atomic(tmp_path, monkeypatch):
    folder = io.write_dataset(tmp_path / "ds", [make(name="old")])

    def broken(self, *args, **kwargs):
        raise KeyboardInterrupt  # killed half-way through writing the table

    monkeypatch.setattr(pd.DataFrame, "to_parquet", broken)
    with pytest.raises(KeyboardInterrupt):
        io.write_dataset(folder, [make(name="new")])
    monkeypatch.undo()
    assert [r.name for r in io.read_dataset(folder)] == ["old"]
    assert [p.name for p in tmp_path.iterdir()] == ["ds"]  # no temporary folder left


def test_duplicate_ids_rejected(tmp_path):
    with pytest.raises(ValueError, match="unique acquisition ids.*'a'"):
        io.write_dataset(tmp_path / "ds", [make(name="a"), make(name="a")])


def test_csv_round_trip(tmp_path):
    rec = make(name="collab", setup="theirs")
    path = io.write_csv_recording(tmp_path / "scan.csv", rec)
    back = io.read_csv_recording(path)
    assert back.name == "collab" and back.meta["setup"] == "theirs"
    assert np.allclose(back.channels["P"], rec.channels["P"])
    # Without a sidecar: the file name is the id, metadata from the caller.
    path.with_suffix(".json").unlink()
    back = io.read_csv_recording(path, meta={"sample_rate_hz": 400})
    assert back.name == "scan" and back.sample_rate_hz == 400


def test_csv_time_in_ms(tmp_path):
    pd.DataFrame({"t": [0.0, 2.5, 5.0], "P": [1, 2, 3]}).to_csv(tmp_path / "x.csv", index=False)
    rec = io.read_csv_recording(tmp_path / "x.csv", time_unit="ms")
    assert rec.sample_rate_hz == pytest.approx(400.0)
    with pytest.raises(ValueError, match="'time_unit' parameter"):
        io.read_csv_recording(tmp_path / "x.csv", time_unit="h")
    with pytest.raises(FileNotFoundError, match="recording file not found"):
        io.read_csv_recording(tmp_path / "none.csv")


def test_check_names_the_recording():
    rec = make(name="bad")
    rec.channels["D2"][3] = np.nan
    with pytest.raises(ValueError, match="recording 'bad': channel 'D2' holds NaN"):
        rec.check()
    t = np.array([0.0, 0.1, 0.1])
    with pytest.raises(ValueError, match="'t2'.*not strictly increasing"):
        Recording(t, {"P": np.zeros(3)}, {"acquisition_id": "t2"}).check(channels=["P"])
    with pytest.raises(ValueError, match="missing channel.*D1"):
        Recording(t, {"P": np.zeros(3)}, {"acquisition_id": "t3"}).check()
    with pytest.raises(ValueError, match="channel 'P' has shape"):
        Recording(t, {"P": np.zeros(4)}, {"acquisition_id": "t4"})
