"""cracklib.io: atomic writes, results round trip, images."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cracklib import io


def test_results_round_trip_converts_numpy(tmp_path):
    data = {"a": np.float32(0.5), "b": np.arange(3), "c": float("nan"), "d": [np.int64(2)]}
    path = io.write_results(tmp_path, "10_x", data)
    assert path == tmp_path / "results" / "10_x.json"
    assert io.read_results(tmp_path, "10_x") == {"a": 0.5, "b": [0, 1, 2], "c": None, "d": [2]}


def test_failed_write_leaves_old_file(tmp_path):
    io.write_results(tmp_path, "10_x", {"v": 1})
    with pytest.raises(TypeError, match="cannot store a object"):
        io.write_results(tmp_path, "10_x", {"v": object()})
    assert io.read_results(tmp_path, "10_x") == {"v": 1}
    assert [p.name for p in (tmp_path / "results").iterdir()] == ["10_x.json"]


@pytest.mark.parametrize("name", ["", "a/b", "10_x.ipynb"])
def test_bad_notebook_name(tmp_path, name):
    with pytest.raises(ValueError, match="bare notebook name"):
        io.write_results(tmp_path, name, {})


def test_missing_results(tmp_path):
    with pytest.raises(FileNotFoundError, match="10_nothing"):
        io.read_results(tmp_path, "10_nothing")


def test_atomic_write_interrupted(tmp_path, monkeypatch):
    target = tmp_path / "f.json"
    target.write_text(json.dumps({"old": True}))

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(io.os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        io.atomic_write_text(target, "new")
    assert json.loads(target.read_text()) == {"old": True}
    assert [p.name for p in tmp_path.iterdir()] == ["f.json"]


def test_real_cracks(real_cracks):
    assert len(real_cracks) == 12
    for image, mask in real_cracks.values():
        assert image.shape == (320, 480, 3) and image.dtype == np.uint8
        assert mask.shape == (320, 480) and mask.dtype == bool and mask.any()


def test_bad_image_paths(tmp_path):
    with pytest.raises(FileNotFoundError, match="image file not found"):
        io.read_image(tmp_path / "none.png")
    (tmp_path / "bad.png").write_text("not an image")
    with pytest.raises(ValueError, match="could not decode"):
        io.read_image(tmp_path / "bad.png")
    with pytest.raises(ValueError, match="'image_id' parameter"):
        io.load_real_crack("999")
