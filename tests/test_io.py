"""cracklib.pipeline.io: atomic writes, results round trip, images."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cracklib.pipeline import io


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


def test_import_leaves_the_umask_alone():
    # os.umask can only be read by setting it: a process-wide side effect (and a
    # race with other threads), so importing cracklib.pipeline.io must not call it.
    code = (
        "import os\n"
        "def refuse(mask): raise AssertionError('os.umask called at import')\n"
        "os.umask = refuse\n"
        "import cracklib.pipeline.io\n"
    )
    root = str(Path(io.__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")])}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, cwd=root)


@pytest.mark.parametrize("from_proc", [True, False])
def test_atomic_writes_get_the_usual_permissions(tmp_path, monkeypatch, from_proc):
    old = os.umask(0o027)
    try:
        io._umask.cache_clear()
        if not from_proc:  # no /proc: set-and-restore, once, at the first write
            monkeypatch.setattr(io, "_proc_umask", lambda: None)
        elif io._proc_umask() is None:
            pytest.skip("no Umask line in /proc/self/status on this system")
        path = io.atomic_write_text(tmp_path / "x.txt", "hello")
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~0o027
        assert os.umask(0o027) == 0o027  # left as it was
    finally:
        os.umask(old)
        io._umask.cache_clear()


def test_a_model_pickled_before_the_package_move_still_loads(tmp_path):
    """``.pkl`` models written by 0.13 name ``cracklib.models``; they load as the new classes."""
    import pickle

    from cracklib.tactile.models import TrainedRF

    payload = {
        "format": "cracklib-model/1",
        "params": {"a": 1},
        "model": TrainedRF.__new__(TrainedRF),
    }
    old = pickle.dumps(payload, protocol=0).replace(b"cracklib.tactile.models", b"cracklib.models")
    assert b"cracklib.models\nTrainedRF" in old  # protocol 0 names classes as text lines
    path = tmp_path / "rf.pkl"
    path.write_bytes(old)
    with pytest.raises(ModuleNotFoundError):
        pickle.loads(old)
    model, params = io.load_model(path)
    assert type(model) is TrainedRF and params == {"a": 1}
