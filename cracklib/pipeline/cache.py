"""Caches the pipeline wraps around pure functions: one key, atomic writes, clear errors.

The core (:mod:`cracklib.tactile.features`, :mod:`cracklib.tactile.models`,
:mod:`cracklib.vision.detector`) takes and returns arrays and small types; the
pipeline keeps what is slow to recompute on disk. Every entry is named by
:func:`key`, a stable hash of the JSON of the parameters that made it (a
format tag among them, bumped when the artefact changes), so another
parameter is another entry and an entry never goes stale:

- table: ``<folder>/<table>-<key>.parquet`` (:func:`cached_table`);
- model: ``<folder>/<name>-<key>.pt`` or ``.pkl`` (:func:`cached_fit`);
- detector: ``<folder>/detector-<key>.pt`` (:func:`load_or_train_detector`);
- dataset: ``<folder>/<setup>-<key>/``, a Parquet table and a manifest
  (:func:`cracklib.pipeline.datasets.load_or_make_dataset`);
- explorations: ``<folder>/online-<key>/``, a data set and
  ``explorations.parquet`` (:func:`cracklib.pipeline.datasets.load_or_explore`);
- predictions: ``<folder>/predictions/<name>-<key>.npy``, a cached model's P(crack) on
  a setup's rows (:func:`cached_proba`).

Each kind has a read / write pair (``read_table`` / ``write_table``, ...):
a read returns None on a miss (no entry, or an entry made by other
parameters) and raises :class:`CacheError`, naming the entry, when one
cannot be read; a write is atomic (:mod:`cracklib.pipeline.io`), so a run killed
half-way leaves the previous entry or none, never a partial one. Writing
and reading files is the pipeline's business: this module and
:mod:`cracklib.pipeline.io` are where it happens.

Examples
--------
>>> import tempfile, pandas as pd
>>> d = tempfile.mkdtemp()
>>> params = cache_params(["a"], table="demo", n=1)
>>> cached_table(params, lambda: pd.DataFrame({"x": [1]}), folder=d).x.tolist()
[1]
>>> cached_table(params, lambda: 1 / 0, folder=d).x.tolist()  # read back, not recomputed
[1]
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np

from cracklib.pipeline import io, paths

__all__ = [
    "CacheError",
    "cache_params",
    "cached_fit",
    "cached_proba",
    "cached_setup",
    "cached_table",
    "detector_params",
    "has_dataset",
    "has_model",
    "key",
    "load_or_train_detector",
    "model_params",
    "read_dataset",
    "read_detector",
    "read_explorations",
    "read_model",
    "read_proba",
    "read_table",
    "recordings_digest",
    "write_dataset",
    "write_detector",
    "write_explorations",
    "write_model",
    "write_proba",
    "write_table",
]

#: Format tags in the keys (part of the hashed parameters: changing one changes every key).
TABLE_FORMAT = "cracklib-features/1"
MODEL_FORMAT = "cracklib-models/3"  # also the state format of cracklib.tactile.TrainedNet
#: A cached model's predictions (bump when the prediction of a stored model changes).
PROBA_FORMAT = "cracklib-proba/1"
#: Features and images of a setup (bump when prepare_setup's computation changes).
SETUP_FORMAT = "cracklib-setup/2"
#: Table of an explorations entry, beside the data set's own table.
EXPLORATIONS_TABLE = "explorations.parquet"
_NAME_OK = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_")


class CacheError(ValueError):
    """A cache entry exists but cannot be read (damaged, or not written by cracklib)."""


def key(params: Mapping) -> str:
    """The cache key of ``params``: 16 hex digits of the SHA-256 of their sorted JSON.

    The same function as :func:`cracklib.pipeline.io.dataset_key` (so every entry
    written before this module existed keeps its name).

    Examples
    --------
    >>> key({"seed": 0, "n": 3}) == key({"n": 3, "seed": 0})
    True
    >>> len(key({}))
    16
    """
    if not isinstance(params, Mapping):
        raise TypeError(f"'params' must be a mapping, got {type(params).__name__}.")
    return io.dataset_key(params)


def _unreadable(path, err: BaseException) -> CacheError:
    return CacheError(
        f"cache entry {path} cannot be read ({type(err).__name__}: {err}); it is damaged or "
        "was not written by cracklib: delete it to recompute."
    )


# ---------------------------------------------------------------------------
# Read / write pairs
# ---------------------------------------------------------------------------
def read_table(path: str | os.PathLike):
    """A cached Parquet table, or None when there is none.

    Raises
    ------
    CacheError
        The file exists but is not a readable Parquet table.
    """
    path = Path(path)
    if not path.is_file():
        return None
    try:
        return io.read_table(path)
    except Exception as err:  # pyarrow, OSError...: the entry, not the caller, is at fault
        raise _unreadable(path, err) from err


def write_table(path: str | os.PathLike, frame) -> Path:
    """Store a DataFrame (with its index) atomically (:func:`cracklib.pipeline.io.write_table`)."""
    return io.write_table(frame, path)


def read_model(path: str | os.PathLike):
    """A cached model file's ``(obj, params)``, or None when there is none.

    Raises
    ------
    CacheError
        The file exists but :func:`cracklib.pipeline.io.load_model` cannot read it.
    """
    path = Path(path)
    if not path.is_file():
        return None
    try:
        return io.load_model(path)
    except Exception as err:  # torch / pickle errors, a foreign file
        raise _unreadable(path, err) from err


def write_model(path: str | os.PathLike, obj, *, params: Mapping) -> Path:
    """Store a model with its parameters atomically (:func:`cracklib.pipeline.io.save_model`)."""
    return io.save_model(path, obj, params=params)


def read_detector(path: str | os.PathLike, entry_key: str):
    """A cached detector's ``(state_dict, stored)``, or None on a miss.

    ``stored`` is what :func:`write_detector` kept (``params`` and ``meta``);
    an entry whose stored parameters do not hash to ``entry_key`` is a miss.
    """
    got = read_model(path)
    if got is None:
        return None
    state, stored = got
    if key(stored.get("params", {})) != entry_key:
        return None
    return state, stored


def write_detector(path: str | os.PathLike, state, *, params: Mapping, meta: Mapping) -> Path:
    """Store a detector's state dict with its parameters and training metadata."""
    return write_model(path, state, params={"params": params, "meta": meta})


def _manifest_key(folder: Path):
    """The key in a data set's manifest; None when there is no data set."""
    import json

    try:
        manifest = io.read_manifest(folder)
    except FileNotFoundError:
        return None
    except (OSError, json.JSONDecodeError) as err:
        raise _unreadable(folder, err) from err
    if not isinstance(manifest, dict) or "key" not in manifest:
        raise _unreadable(folder, KeyError("the manifest has no 'key'"))
    return manifest["key"]


def read_dataset(folder: str | os.PathLike, entry_key: str):
    """A cached data set's recordings, or None on a miss (none, or other parameters).

    Raises
    ------
    CacheError
        The manifest matches but the data set cannot be read.
    """
    folder = Path(folder)
    if _manifest_key(folder) != entry_key:
        return None
    try:
        return io.read_dataset(folder)
    except Exception as err:
        raise _unreadable(folder, err) from err


def has_dataset(folder: str | os.PathLike, entry_key: str) -> bool:
    """Whether the data set of ``entry_key`` is stored in ``folder`` (its manifest matches)."""
    return _manifest_key(Path(folder)) == entry_key


def write_dataset(folder: str | os.PathLike, recordings, *, params: Mapping) -> Path:
    """Store recordings atomically, keyed by ``params`` (:func:`.io.write_dataset`)."""
    return io.write_dataset(folder, recordings, params=params)


def read_explorations(folder: str | os.PathLike, entry_key: str):
    """A cached exploration's ``(recordings, explorations table)``, or None on a miss.

    A data set without its table (a run killed between the two writes of
    :func:`write_explorations`) is a miss.
    """
    folder = Path(folder)
    table = folder / EXPLORATIONS_TABLE
    if _manifest_key(folder) != entry_key or not table.is_file():
        return None
    return read_dataset(folder, entry_key), read_table(table)


def write_explorations(folder: str | os.PathLike, recordings, explorations, *,
                       params: Mapping) -> Path:  # fmt: skip
    """Store the scans (a data set) and then, last, the table of explorations beside them."""
    folder = Path(folder)
    # The table is written last: a data set without it (a run killed between) is a miss.
    write_dataset(folder, recordings, params=params)
    write_table(folder / EXPLORATIONS_TABLE, explorations)
    return folder


# ---------------------------------------------------------------------------
# Feature tables
# ---------------------------------------------------------------------------
def cache_params(dataset, *, table: str, **params) -> dict:
    """The key parameters of a cached feature table: data set identity + settings.

    Parameters
    ----------
    dataset : str or iterable of (Recording, ProcessedRecording or str)
        The data set's manifest key (``cracklib.pipeline.io.read_manifest(folder)['key']``)
        or its recordings / acquisition ids (the ordered list). Recordings are keyed by
        their contents too (:func:`recordings_digest`: labels and samples): an emulated
        data set's ids repeat across seeds, noise levels and versions, so ids alone would
        read another data set's table.
    table : str
        Name of the table (e.g. ``'rf'``, ``'time'``); also the file prefix.
    **params
        Every setting that changes the table (wavelet, channels, ...).

    Returns
    -------
    dict
        For :func:`cached_table`.

    Examples
    --------
    >>> cache_params("3f2a", table="rf", wavelet="db11")["params"]
    {'wavelet': 'db11'}
    >>> cache_params(["a", "b"], table="rf")["acquisition_ids"]
    ['a', 'b']
    >>> import numpy as np
    >>> from cracklib.types import Recording
    >>> r = Recording(np.arange(4) / 400, {"P": np.ones(4)}, {"acquisition_id": "a"})
    >>> sorted(cache_params([r], table="rf"))
    ['acquisition_ids', 'format', 'params', 'recordings', 'table']
    """
    from cracklib.tactile.signals import ProcessedRecording
    from cracklib.types import Recording

    if not isinstance(table, str) or not table.replace("_", "").replace("-", "").isalnum():
        raise ValueError(f"'table' must be a short alphanumeric name (and _ or -), got {table!r}.")
    out = {"format": TABLE_FORMAT, "table": table}
    if isinstance(dataset, str):
        out["dataset_key"] = dataset
    else:
        dataset = list(dataset)
        out["acquisition_ids"] = [
            d.name if isinstance(d, Recording | ProcessedRecording) else str(d) for d in dataset
        ]
        if dataset and all(isinstance(d, Recording | ProcessedRecording) for d in dataset):
            out["recordings"] = recordings_digest(dataset)
    out["params"] = dict(params)
    return out


def cached_table(key_params: Mapping, compute_fn: Callable, *, folder=None):
    """Read a feature table from the cache, or compute it and store it atomically.

    Parameters
    ----------
    key_params : mapping
        What identifies the table (:func:`cache_params`); hashed with
        :func:`key` into the file name ``<folder>/<table>-<key>.parquet``.
    compute_fn : callable
        ``compute_fn() -> pandas.DataFrame``, called only on a cache miss.
    folder : path-like, optional
        Cache folder (default ``data/processed/``).

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    CacheError
        The entry exists but cannot be read.
    """
    import pandas as pd

    if not isinstance(key_params, Mapping):
        raise TypeError(f"'key_params' must be a mapping, got {type(key_params).__name__}.")
    if not callable(compute_fn):
        raise TypeError(f"'compute_fn' must be callable, got {type(compute_fn).__name__}.")
    folder = paths.PROCESSED if folder is None else Path(folder)
    prefix = str(key_params.get("table", "features"))
    path = folder / f"{prefix}-{key(key_params)}.parquet"
    table = read_table(path)
    if table is not None:
        return table
    table = compute_fn()
    if not isinstance(table, pd.DataFrame):
        raise TypeError(f"'compute_fn' must return a DataFrame, got {type(table).__name__}.")
    write_table(path, table)
    return table


# ---------------------------------------------------------------------------
# A setup's features and images (cracklib.pipeline.experiments.prepare_setup)
# ---------------------------------------------------------------------------
def recordings_digest(recordings) -> str:
    """Hash of what a setup's features are computed from: ids, labels, times, channels.

    (Of a preprocessed recording: its ids, labels, times and filtered and
    differentiated channels.)

    Two lists of recordings with the same digest give the same features and
    images; the emulator's physics, noise or seed changing any sample
    changes it (unlike the acquisition ids alone).

    Parameters
    ----------
    recordings : sequence of Recording

    Returns
    -------
    str
        32 hex digits.

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.types import Recording
    >>> r = Recording(np.arange(4) / 400, {"P": np.ones(4)}, {"acquisition_id": "a"})
    >>> s = Recording(np.arange(4) / 400, {"P": np.ones(4) * 2}, {"acquisition_id": "a"})
    >>> recordings_digest([r]) == recordings_digest([r])
    True
    >>> recordings_digest([r]) == recordings_digest([s])
    False
    """
    import hashlib

    import numpy as np

    digest = hashlib.sha256()
    for rec in recordings:
        digest.update(f"{rec.name}|{rec.label}|{len(rec.t_s)}".encode())
        digest.update(np.ascontiguousarray(rec.t_s, dtype=float).tobytes())
        processed = hasattr(rec, "derivative")  # a ProcessedRecording
        parts = [rec.filtered, rec.derivative] if processed else [rec.channels]
        for arrays in parts:
            for channel in sorted(arrays):
                digest.update(channel.encode())
                digest.update(np.ascontiguousarray(arrays[channel], dtype=float).tobytes())
    return digest.hexdigest()[:32]


def cached_setup(key_params: Mapping, compute_fn: Callable, *, folder=None) -> dict:
    """Read a setup's features and images from the cache, or compute and store them.

    Parameters
    ----------
    key_params : mapping
        What identifies them (JSON-able; ``name`` names the file); hashed by
        :func:`key` into ``<folder>/<name>-<key>.pkl``.
    compute_fn : callable
        ``compute_fn() -> dict`` of plain values, arrays and DataFrames,
        called only on a miss.
    folder : path-like, optional
        Cache folder (default ``data/processed/setups/``).

    Returns
    -------
    dict

    Raises
    ------
    CacheError
        The entry exists but cannot be read.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> cached_setup({"name": "demo"}, lambda: {"y": [0, 1]}, folder=d)
    {'y': [0, 1]}
    >>> cached_setup({"name": "demo"}, lambda: 1 / 0, folder=d)  # read back
    {'y': [0, 1]}
    """
    if not isinstance(key_params, Mapping):
        raise TypeError(f"'key_params' must be a mapping, got {type(key_params).__name__}.")
    if not callable(compute_fn):
        raise TypeError(f"'compute_fn' must be callable, got {type(compute_fn).__name__}.")
    folder = paths.PROCESSED / "setups" if folder is None else Path(folder)
    name = str(key_params.get("name", "setup"))
    if not name or set(name) - _NAME_OK:
        raise ValueError(f"'name' must be a short alphanumeric name (and _), got {name!r}.")
    path = folder / f"{name}-{key({'format': SETUP_FORMAT, **key_params})}.pkl"
    got = read_model(path)
    if got is not None:
        return got[0]
    fields = compute_fn()
    if not isinstance(fields, dict):
        raise TypeError(f"'compute_fn' must return a dict, got {type(fields).__name__}.")
    write_model(path, fields, params=key_params)
    return fields


# ---------------------------------------------------------------------------
# Trained models
# ---------------------------------------------------------------------------
def model_params(name: str, *, train_ids: Sequence[str], train_labels=None, **settings) -> dict:
    """The parameters that identify a trained model: name, training data, labels, settings.

    Parameters
    ----------
    name : str
        Short alphanumeric name, the file prefix (e.g. ``'rf_D23P'``).
    train_ids : sequence of str
        The training acquisitions' ids, in training order (the data
        fingerprint).
    train_labels : array_like of int, optional
        The labels the model is trained on, in the same order: hashed into
        the key, so relabelled truth, a changed split or another data
        realisation with the same ids never reads a model trained on other
        labels (``cracklib-models/2``).
    **settings
        Everything else that changes the model: model kind, seed, epochs,
        sensors, wavelet, feature and image parameters...

    Returns
    -------
    dict
        For :func:`cached_fit`.

    Examples
    --------
    >>> model_params("rf_P", train_ids=["a", "b"], seed=0)["settings"]
    {'seed': 0}
    """
    if not isinstance(name, str) or not name or set(name) - _NAME_OK:
        raise ValueError(f"'name' must be a short alphanumeric name (and _), got {name!r}.")
    if isinstance(train_ids, str):
        raise TypeError("'train_ids' must be a sequence of acquisition ids, got a str.")
    out = {
        "format": MODEL_FORMAT,
        "name": name,
        "train_ids": [str(i) for i in train_ids],
        "settings": dict(settings),
    }
    if train_labels is not None:
        labels = np.asarray(train_labels)
        if labels.shape != (len(out["train_ids"]),):
            raise ValueError(f"'train_labels' must hold one label per training id "
                             f"({len(out['train_ids'])}), got shape {labels.shape}.")  # fmt: skip
        out["train_labels"] = hashlib.sha256(labels.astype(np.int64).tobytes()).hexdigest()[:16]
    return out


def _model_stem(params: Mapping) -> str:
    return f"{params.get('name', 'model')}-{key(params)}"


def has_model(params: Mapping, *, folder=None) -> bool:
    """Whether :func:`cached_fit` would read ``params``' model instead of training it.

    Parameters
    ----------
    params : mapping
        What identifies the model (:func:`model_params`).
    folder : path-like, optional
        Cache folder (default ``data/processed/models/``).

    Returns
    -------
    bool
        True when the entry's file exists (its contents are checked when read).

    Examples
    --------
    >>> import tempfile
    >>> has_model(model_params("demo", train_ids=["a"], seed=0), folder=tempfile.mkdtemp())
    False
    """
    if not isinstance(params, Mapping):
        raise TypeError(f"'params' must be a mapping, got {type(params).__name__}.")
    folder = paths.PROCESSED / "models" if folder is None else Path(folder)
    stem = _model_stem(params)
    return any((folder / f"{stem}{suffix}").is_file() for suffix in (".pt", ".pkl"))


def cached_fit(params: Mapping, fit_fn: Callable, *, folder=None):
    """Load a trained model from the cache, or train it and store it.

    Parameters
    ----------
    params : mapping
        What identifies the model (:func:`model_params`); hashed by
        :func:`key` into ``<folder>/<name>-<key>.pt`` (a
        :class:`cracklib.tactile.TrainedNet`) or ``.pkl`` (a
        :class:`cracklib.tactile.TrainedRF`).
    fit_fn : callable
        ``fit_fn() -> TrainedNet or TrainedRF``, called only on a miss.
    folder : path-like, optional
        Cache folder (default ``data/processed/models/``).

    Returns
    -------
    TrainedNet or TrainedRF

    Raises
    ------
    CacheError
        The entry exists but cannot be read.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from cracklib.tactile.models import fit_rf
    >>> d = tempfile.mkdtemp()
    >>> X = np.r_[np.zeros((5, 2)), np.ones((5, 2))]; y = [0] * 5 + [1] * 5
    >>> params = model_params("demo", train_ids=list("abcdefghij"), seed=0)
    >>> cached_fit(params, lambda: fit_rf(X, y, seed=0), folder=d).params["model"]
    'rf'
    >>> cached_fit(params, lambda: 1 / 0, folder=d).params["model"]  # read back
    'rf'
    """
    from cracklib.tactile.models import TrainedNet, TrainedRF

    if not isinstance(params, Mapping):
        raise TypeError(f"'params' must be a mapping, got {type(params).__name__}.")
    if not callable(fit_fn):
        raise TypeError(f"'fit_fn' must be callable, got {type(fit_fn).__name__}.")
    folder = paths.PROCESSED / "models" if folder is None else Path(folder)
    stem = _model_stem(params)
    for suffix in (".pt", ".pkl"):
        got = read_model(folder / f"{stem}{suffix}")
        if got is not None:
            return TrainedNet.from_state(got[0]) if suffix == ".pt" else got[0]
    model = fit_fn()
    if isinstance(model, TrainedNet):
        write_model(folder / f"{stem}.pt", model.to_state(), params=params)
    elif isinstance(model, TrainedRF):
        write_model(folder / f"{stem}.pkl", model, params=params)
    else:
        raise TypeError(
            f"'fit_fn' must return a TrainedNet or a TrainedRF, got {type(model).__name__}."
        )
    return model


# ---------------------------------------------------------------------------
# Predictions of cached models
# ---------------------------------------------------------------------------
def read_proba(path: str | os.PathLike, n: int):
    """A cached prediction of ``n`` rows, or None when there is none.

    Raises
    ------
    CacheError
        The file exists but is not a float array of ``n`` values.
    """
    path = Path(path)
    if not path.is_file():
        return None
    try:
        proba = io.read_array(path)
    except Exception as err:  # a truncated or foreign file
        raise _unreadable(path, err) from err
    if proba.shape != (n,) or proba.dtype.kind != "f":
        raise _unreadable(path, ValueError(f"expected {n} floats, got {proba.dtype} "
                                           f"{proba.shape}"))  # fmt: skip
    return proba


def write_proba(path: str | os.PathLike, proba) -> Path:
    """Store a prediction atomically (:func:`cracklib.pipeline.io.write_array`)."""
    return io.write_array(np.asarray(proba, float), path)


def cached_proba(params: Mapping, n: int, predict_fn: Callable, *, folder=None) -> np.ndarray:
    """A cached model's prediction on ``n`` rows, from the cache or computed and stored.

    A stored model (:func:`cached_fit`) on a setup's features (its
    fingerprint) gives the same probabilities each time: a warm rerun reads
    them instead of running every network over every image again.

    Parameters
    ----------
    params : mapping
        What identifies the prediction: the model's entry key, the data's
        fingerprint, the rows, the inputs (``name`` names the file).
    n : int
        Rows predicted (a stored entry of another length is an error).
    predict_fn : callable
        ``predict_fn() -> (n,) array of float``, called only on a miss.
    folder : path-like, optional
        Cache folder (default ``data/processed/predictions/``).

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> params = {"name": "demo", "model": "0123", "data": "abcd"}
    >>> cached_proba(params, 2, lambda: np.array([0.25, 0.75]), folder=d).tolist()
    [0.25, 0.75]
    >>> cached_proba(params, 2, lambda: 1 / 0, folder=d).tolist()  # read back
    [0.25, 0.75]
    """
    if not isinstance(params, Mapping):
        raise TypeError(f"'params' must be a mapping, got {type(params).__name__}.")
    if not callable(predict_fn):
        raise TypeError(f"'predict_fn' must be callable, got {type(predict_fn).__name__}.")
    folder = paths.PROCESSED / "predictions" if folder is None else Path(folder)
    name = "".join(ch for ch in str(params.get("name", "proba")) if ch in _NAME_OK) or "proba"
    # The model's and the setup's format tags too: a bump of either (another network, other
    # images behind the same feature table) is another prediction.
    tags = {"format": PROBA_FORMAT, "model_format": MODEL_FORMAT, "setup_format": SETUP_FORMAT}
    path = folder / f"{name}-{key({**tags, **params})}.npy"
    got = read_proba(path, n)
    if got is not None:
        return got
    proba = np.asarray(predict_fn(), float)
    if proba.shape != (n,):
        raise ValueError(f"'predict_fn' must return {n} probabilities, got shape {proba.shape}.")
    write_proba(path, proba)
    return proba


# ---------------------------------------------------------------------------
# The crack detector
# ---------------------------------------------------------------------------
def detector_params(*, dataset_params: Mapping, epochs: int = 20, seed: int = 0,
                    image_size: int = 320, architecture: str = "tiny", batch_size: int = 4,
                    learning_rate: float = 2e-3) -> dict:  # fmt: skip
    """The parameters that identify a trained detector (checked; the recipe's tag included).

    Examples
    --------
    >>> p = detector_params(dataset_params={"n": 3}, epochs=2)
    >>> p["recipe"], p["dataset"], p["epochs"]
    ('cracklib-detector/1', {'n': 3}, 2)
    """
    from cracklib.check import check_int as _check_int
    from cracklib.check import check_positive
    from cracklib.vision.detector import _RECIPE, DetectorConfig

    if not isinstance(dataset_params, Mapping):
        raise TypeError(
            f"'dataset_params' must be a mapping, got {type(dataset_params).__name__}."
        )
    config = DetectorConfig(architecture=architecture, image_size_px=image_size)
    return {
        "recipe": _RECIPE,
        "dataset": dict(dataset_params),
        "epochs": _check_int("epochs", epochs, low=1),
        "seed": _check_int("seed", seed, low=0),
        "batch_size": _check_int("batch_size", batch_size, low=1),
        "learning_rate": check_positive("learning_rate", learning_rate),
        "config": config.to_dict(),
    }


def load_or_train_detector(
    scenes,
    *,
    dataset_params: Mapping,
    epochs: int = 20,
    seed: int = 0,
    image_size: int = 320,
    architecture: str = "tiny",
    batch_size: int = 4,
    learning_rate: float = 2e-3,
    folder=None,
    n_threads: int | None = None,
    progress=None,
):
    """Load the detector trained with these parameters, or train and save it.

    The model is stored by :func:`write_detector` as
    ``<folder>/detector-<key>.pt``, where ``key`` hashes the data set's
    parameters, the training options and the architecture
    (:func:`detector_params`); a later call with the same parameters reloads
    it instead of training again (an entry whose stored parameters differ is
    trained again and replaced).

    Parameters
    ----------
    scenes : sequence of Scene or callable
        The training scenes, or a function of no argument that makes them
        (called only when training is needed).
    dataset_params : mapping
        What makes the scenes (e.g. ``{"generator": "emulator.scenes", "n": 300,
        "seed": 0}``): JSON-able values, part of the cache key.
    epochs, seed, image_size, architecture, batch_size, learning_rate, n_threads, progress
        As for :func:`cracklib.vision.train_detector` (``n_threads`` and
        ``progress`` are not part of the key).
    folder : path-like, optional
        Cache folder (default ``data/processed/models``).

    Returns
    -------
    cracklib.vision.CrackDetector
        ``meta`` also holds ``key``, ``path`` and ``loaded`` (True when read
        from the cache).

    Raises
    ------
    CacheError
        The entry exists but cannot be read.
    """
    from cracklib.vision.detector import CrackDetector, DetectorConfig, train_detector

    params = detector_params(
        dataset_params=dataset_params, epochs=epochs, seed=seed, image_size=image_size,
        architecture=architecture, batch_size=batch_size, learning_rate=learning_rate,
    )  # fmt: skip
    entry_key = key(params)
    folder = paths.PROCESSED / "models" if folder is None else Path(folder)
    path = folder / f"detector-{entry_key}.pt"
    got = read_detector(path, entry_key)
    if got is not None:
        state, stored = got
        config = DetectorConfig(architecture=architecture, image_size_px=image_size)
        meta = {**stored.get("meta", {}), "key": entry_key, "path": str(path), "loaded": True}
        return CrackDetector.from_state_dict(state, config, meta=meta)
    made = scenes() if callable(scenes) else scenes
    detector = train_detector(
        made,
        epochs=epochs,
        seed=seed,
        image_size=image_size,
        architecture=architecture,
        batch_size=batch_size,
        learning_rate=learning_rate,
        n_threads=n_threads,
        progress=progress,
    )
    write_detector(path, detector.state_dict(), params=params, meta=detector.meta)
    detector.meta.update(key=entry_key, path=str(path), loaded=False)
    return detector
