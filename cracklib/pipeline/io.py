"""File formats: results, recordings, images, tables and model files.

Results JSON and timing records, recordings (Parquet data sets, CSV folders,
the 2020 rig's files), images and masks, Parquet tables, model files. Part of
the pipeline, the only layer of cracklib that touches files. Every write is
atomic (a temporary file in the same folder, then a rename), so a job killed
half-way leaves either the old file or the new one, never a truncated one.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import pickle
import tempfile
import warnings
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cracklib.pipeline import paths

__all__ = [
    "atomic_write_text",
    "load_model",
    "load_recordings",
    "read_palermo2020",
    "read_image",
    "read_mask",
    "read_results",
    "read_timings",
    "min_duration_s",
    "RecordingWarning",
    "read_run",
    "real_crack_ids",
    "save_model",
    "load_real_crack",
    "write_recordings",
    "write_results",
]


def _proc_umask() -> int | None:
    """The umask from Linux's ``/proc/self/status`` (kernel 4.7+), or None."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    return None


@functools.cache
def _umask() -> int:
    """The process's umask, read at the first write and cached.

    Read without changing it where the system tells (Linux); elsewhere set
    and restored once (``os.umask`` has no read-only form), not at import.
    """
    mask = _proc_umask()
    if mask is None:
        mask = os.umask(0)
        os.umask(mask)
    return mask


@contextlib.contextmanager
def _atomic(path: Path, mode: str):
    """Open a temporary file beside ``path``; rename it into place if the block succeeds."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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
    with _atomic(path, "w") as fh:
        fh.write(text)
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


def write_results(
    run_dir: str | os.PathLike, notebook: str, results: Mapping, *, timings: Mapping | None = None
) -> Path:
    """Write one notebook's results to ``<run_dir>/results/<notebook>.json``.

    Results are what the seed determines: the same seed and parameters give
    the same file, byte for byte. Wall-clock figures (seconds, ms per image)
    go to ``timings``, written to ``<run_dir>/timings/<notebook>.json``: the
    run's timing record, beside the runner's ``suite.json``.

    Parameters
    ----------
    run_dir : path-like
        The run folder (``reports/<run>``).
    notebook : str
        Notebook name without extension, e.g. ``'10_image_processing'``.
    results : mapping
        Plain numbers, strings, lists and small tables (numpy arrays and
        scalars and pandas DataFrames are converted; NaN and inf become null).
    timings : mapping, optional
        The notebook's wall-clock measurements, in the same forms.

    Returns
    -------
    Path
        The results file written.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> p = write_results(d, "10_demo", {"f1": np.float64(0.5)}, timings={"fit_s": 1.25})
    >>> read_results(d, "10_demo"), read_timings(d, "10_demo")
    ({'f1': 0.5}, {'fit_s': 1.25})
    """
    if not isinstance(results, Mapping):
        raise TypeError(f"'results' must be a mapping, got {type(results).__name__}.")
    if timings is not None and not isinstance(timings, Mapping):
        raise TypeError(f"'timings' must be a mapping or None, got {type(timings).__name__}.")
    if not notebook or "/" in notebook or notebook.endswith(".ipynb"):
        raise ValueError(f"'notebook' must be a bare notebook name, got {notebook!r}.")
    text = json.dumps(_to_jsonable(results), indent=2, sort_keys=True, allow_nan=False)
    if timings is not None:
        t_text = json.dumps(_to_jsonable(timings), indent=2, sort_keys=True, allow_nan=False)
        atomic_write_text(Path(run_dir) / "timings" / f"{notebook}.json", t_text + "\n")
    return atomic_write_text(Path(run_dir) / "results" / f"{notebook}.json", text + "\n")


def read_results(run_dir: str | os.PathLike, notebook: str) -> dict:
    """Read what :func:`write_results` wrote."""
    path = Path(run_dir) / "results" / f"{notebook}.json"
    if not path.is_file():
        raise FileNotFoundError(f"no results file for notebook {notebook!r}: {path}")
    return json.loads(path.read_text(encoding="utf-8"))


def read_timings(run_dir: str | os.PathLike, notebook: str) -> dict:
    """Read the wall-clock figures :func:`write_results` wrote (empty if none)."""
    path = Path(run_dir) / "timings" / f"{notebook}.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def read_run(run_dir: str | os.PathLike) -> dict:
    """Everything a run's notebooks wrote: their results files and the runner's record.

    Parameters
    ----------
    run_dir : path-like
        ``reports/<run>``, or ``reports/latest``.

    Returns
    -------
    dict
        ``results``: notebook name -> its results (``results/*.json``, not
        ``summary.json``); ``timings``: notebook name -> its wall-clock
        figures (``timings/*.json``); ``suite``: ``suite.json`` (empty when
        the notebooks ran one by one, outside the runner); ``run_dir``: the
        resolved folder.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> _ = write_results(d, "10_demo", {"f1": 0.5})
    >>> run = read_run(d)
    >>> run["results"], run["suite"]
    ({'10_demo': {'f1': 0.5}}, {})
    """
    folder = Path(run_dir)
    if not folder.is_dir():
        raise FileNotFoundError(f"run folder not found: {folder}")
    results = {}
    for path in sorted((folder / "results").glob("*.json")):
        if path.stem == "summary":
            continue
        try:
            results[path.stem] = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ValueError(f"results file {path} is not valid JSON: {exc}") from None
    timings = {p.stem: json.loads(p.read_text(encoding="utf-8"))
               for p in sorted((folder / "timings").glob("*.json"))}  # fmt: skip
    record = folder / "suite.json"
    suite = json.loads(record.read_text(encoding="utf-8")) if record.is_file() else {}
    return {"results": results, "timings": timings, "suite": suite, "run_dir": folder.resolve()}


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


# ---------------------------------------------------------------------------
# Recordings: data sets (Parquet + manifest) and CSV
# ---------------------------------------------------------------------------
_TABLE = "recordings.parquet"
_MANIFEST = "manifest.json"


def dataset_key(params: Mapping) -> str:
    """A stable hash of the parameters that made a data set (hex, 16 characters).

    Examples
    --------
    >>> dataset_key({"seed": 0, "n": 3}) == dataset_key({"n": 3, "seed": 0})
    True
    """
    import hashlib

    text = json.dumps(_to_jsonable(params), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def write_dataset(folder: str | os.PathLike, recordings, *, params: Mapping | None = None) -> Path:
    """Write recordings as one Parquet table plus a JSON manifest, atomically.

    The data set is assembled in a hidden temporary folder beside ``folder``
    and renamed into place, so a run killed half-way leaves the previous data
    set (or none), never a partial one.

    Parameters
    ----------
    folder : path-like
        Data set folder (created; replaced if it exists).
    recordings : iterable of Recording
        Their ``acquisition_id`` values must be unique.
    params : mapping, optional
        The parameters that made the data set; stored with their
        :func:`dataset_key` so a cache can tell whether it is still valid.

    Returns
    -------
    Path
        ``folder``.
    """
    import shutil
    import uuid

    import pandas as pd

    folder = Path(folder)
    recordings = list(recordings)
    ids = [r.name for r in recordings]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise ValueError(f"'recordings' must have unique acquisition ids; repeated: {dup[:5]}")
    frames = []
    for r in recordings:
        f = r.to_frame()
        f.insert(0, "acquisition_id", r.name)
        frames.append(f)
    table = (
        pd.concat(frames, ignore_index=True) if frames else pd.DataFrame({"acquisition_id": []})
    )
    manifest = {
        "format": "cracklib-recordings/1",
        "n_acquisitions": len(recordings),
        "params": _to_jsonable(dict(params or {})),
        "key": dataset_key(params or {}),
        "acquisitions": [_to_jsonable(dict(r.meta)) for r in recordings],
    }
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = folder.parent / f".{folder.name}.tmp-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        table.to_parquet(tmp / _TABLE, index=False)
        atomic_write_text(tmp / _MANIFEST, json.dumps(manifest, indent=1, allow_nan=False) + "\n")
        old = None
        if folder.exists():
            old = folder.parent / f".{folder.name}.old-{uuid.uuid4().hex[:8]}"
            os.replace(folder, old)
        os.replace(tmp, folder)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return folder


def read_manifest(folder: str | os.PathLike) -> dict:
    """The manifest of a data set written by :func:`write_dataset`."""
    path = Path(folder) / _MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"no data set at {folder} (missing {_MANIFEST})")
    return json.loads(path.read_text(encoding="utf-8"))


def read_dataset(folder: str | os.PathLike) -> list:
    """Read the recordings of a data set written by :func:`write_dataset`.

    Examples
    --------
    >>> import tempfile
    >>> from cracklib.types import Recording
    >>> rec = Recording(np.arange(3) / 400.0, {"P": np.ones(3)}, {"acquisition_id": "a"})
    >>> folder = write_dataset(Path(tempfile.mkdtemp()) / "ds", [rec], params={"seed": 1})
    >>> back = read_dataset(folder)
    >>> back[0].name, back[0].channels["P"].tolist()
    ('a', [1.0, 1.0, 1.0])
    """
    import pandas as pd

    from cracklib.types import Recording

    manifest = read_manifest(folder)
    table = pd.read_parquet(Path(folder) / _TABLE)
    groups = {k: g for k, g in table.groupby("acquisition_id", sort=False)}
    out = []
    for meta in manifest["acquisitions"]:
        g = groups.get(meta["acquisition_id"])
        if g is None:
            raise ValueError(f"data set {folder}: no samples for {meta['acquisition_id']!r}")
        g = g.drop(columns="acquisition_id").dropna(axis=1, how="all")
        out.append(Recording.from_frame(g.reset_index(drop=True), meta))
    return out


def write_csv_recording(path: str | os.PathLike, recording) -> Path:
    """Export one recording as CSV (columns t, channels, pose) plus a ``.json`` sidecar."""
    path = Path(path)
    atomic_write_text(path, recording.to_frame().to_csv(index=False))
    meta = json.dumps(_to_jsonable(dict(recording.meta)), indent=1, allow_nan=False)
    atomic_write_text(path.with_suffix(".json"), meta + "\n")
    return path


def read_csv_recording(
    path: str | os.PathLike, *, meta: Mapping | None = None, time_unit: str = "s"
):
    """Import a recording from CSV: a collaborator's own sensor data.

    Parameters
    ----------
    path : path-like
        CSV with a header: ``t`` and any of ``D1``, ``D2``, ``D3``, ``P``
        (and optional ``x``, ``y``, ``z`` in m). A ``.json`` sidecar of the
        same name, when present, supplies the metadata.
    meta : mapping, optional
        Metadata that overrides the sidecar (e.g. ``sample_rate_hz``,
        ``setup``, ``label``). ``acquisition_id`` defaults to the file name.
    time_unit : {'s', 'ms'}
        Unit of the ``t`` column.

    Returns
    -------
    Recording
    """
    import pandas as pd

    from cracklib.types import Recording

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"recording file not found: {path}")
    if time_unit not in ("s", "ms"):
        raise ValueError(
            f"Invalid value for the 'time_unit' parameter. Allowed values are 's', 'ms', "
            f"but got {time_unit!r} instead."
        )
    sidecar = path.with_suffix(".json")
    info = json.loads(sidecar.read_text(encoding="utf-8")) if sidecar.is_file() else {}
    info.update(meta or {})
    info.setdefault("acquisition_id", path.stem)
    frame = pd.read_csv(path)
    if "t" in frame.columns and time_unit == "ms":
        frame["t"] = frame["t"] / 1000.0
    return Recording.from_frame(frame, info)


# ---------------------------------------------------------------------------
# A folder of CSV recordings + metadata.yaml: collaborators' own data
# ---------------------------------------------------------------------------
RECORDINGS_FORMAT = "cracklib-csv-recordings/1"
METADATA_FILE = "metadata.yaml"
_REQUIRED_META = ("sample_rate_hz",)
_SUFFIXES = (".csv", ".csv.gz")


def write_recordings(
    folder: str | os.PathLike, recordings, *, compress: bool = True, explorations=None
) -> Path:
    """Export recordings to the folder format :func:`load_recordings` reads.

    One CSV per recording (columns ``t``, the channels, ``x``, ``y``, ``z``
    when the pose is known) and a ``metadata.yaml`` listing every file with
    its metadata. Each file is written atomically, the metadata file last.

    Parameters
    ----------
    folder : path-like
        Created if missing.
    recordings : iterable of Recording
        Unique acquisition ids; they name the files. All share one sample rate.
    compress : bool
        Write ``.csv.gz`` (about 4x smaller) instead of ``.csv``.
    explorations : mapping, optional
        Exploration id -> ``{"true_branches": n}``, for the branch count of
        notebook 70.

    Returns
    -------
    Path
        The metadata file.
    """
    import gzip

    import yaml

    folder = Path(folder)
    recordings = list(recordings)
    if not recordings:
        raise ValueError("'recordings' is empty: nothing to write.")
    rates = {float(r.sample_rate_hz) for r in recordings}
    if len(rates) != 1:
        raise ValueError(f"'recordings' must share one sample rate, got {sorted(rates)} Hz.")
    entries, seen = [], set()
    for r in recordings:
        name = f"{r.name}{'.csv.gz' if compress else '.csv'}"
        if r.name in seen or "/" in r.name:
            raise ValueError(f"acquisition id {r.name!r} is repeated or not a plain file name.")
        seen.add(r.name)
        text = _compact(r.to_frame()).to_csv(index=False)
        data = gzip.compress(text.encode(), mtime=0) if compress else text.encode()
        with _atomic(folder / name, "wb") as fh:
            fh.write(data)
        meta = _to_jsonable({k: v for k, v in r.meta.items() if k != "sample_rate_hz"})
        entries.append({"file": name, **meta})
    doc = {"format": RECORDINGS_FORMAT, "sample_rate_hz": rates.pop(), "time_unit": "s"}
    if explorations:
        doc["explorations"] = _to_jsonable(dict(explorations))
    doc["recordings"] = entries
    return atomic_write_text(folder / METADATA_FILE, yaml.safe_dump(doc, sort_keys=False))


def _compact(frame):
    """Round to the sensor's resolution for export: t to 1 us, pose to 0.1 um, integer counts."""
    frame = frame.copy()
    frame["t"] = frame["t"].round(6)
    for c in frame.columns:
        if c in ("x", "y", "z"):
            frame[c] = frame[c].round(7)
        elif c != "t" and np.all(np.mod(frame[c].to_numpy(), 1) == 0):
            frame[c] = frame[c].astype(np.int64)
    return frame


def _load_metadata(folder: Path) -> dict:
    import yaml

    path = folder / METADATA_FILE
    if not path.is_file():
        raise FileNotFoundError(
            f"{path}: no metadata file. A recordings folder holds one CSV per recording and "
            f"a {METADATA_FILE} listing them (see the README, section 'Data format')."
        )
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({exc})") from None
    if not isinstance(doc, Mapping):
        raise ValueError(f"{path}: must be a mapping with 'sample_rate_hz' and 'recordings'.")
    for key in _REQUIRED_META:
        if key not in doc:
            raise ValueError(f"{path}: missing the required key {key!r}.")
    rate = doc["sample_rate_hz"]
    if isinstance(rate, bool) or not isinstance(rate, int | float) or not rate > 0:
        raise ValueError(f"{path}: 'sample_rate_hz' must be a positive number, got {rate!r}.")
    if doc.get("time_unit", "s") not in ("s", "ms"):
        raise ValueError(f"{path}: 'time_unit' must be 's' or 'ms', got {doc.get('time_unit')!r}.")
    entries = doc.get("recordings")
    if not isinstance(entries, list) or not entries:
        raise ValueError(
            f"{path}: 'recordings' must be a non-empty list of {{file: ...}} entries."
        )
    return doc


def _check_frame(
    frame,
    where: str,
    channels,
    rate_hz: float,
    rate_tolerance: float,
    scale: float,
    notes: list,
    *,
    min_s: float,
):
    """Validate one CSV's columns and rows; the errors name the file and the line.

    What is suspicious but not wrong (a gap, a clipped channel) is appended
    to ``notes`` as ``(kind, text)``. ``min_s`` is :func:`min_duration_s`
    (computed once per folder by the caller).
    """
    import pandas as pd

    columns = [str(c).strip() for c in frame.columns]
    frame.columns = columns
    missing = [c for c in ("t", *channels) if c not in columns]
    if missing:
        raise ValueError(
            f"{where}: missing column(s) {', '.join(missing)}; the header has "
            f"{', '.join(columns)} (needed: t, {', '.join(channels)})."
        )
    pose = [c for c in ("x", "y", "z") if c in columns]
    if pose and len(pose) != 3:
        raise ValueError(f"{where}: the pose needs all of x, y, z; the header has only "
                         f"{', '.join(pose)}.")  # fmt: skip
    if len(frame) < 2:
        raise ValueError(f"{where}: {len(frame)} data row(s); a recording needs at least 2.")
    for c in ("t", *channels, *pose):
        raw = frame[c]
        values = pd.to_numeric(raw, errors="coerce")
        bad = values.isna().to_numpy()
        if bad.any():
            i = int(np.argmax(bad))
            text = "" if pd.isna(raw.iloc[i]) else str(raw.iloc[i]).strip()
            empty = text.lower() in ("", "nan")
            what = "is empty or NaN" if empty else f"holds {text!r}, not a number"
            raise ValueError(f"{where}, line {i + 2} (data row {i + 1}): column {c!r} {what}.")
        if not np.isfinite(values.to_numpy()).all():
            i = int(np.argmax(~np.isfinite(values.to_numpy())))
            raise ValueError(
                f"{where}, line {i + 2} (data row {i + 1}): column {c!r} is infinite."
            )
        frame[c] = values.astype(float)
    t = frame["t"].to_numpy()
    step = np.diff(t)
    if (step <= 0).any():
        i = int(np.argmax(step <= 0)) + 1
        raise ValueError(
            f"{where}, line {i + 2} (data row {i + 1}): time {float(t[i])!r} does not come after "
            f"{float(t[i - 1])!r} on the line before; the t column must increase strictly."
        )
    step_s = step * scale
    gap = step_s > GAP_STEPS / rate_hz + _resolution_s(t * scale)
    if gap.all():
        gap[:] = False  # every step is long: a wrong rate, reported below
    measured = float(np.count_nonzero(~gap) / np.sum(step_s[~gap]))
    if abs(measured - rate_hz) > rate_tolerance * rate_hz:
        raise ValueError(
            f"{where}: the t column runs at {measured:.1f} Hz (mean step between gaps), but "
            f"{METADATA_FILE} states sample_rate_hz {rate_hz:g} (tolerance "
            f"{100 * rate_tolerance:g} %). Is the time unit right (time_unit: s or ms)?"
        )
    if gap.any():
        i = int(np.argmax(np.where(gap, step_s, 0.0)))
        total = float(np.sum(step_s[gap]))
        notes.append(("gap", f"{where}: {int(gap.sum())} gap(s), {total:.3g} s in all; the "
                             f"longest, {step_s[i]:.3g} s, ends at line {i + 3}"))  # fmt: skip
    if (t[-1] - t[0]) * scale < min_s:
        raise ValueError(
            f"{where}: {len(frame)} data rows span {(t[-1] - t[0]) * scale:.3g} s; the feature "
            f"pipeline (signals.preprocess with its defaults) needs at least {min_s:.4g} s."
        )
    for c in channels:
        note = _clipped(frame[c].to_numpy(), c)
        if note:
            notes.append(("clip", f"{where}: {note}"))
    return frame


#: A step of the t column longer than this many sample periods is a gap (a dropout).
GAP_STEPS = 3.0


class RecordingWarning(UserWarning):
    """Something in a recording that is suspicious but not wrong (a gap, a clipped channel)."""


def _resolution_s(t_s: np.ndarray) -> float:
    """The time stamps' resolution: 1 s, 1 ms or 1 us if they are all multiples of it, else 0."""
    for res in (1.0, 1e-3, 1e-6):
        q = t_s / res
        if np.all(np.abs(q - np.round(q)) <= 1e-6 * np.maximum(1.0, np.abs(q)) + 1e-9):
            return res
    return 0.0


def min_duration_s() -> float:
    """The shortest recording :func:`cracklib.tactile.preprocess` filters with its defaults, s.

    Its output grid (800 Hz) must be longer than the zero-phase filter's
    ``padlen`` (15 samples for the 30 Hz, 4th-order Butterworth).

    >>> f"{min_duration_s() * 1e3:.2f} ms"
    '18.75 ms'
    """
    import inspect

    from cracklib.tactile import signals

    d = inspect.signature(signals.preprocess).parameters
    rate = d["target_rate_hz"].default
    sos = signals.butter_sos(cutoff_hz=d["cutoff_hz"].default, sample_rate_hz=rate,
                             order=d["order"].default)  # fmt: skip
    return signals._padlen(sos) / rate


#: A channel at its extreme value for this many samples in a row, and for at
#: least :data:`CLIP_FRACTION` of the file, looks clipped (a saturated ADC).
CLIP_RUN = 10
CLIP_FRACTION = 0.02


def _clipped(x: np.ndarray, channel: str) -> str | None:
    """Why ``x`` looks clipped (long runs at its extreme value), or None."""
    lo, hi = float(np.min(x)), float(np.max(x))
    if lo == hi:
        return None
    for value, side in ((hi, "maximum"), (lo, "minimum")):
        at = x == value
        if at.sum() < max(CLIP_RUN, CLIP_FRACTION * len(x)):
            continue
        edges = np.diff(np.concatenate([[0], at.astype(np.int8), [0]]))
        run = int(np.max(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)))
        if run >= CLIP_RUN:
            n = int(at.sum())
            return f"{channel} at its {side} {value:g} for {n} samples ({run} in a row)"
    return None


_NOTES = {
    "gap": ("gaps in the t column (steps over {gap:g} sample periods); preprocessing "
            "interpolates linearly across a gap, so a dropout reads as a smooth signal there"),
    "truncated": ("no line end after their last line: a file cut off while written? Its "
                  "last row may be incomplete (a digit short) and is read as it stands"),
    "clip": ("a channel at its extreme value for {run}+ samples in a row: clipped (a "
             "saturated ADC)? A clipped stretch carries no signal"),
}  # fmt: skip


def _warn_notes(notes: list, n_files: int) -> None:
    for kind, template in _NOTES.items():
        texts = [t for k, t in notes if k == kind]
        if texts:
            more = f"; and {len(texts) - 3} more" if len(texts) > 3 else ""
            warnings.warn(
                f"{len(texts)} of {n_files} recordings have "
                f"{template.format(gap=GAP_STEPS, run=CLIP_RUN)}: " + "; ".join(texts[:3]) + more,
                RecordingWarning,
                stacklevel=3,
            )


def _read_csv(path: Path, notes: list):
    """One recording file as a frame of strings; a file that cannot be read is named."""
    import gzip
    from io import StringIO

    import pandas as pd

    try:
        raw = path.read_bytes()
        if path.name.endswith(".gz"):
            raw = gzip.decompress(raw)
    except (EOFError, OSError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None
    try:
        text = raw.decode("utf-8-sig")  # a byte-order mark is not part of the first column
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a readable CSV: not UTF-8 text ({exc}); save it as "
                         f"UTF-8 (or ASCII) comma-separated values.") from None  # fmt: skip
    if not text.strip():
        raise ValueError(f"{path}: the file is empty; a recording needs a header line and rows.")
    if not text.endswith(("\n", "\r")):
        notes.append(("truncated", f"{path}"))
    try:
        return pd.read_csv(StringIO(text), dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None


def load_recordings(
    folder: str | os.PathLike,
    *,
    channels=("D1", "D2", "D3", "P"),
    rate_tolerance: float = 0.02,
    progress: bool = False,
) -> list:
    """Load a folder of CSV recordings (a collaborator's own scans), validated.

    The folder holds one CSV (or ``.csv.gz``) per scan and ``metadata.yaml``::

        format: cracklib-csv-recordings/1   # optional
        sample_rate_hz: 400                 # required: the rate the sensor ran at
        time_unit: s                        # s (default) or ms: unit of the t column
        units: adc_counts                   # optional defaults for every recording:
        setup: my-rig                       #   any metadata key (see Recording)
        speed_m_s: 0.005
        explorations:                       # optional: true branch count per exploration
          e000: {true_branches: 2}
        recordings:
          - file: scan-000.csv              # required; path relative to the folder
            label: crack                    # crack / no_crack, when known
            setup: panda                    # overrides the default above
            exploration: e000               # optional: groups scans of one crack
            truth: {width_m: 0.0021}        # optional ground truth (SI units)

    Each CSV has a header with ``t`` and the ``channels`` (``D1``, ``D2``,
    ``D3``, ``P`` by default), optionally ``x``, ``y``, ``z`` (fingertip, m);
    other columns are ignored.

    Parameters
    ----------
    folder : path-like
        The recordings folder.
    channels : sequence of str
        Channel columns every file must have.
    rate_tolerance : float
        Allowed relative difference between the rate of the ``t`` column
        and ``sample_rate_hz``. The rate is the mean step between gaps, so
        integer-millisecond stamps (2, 3, 2, 3 ms at 400 Hz) read right.
    progress : bool
        Show a progress bar over the files.

    Returns
    -------
    list of Recording
        In the order of ``metadata.yaml``; each ``meta`` holds the file's
        entry merged over the folder's defaults, ``sample_rate_hz``,
        ``source_file`` and, from ``explorations``, ``true_branches``.

    Raises
    ------
    FileNotFoundError
        No folder, no ``metadata.yaml``, or a listed file is missing.
    ValueError
        Naming the file (and the line) for: a missing column, a value that is
        empty, NaN or not a number, a time column that does not increase, a
        rate that is not the stated one, a recording too short for the
        feature pipeline (:func:`min_duration_s`), an unknown label or
        ``units``, a repeated file.

    Warns
    -----
    RecordingWarning
        Once per kind, naming the files: gaps in the time column (a step over
        :data:`GAP_STEPS` sample periods: a dropout, which preprocessing
        would interpolate across) and channels that sit at their extreme
        value for :data:`CLIP_RUN` samples in a row (a saturated ADC).

    Examples
    --------
    >>> with warnings.catch_warnings(record=True) as said:
    ...     warnings.simplefilter("always")
    ...     recs = load_recordings(paths.SAMPLES / "recordings")
    >>> [str(w.message).split(":")[0] for w in said]  # one emulated scan's D2 at the rail
    ['1 of 40 recordings have a channel at its extreme value for 10+ samples in a row']
    >>> len(recs), recs[0].sample_rate_hz, sorted({r.meta["setup"] for r in recs})
    (40, 400.0, ['panda', 'rig2020'])
    """
    from cracklib.progress import progress_bar as tqdm
    from cracklib.types import LABELS, UNITS, Recording

    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"recordings folder not found: {folder}")
    doc = _load_metadata(folder)
    meta_path = folder / METADATA_FILE
    rate = float(doc["sample_rate_hz"])
    scale = 1e-3 if doc.get("time_unit", "s") == "ms" else 1.0
    defaults = {k: v for k, v in doc.items()
                if k not in ("format", "recordings", "explorations", "time_unit")}  # fmt: skip
    explorations = doc.get("explorations") or {}
    min_s = min_duration_s()
    out, seen, notes = [], set(), []
    for k, entry in enumerate(tqdm(doc["recordings"], desc="recordings", disable=not progress)):
        where_meta = f"{meta_path}, recordings[{k}]"
        if not isinstance(entry, Mapping) or not isinstance(entry.get("file"), str):
            raise ValueError(
                f"{where_meta}: each entry needs a 'file' (a CSV name), got {entry!r}."
            )
        name = entry["file"]
        if name in seen:
            raise ValueError(f"{where_meta}: file {name!r} is listed twice.")
        seen.add(name)
        path = folder / name
        if not name.endswith(_SUFFIXES):
            raise ValueError(f"{where_meta}: {name!r} is not a .csv or .csv.gz file.")
        if not path.is_file():
            raise FileNotFoundError(f"{where_meta}: file not found: {path}")
        meta = {**defaults, **{k2: v for k2, v in entry.items() if k2 != "file"}}
        meta["sample_rate_hz"] = rate
        meta.setdefault("acquisition_id", name.removesuffix(".gz").removesuffix(".csv"))
        meta["source_file"] = name
        units = meta.get("units")
        if units is not None and units not in UNITS:
            raise ValueError(f"{where_meta}: 'units' must be one of {', '.join(UNITS)} "
                             f"(or absent), got {units!r}.")  # fmt: skip
        label = meta.get("label")
        if label is not None and label not in LABELS:
            raise ValueError(f"{where_meta}: 'label' must be one of {', '.join(LABELS)} "
                             f"(or absent), got {label!r}.")  # fmt: skip
        ex = meta.get("exploration")
        if ex is not None and ex in explorations:
            meta["true_branches"] = int(explorations[ex]["true_branches"])
        frame = _read_csv(path, notes)
        frame = _check_frame(
            frame, str(path), channels, rate, rate_tolerance, scale, notes, min_s=min_s
        )
        if scale != 1.0:
            frame["t"] = frame["t"] * scale
        keep = ["t", *channels] + [c for c in ("x", "y", "z") if c in frame.columns]
        out.append(Recording.from_frame(frame[keep], meta))
    ids = [r.name for r in out]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise ValueError(f"{meta_path}: repeated acquisition ids {dup[:5]}")
    _warn_notes(notes, len(out))
    return out


# ---------------------------------------------------------------------------
# The authors' 2020 recordings (MATLAB files of the "surface type" data set)
# ---------------------------------------------------------------------------
#: Surface type column -> (surface kind, label) of the 2020 data set.
PALERMO2020_TYPES = {0: ("flat", "no_crack"), 1: ("crack", "crack"),
                     2: ("bump", "no_crack"), 3: ("wavy", "no_crack")}  # fmt: skip
PALERMO2020_COLUMNS = ("x_mm", "D1", "D2", "D3", "P", "direction", "slide", "type", "repetition")
PALERMO2020_RATE_HZ = 400.0
PALERMO2020_VARIABLE = "synchronized_data"


def _read_palermo2020_file(path: Path) -> np.ndarray:
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    try:
        mat = loadmat(path, variable_names=[PALERMO2020_VARIABLE])
    except (MatReadError, ValueError, TypeError, OSError, NotImplementedError) as exc:
        raise ValueError(f"{path}: not a readable MATLAB file ({exc})") from None
    if PALERMO2020_VARIABLE not in mat:
        raise ValueError(
            f"{path}: no variable {PALERMO2020_VARIABLE!r} (the 2020 data set's files hold "
            "one (N, 9) array of that name)."
        )
    data = np.asarray(mat[PALERMO2020_VARIABLE])
    if data.ndim != 2 or data.shape[1] != len(PALERMO2020_COLUMNS) or len(data) < 2:
        raise ValueError(
            f"{path}: {PALERMO2020_VARIABLE!r} must be an (N, 9) array with columns "
            f"{', '.join(PALERMO2020_COLUMNS)}, got shape {data.shape}."
        )
    if not np.issubdtype(data.dtype, np.number):
        raise ValueError(f"{path}: {PALERMO2020_VARIABLE!r} is not numeric ({data.dtype}).")
    data = data.astype(float)
    bad = ~np.isfinite(data)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise ValueError(f"{path}: row {row}, column {PALERMO2020_COLUMNS[col]!r} is not finite.")
    for col, allowed in ((5, {0.0, 1.0}), (7, set(map(float, PALERMO2020_TYPES)))):
        values = set(np.unique(data[:, col]).tolist())
        if not values <= allowed:
            raise ValueError(
                f"{path}: column {PALERMO2020_COLUMNS[col]!r} holds {sorted(values - allowed)}; "
                f"allowed values are {sorted(allowed)}."
            )
    for col in (7, 8):
        if len(np.unique(data[:, col])) != 1:
            raise ValueError(
                f"{path}: column {PALERMO2020_COLUMNS[col]!r} changes within the file; one "
                "file is one recording of one surface."
            )
    return data


def read_palermo2020(folder: str | os.PathLike | None = None, *, min_slide_s: float = 1.0) -> list:
    """Read the authors' 2020 recordings: one Recording per slide (out and back).

    The "surface type" part of the tactile and proximity data set of Palermo et
    al. (2020): the fibre-optic finger on a Phantom Omni sliding periodically
    over 3D-printed surfaces under the sensor's weight, 400 Hz. Each MATLAB
    file holds one recording of 12-13 slides in a variable
    ``synchronized_data``, an (N, 9) array: x position of the tip along the
    slide (mm), D1, D2, D3, P (ADC counts), slide direction (0 / 1), slide
    number, surface type (0 flat, 1 crack, 2 bump, 3 wavy), repetition.

    Parameters
    ----------
    folder : None or path-like
        A folder of ``*.mat`` files of that format, or one such file. None:
        the copy shipped in ``data/samples/palermo2020`` (repetitions 1-3).
    min_slide_s : float
        Slides shorter than this are dropped (the files' last, partial slide
        holds a single sample), s.

    Returns
    -------
    list of Recording
        Sorted by surface type, repetition and slide. Times from 0 at each
        slide's first sample (rows at 400 Hz), pose ``x`` = the tip's
        position along the slide in m (``y``, ``z`` zero; ``meta['pose_frame']``
        is ``'slide'``). ``meta``: ``label`` (``'crack'`` for type 1,
        ``'no_crack'`` for 0, 2, 3), ``setup`` ``'rig2020'``, ``surface_kind``
        (flat, crack, bump, wavy), ``surface_type``, ``repetition``,
        ``slide``, ``source_file``, ``speed_m_s`` (the slide's mean speed, from
        its x trace), ``units`` ``'adc_counts'``, ``sample_rate_hz`` 400,
        ``truth`` ``{'kind': surface_kind}`` (the crack's width is not part of
        the data set).

    Raises
    ------
    FileNotFoundError
        No such folder or file, or a folder without ``.mat`` files.
    ValueError
        Naming the file: not a MATLAB file, no ``synchronized_data``, not (N, 9),
        non-finite values, an unknown surface type or direction, a file that
        mixes surfaces or repetitions, or a repeated (type, repetition).

    References
    ----------
    Palermo, F., Konstantinova, J., Althoefer, K., Poslad, S., Farkhatdinov, I.
    "Automatic Fracture Characterization Using Tactile and Proximity Optical
    Sensing", Frontiers in Robotics and AI 7, 2020 (the data set's paper).

    Examples
    --------
    >>> recs = read_palermo2020()
    >>> len(recs), sorted({r.meta["surface_kind"] for r in recs})
    (144, ['bump', 'crack', 'flat', 'wavy'])
    >>> r = recs[0]
    >>> r.meta["setup"], r.label, r.sample_rate_hz, r.pose_m.shape[1]
    ('rig2020', 'no_crack', 400.0, 3)
    """
    from cracklib.types import Recording

    check_min = float(min_slide_s)
    if not math.isfinite(check_min) or check_min < 0:
        raise ValueError(f"'min_slide_s' must be a finite number >= 0, got {min_slide_s!r}.")
    folder = paths.SAMPLES / "palermo2020" if folder is None else Path(folder)
    if folder.is_file():
        files = [folder]
    elif folder.is_dir():
        files = sorted(folder.glob("*.mat"))
        if not files:
            raise FileNotFoundError(f"no .mat files of the 2020 data set in {folder}")
    else:
        raise FileNotFoundError(f"2020 recordings not found: {folder}")
    out, seen = [], {}
    for path in files:
        data = _read_palermo2020_file(path)
        stype, rep = int(data[0, 7]), int(data[0, 8])
        if (stype, rep) in seen:
            raise ValueError(
                f"{path}: surface type {stype}, repetition {rep} is also in {seen[stype, rep]}."
            )
        seen[stype, rep] = path.name
        kind, label = PALERMO2020_TYPES[stype]
        slides = data[:, 6]
        for slide in np.unique(slides):
            rows = np.flatnonzero(slides == slide)
            if rows[-1] - rows[0] + 1 != len(rows):
                raise ValueError(f"{path}: the rows of slide {int(slide)} are not contiguous.")
            part = data[rows]
            if (len(part) - 1) / PALERMO2020_RATE_HZ < check_min:
                continue
            t = np.arange(len(part)) / PALERMO2020_RATE_HZ
            x_m = part[:, 0] * 1e-3
            out_pass = part[:, 5] == part[0, 5]
            turn = int(np.argmin(out_pass)) if not out_pass.all() else len(part)
            stroke = float(np.ptp(x_m))
            speed = 2 * stroke / t[-1] if t[-1] > 0 else 0.0
            meta = {
                "acquisition_id": f"palermo2020-{kind}-r{rep}-s{int(slide):02d}",
                "label": label, "setup": "rig2020", "surface_kind": kind,
                "surface_type": stype, "repetition": rep, "slide": int(slide),
                "source_file": path.name, "sample_rate_hz": PALERMO2020_RATE_HZ,
                "units": "adc_counts", "pose_frame": "slide", "speed_m_s": speed,
                "turn_index": turn, "start_s": float(rows[0] / PALERMO2020_RATE_HZ),
                "truth": {"kind": kind},
            }  # fmt: skip
            pose = np.column_stack([x_m, np.zeros(len(part)), np.zeros(len(part))])
            chans = {c: part[:, 1 + k] for k, c in enumerate(("D1", "D2", "D3", "P"))}
            out.append(Recording(t, chans, meta, pose))
    out.sort(key=lambda r: (r.meta["surface_type"], r.meta["repetition"], r.meta["slide"]))
    return out


def write_table(frame, path: str | os.PathLike) -> Path:
    """Write a DataFrame (with its index) to Parquet atomically.

    Examples
    --------
    >>> import tempfile, pandas as pd
    >>> p = write_table(pd.DataFrame({"a": [1]}), Path(tempfile.mkdtemp()) / "t.parquet")
    >>> read_table(p).a.tolist()
    [1]
    """
    path = Path(path)
    with _atomic(path, "wb") as fh:
        frame.to_parquet(fh, index=True)
    return path


def read_table(path: str | os.PathLike):
    """Read a Parquet table written by :func:`write_table`."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"table not found: {path}")
    return pd.read_parquet(path)


def write_array(array, path: str | os.PathLike) -> Path:
    """Write an array to ``.npy`` atomically (no pickled objects).

    Examples
    --------
    >>> import tempfile
    >>> p = write_array(np.arange(3.0), Path(tempfile.mkdtemp()) / "a.npy")
    >>> read_array(p).tolist()
    [0.0, 1.0, 2.0]
    """
    path = Path(path)
    with _atomic(path, "wb") as fh:
        np.save(fh, np.asarray(array), allow_pickle=False)
    return path


def read_array(path: str | os.PathLike) -> np.ndarray:
    """Read an array written by :func:`write_array`."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"array not found: {path}")
    return np.load(path, allow_pickle=False)


def paper_results() -> dict:
    """The paper's own figures (``data/samples/paper_results.yaml``), for comparison.

    Examples
    --------
    >>> len(paper_results()["cross_setup"]["rows"])
    18
    """
    import yaml

    with open(paths.SAMPLES / "paper_results.yaml", encoding="utf-8") as fh:
        return yaml.safe_load(fh)


# ---------------------------------------------------------------------------
# Trained models (data/processed/models/)
# ---------------------------------------------------------------------------
_MODEL_FORMAT = "cracklib-model/1"
_MODEL_SUFFIXES = (".pt", ".pkl")


def save_model(path: str | os.PathLike, obj, *, params: Mapping) -> Path:
    """Save a trained model with the parameters that made it, atomically.

    Parameters
    ----------
    path : path-like
        ``.pt`` (``torch.save`` of a dict of tensors and plain values: a
        network's state) or ``.pkl`` (``pickle``: a scikit-learn model).
    obj : object
        What to store: for ``.pt`` only tensors, numbers, strings, lists and
        dicts (it is read back with ``weights_only=True``).
    params : mapping
        The parameters that made it (JSON-able), stored beside it.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile
    >>> p = save_model(Path(tempfile.mkdtemp()) / "m.pkl", {"w": [1, 2]}, params={"seed": 0})
    >>> load_model(p)
    ({'w': [1, 2]}, {'seed': 0})
    """
    path = Path(path)
    if path.suffix not in _MODEL_SUFFIXES:
        raise ValueError(
            f"'path' must end with one of {', '.join(_MODEL_SUFFIXES)}, got {path.name!r}."
        )
    if not isinstance(params, Mapping):
        raise TypeError(f"'params' must be a mapping, got {type(params).__name__}.")
    payload = {"format": _MODEL_FORMAT, "params": _to_jsonable(dict(params)), "model": obj}
    with _atomic(path, "wb") as fh:
        if path.suffix == ".pt":
            import torch

            torch.save(payload, fh)
        else:
            pickle.dump(payload, fh, protocol=pickle.HIGHEST_PROTOCOL)
    return path


#: Modules renamed by the move into layered packages (0.14): a model file
#: pickled before it still loads (its classes live on under the new names).
_MOVED_MODULES = {
    "cracklib.models": "cracklib.tactile.models",
    "cracklib.features": "cracklib.tactile.features",
    "cracklib.recording": "cracklib.types",
    "cracklib._graph_types": "cracklib.types",
}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        return super().find_class(_MOVED_MODULES.get(module, module), name)


def load_model(path: str | os.PathLike) -> tuple[object, dict]:
    """Read a model written by :func:`save_model`: ``(obj, params)``.

    ``.pt`` files are read with ``torch.load(weights_only=True)`` onto the
    CPU; ``.pkl`` files are unpickled (only open files you trust).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"model file not found: {path}")
    if path.suffix == ".pt":
        import torch

        payload = torch.load(path, map_location="cpu", weights_only=True)
    elif path.suffix == ".pkl":
        with open(path, "rb") as fh:
            payload = _Unpickler(fh).load()
    else:
        raise ValueError(
            f"'path' must end with one of {', '.join(_MODEL_SUFFIXES)}, got {path.name!r}."
        )
    if not isinstance(payload, dict) or payload.get("format") != _MODEL_FORMAT:
        raise ValueError(f"{path} is not a model written by cracklib.pipeline.io.save_model.")
    return payload["model"], payload["params"]
