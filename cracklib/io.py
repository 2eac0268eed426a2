"""File formats: results JSON and images.

With the suite runner, this is the only module of cracklib that touches files.
Every write is atomic (a temporary file in the same folder, then a rename),
so a job killed half-way leaves either the old file or the new one, never a
truncated one.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cracklib import paths

__all__ = [
    "atomic_write_text",
    "read_image",
    "read_mask",
    "read_results",
    "real_crack_ids",
    "load_real_crack",
    "write_results",
]


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` atomically, creating parent folders.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> atomic_write_text(d / "a" / "x.txt", "hello").read_text()
    'hello'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _to_jsonable(obj):
    if isinstance(obj, Mapping):
        return {str(k): _to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _to_jsonable(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    if hasattr(obj, "to_dict"):  # pandas objects
        return _to_jsonable(
            obj.to_dict(orient="records") if hasattr(obj, "columns") else obj.to_dict()
        )
    raise TypeError(f"cannot store a {type(obj).__name__} in a results file")


def write_results(run_dir: str | os.PathLike, notebook: str, results: Mapping) -> Path:
    """Write one notebook's results to ``<run_dir>/results/<notebook>.json``.

    Parameters
    ----------
    run_dir : path-like
        The run folder (``reports/<run>``).
    notebook : str
        Notebook name without extension, e.g. ``'10_image_processing'``.
    results : mapping
        Plain numbers, strings, lists and small tables (numpy arrays and
        scalars and pandas DataFrames are converted; NaN and inf become null).

    Returns
    -------
    Path
        The file written.

    Examples
    --------
    >>> import tempfile
    >>> p = write_results(tempfile.mkdtemp(), "10_demo", {"f1": np.float64(0.5)})
    >>> read_results(p.parent.parent, "10_demo")
    {'f1': 0.5}
    """
    if not isinstance(results, Mapping):
        raise TypeError(f"'results' must be a mapping, got {type(results).__name__}.")
    if not notebook or "/" in notebook or notebook.endswith(".ipynb"):
        raise ValueError(f"'notebook' must be a bare notebook name, got {notebook!r}.")
    text = json.dumps(_to_jsonable(results), indent=2, sort_keys=True, allow_nan=False)
    return atomic_write_text(Path(run_dir) / "results" / f"{notebook}.json", text + "\n")


def read_results(run_dir: str | os.PathLike, notebook: str) -> dict:
    """Read what :func:`write_results` wrote."""
    path = Path(run_dir) / "results" / f"{notebook}.json"
    if not path.is_file():
        raise FileNotFoundError(f"no results file for notebook {notebook!r}: {path}")
    return json.loads(path.read_text(encoding="utf-8"))


def read_image(path: str | os.PathLike) -> np.ndarray:
    """Read an image file as an RGB (M, N, 3) or grey (M, N) uint8 array.

    Raises
    ------
    FileNotFoundError
        When the file does not exist; ``ValueError`` when it is not an image.
    """
    import cv2

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"image file not found: {path}")
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise ValueError(f"could not decode {path} as an image")
    if img.ndim == 3:
        img = cv2.cvtColor(img[..., :3], cv2.COLOR_BGR2RGB)
    return img


def read_mask(path: str | os.PathLike) -> np.ndarray:
    """Read a binary mask image (non-zero = crack) as an (M, N) bool array."""
    img = read_image(path)
    if img.ndim == 3:
        img = img.max(axis=2)
    return img > 0


def real_crack_ids() -> list[str]:
    """Identifiers of the real crack photographs in ``data/samples/real_cracks``.

    Examples
    --------
    >>> real_crack_ids()[:2]
    ['001', '002']
    """
    return sorted(p.stem for p in (paths.REAL_CRACKS / "image").glob("*.jpg"))


def load_real_crack(image_id: str) -> tuple[np.ndarray, np.ndarray]:
    """Load one real crack photograph and its ground-truth mask.

    Returns
    -------
    image : (M, N, 3) ndarray of uint8
        RGB photograph.
    mask : (M, N) ndarray of bool
        Ground-truth crack pixels.
    """
    ids = real_crack_ids()
    if image_id not in ids:
        raise ValueError(
            f"Invalid value for the 'image_id' parameter. Allowed values are "
            f"{', '.join(map(repr, ids))}, but got {image_id!r} instead."
        )
    root = paths.REAL_CRACKS
    return read_image(root / "image" / f"{image_id}.jpg"), read_mask(
        root / "mask" / f"{image_id}.png"
    )
