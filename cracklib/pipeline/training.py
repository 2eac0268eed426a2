"""The learned segmenter's training data and weights on disk.

Folders of image / mask pairs (:func:`load_folder`), the development data
sets the shipped weights were trained and held out on
(:func:`development_sets`), training from folders with its cache
(:func:`train_from_folders`, behind ``python -m cracklib train-segmenter``)
and the atomic weights write (:func:`save_weights`). The network, its
training loop and the held-out bookkeeping are
:mod:`cracklib.vision.segmenter`'s.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from cracklib.vision.segmenter import (
    TrainConfig,
    _fingerprint,
    photo_id,
    read_meta,
    split_by_photo,
    train,
)

__all__ = ["cache_key", "development_sets", "load_folder", "save_weights", "train_from_folders"]


def load_folder(folder, *, source: str | None = None) -> list[dict]:
    """Image / mask pairs of a folder with ``image/`` and ``mask/`` subfolders.

    Parameters
    ----------
    folder : path
        Holds ``image/NAME.(jpg|png)`` and ``mask/NAME.png`` (crack > 127).
    source : str, optional
        Label of the data set (default: the folder's name).

    Returns
    -------
    list of dict
        ``name``, ``source``, ``photo`` (:func:`photo_id`), ``grey`` (uint8),
        ``mask`` (bool), sorted by name.
    """
    import cv2

    folder = Path(folder)
    if not (folder / "image").is_dir() or not (folder / "mask").is_dir():
        raise FileNotFoundError(f"{folder} must hold 'image/' and 'mask/' subfolders.")
    source = source or folder.name
    rows = []
    for path in sorted((folder / "image").iterdir()):
        if path.suffix.lower() not in (".jpg", ".jpeg", ".png"):
            continue
        mpath = folder / "mask" / (path.stem + ".png")
        if not mpath.exists():
            raise FileNotFoundError(f"{path.name} has no mask: expected {mpath}.")
        grey = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        mask = cv2.imread(str(mpath), cv2.IMREAD_GRAYSCALE)
        if grey is None or mask is None:
            raise ValueError(f"cannot read {path if grey is None else mpath} as an image.")
        if mask.shape != grey.shape:
            raise ValueError(f"{mpath.name}: mask shape {mask.shape} != image {grey.shape}.")
        rows.append(
            {"name": path.stem, "source": source, "photo": photo_id(path.stem),
             "grey": grey, "mask": mask > 127}
        )  # fmt: skip
    if not rows:
        raise ValueError(f"{folder / 'image'} holds no .jpg / .png images.")
    return rows


def development_sets() -> list[tuple[Path, str]]:
    """The (folder, source) data sets the shipped weights were trained and held out on.

    CrackForest (``data/samples/real_cracks``, always there), DeepCrack and
    CRACK500 (under :data:`cracklib.pipeline.paths.REAL_CRACKS_TRAIN`, where present).
    """
    from cracklib.pipeline import paths

    sets = [(paths.REAL_CRACKS, "CrackForest")]
    for sub, source in (("DeepCrack", "DeepCrack"), ("Crack500", "Crack500")):
        if (paths.REAL_CRACKS_TRAIN / sub / "image").is_dir():
            sets.append((paths.REAL_CRACKS_TRAIN / sub, source))
    return sets


def save_weights(blob: dict, path) -> Path:
    """Write a weights blob atomically (a killed write leaves the old file)."""
    import torch

    from cracklib.pipeline.io import _atomic

    path = Path(path)
    with _atomic(path, "wb") as fh:  # the project's one atomic writer
        torch.save(blob, fh)
    return path


def cache_key(train_rows, config: TrainConfig) -> dict:
    """What a weights file was trained from: its training rows' hash and its settings.

    ``train_rows`` are the rows :func:`split_by_photo` keeps for training; ``threads``
    is left out: it changes the time and the weights' last bits (torch sums in another
    order: 60 steps on 1 and on 2 threads give different bits), not what they were trained
    from. A retraining is bit-identical on the same thread count (``torch_threads`` in the
    metadata; ``OMP_NUM_THREADS`` sets torch's default). :func:`train_from_folders` stores
    the key in the weights' metadata (``cache_key``) and retrains only when it changes.

    Examples
    --------
    >>> import numpy as np
    >>> row = {"source": "s", "name": "a", "grey": np.zeros((4, 4), np.uint8),
    ...        "mask": np.zeros((4, 4), bool)}
    >>> key = cache_key([row], TrainConfig(threads=2))
    >>> key == cache_key([row], TrainConfig()), "threads" in key["config"]
    (True, False)
    >>> key == cache_key([row], TrainConfig(seed=1))
    False
    """
    config_items = asdict(config).items()
    return {
        "data": _fingerprint(train_rows),
        "config": {k: list(v) if isinstance(v, tuple) else v for k, v in config_items
                   if k != "threads"},
    }  # fmt: skip


def train_from_folders(
    folders, out, *, config: TrainConfig = TrainConfig(),  # noqa: B008 (a frozen dataclass)
    test_fraction: float = 0.25, force: bool = False, progress: bool = True, fold: int = 0,
) -> tuple[Path, bool]:  # fmt: skip
    """Train on the training photographs of image / mask folders and save the weights.

    Parameters
    ----------
    folders : iterable of path or (path, source)
        :func:`load_folder` folders, one per data set.
    out : path
        Weights file to write (atomically).
    config : TrainConfig
    test_fraction : float
        Share of each source's photographs that :func:`split_by_photo` holds
        out and that are never trained on (0 trains on all of them: a
        collaborator's own model).
    force : bool
        Retrain even if ``out`` was trained on the same data with the same
        settings (otherwise it is kept: the cache).
    fold : int
        Which block of each source's ranked photographs :func:`split_by_photo` holds out
        (0: the shipped weights' split; folds 0-3 of ``test_fraction=0.25`` hold out every
        photograph once).

    Returns
    -------
    (path, trained)
    """
    rows = []
    for f in folders:
        folder, source = f if isinstance(f, tuple) else (f, None)
        rows += load_folder(folder, source=source)
    train_rows, test_rows = split_by_photo(rows, test_fraction=test_fraction, fold=fold)
    if not train_rows:
        raise ValueError(f"test_fraction={test_fraction} leaves no photograph to train on.")
    key = cache_key(train_rows, config)
    out = Path(out)
    if out.exists() and not force:
        try:
            meta = read_meta(out)
        except (ValueError, RuntimeError, KeyError):
            meta = {}
        if meta.get("cache_key") == key:
            return out, False
    blob = train(train_rows, config, progress=progress)
    meta = json.loads(blob["meta"])
    meta["cache_key"] = key
    meta["test_fraction"] = test_fraction
    meta["fold"] = fold
    meta["held_out_photos"] = sorted({f"{r['source']}/{r['photo']}" for r in test_rows})
    blob["meta"] = json.dumps(meta, sort_keys=True)
    return save_weights(blob, out), True
