"""The offline experiments: three models x six sensor subsets, within and across setups.

The paper's table "tb:offline_true": train on the Panda data, test on the
2020 rig's. Here every training also yields the within-setup figures (the
held-out 20 % of the Panda data), and the time-domain baseline runs beside
the frequency features. Models are cached by their parameters and the data's
fingerprint (:func:`cracklib.pipeline.cache.cached_fit`), so a second run retrains
nothing.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cracklib.check import check_option

__all__ = [
    "MODELS",
    "SetupData",
    "node_decisions",
    "offline_experiment",
    "offline_experiments",
    "predict",
    "pretrain",
    "prepare_setup",
    "runs_table",
    "score_groups",
    "score_models",
    "summarise",
    "trained_model",
    "usable_models",
]

MODELS = ("RF", "CNN", "M-CNN", "RF-time", "RF-level")
#: Format tag of the cached result tables (bump when the scoring changes).
RESULTS_FORMAT = "cracklib-offline/1"


@dataclass(frozen=True, eq=False)
class SetupData:
    """One setup's features, computed once for every model and sensor subset.

    Attributes
    ----------
    name : str
        Setup name.
    ids : tuple of str
        Acquisition ids, in order.
    y : (N,) ndarray of int
        crack = 1.
    table : pandas.DataFrame
        FFT + DWT peak statistics of all four channels (RF, M-CNN).
    time_table : pandas.DataFrame
        The time-domain baseline's features of all four channels.
    images : (N, 4, 2, 150, 150) ndarray of float32 or None
        CWT and spectrogram images per channel (CNN, M-CNN).
    fingerprint : str
        Hash of the features: part of every cached model's key.
    levels : pandas.DataFrame
        Each channel's resting level per acquisition
        (:func:`cracklib.tactile.resting_levels`): what ``'RF-level'`` divides the
        peak heights by.
    """

    name: str
    ids: tuple
    y: np.ndarray
    table: object
    time_table: object
    images: np.ndarray | None
    fingerprint: str
    levels: object


def usable_models(models, *setups):
    """``models`` without ``'RF-level'`` where a setup has no positive resting level.

    A recording's channel in signed units (a level near zero or below) has no resting
    level to divide by; the other models read it as they are. Says which setup and
    channel dropped the level forest (a warning), so a notebook runs on any recordings.

    Parameters
    ----------
    models : sequence of str
        Among :data:`MODELS`.
    *setups : SetupData or None
        Every setup the models train on or are scored on (None is skipped).

    Returns
    -------
    list of str

    Examples
    --------
    >>> usable_models(["RF", "CNN"])
    ['RF', 'CNN']
    """
    import warnings

    models = [check_option("models", m, MODELS) for m in models]
    if "RF-level" not in models:
        return models
    for setup in (s for s in setups if s is not None):
        bad = setup.levels.columns[setup.levels.isna().any().to_numpy()]
        if len(bad):
            warnings.warn(
                f"setup {setup.name!r}: channel(s) {', '.join(map(str, bad))} have no positive "
                f"resting level in some recordings (signed units?): 'RF-level' is left out.",
                stacklevel=2,
            )
            return [m for m in models if m != "RF-level"]
    return models


def prepare_setup(name: str, recordings, *, with_images: bool = True, progress=False,
                  cache: bool = False):  # fmt: skip
    """Preprocess a setup's recordings and compute every feature once.

    Parameters
    ----------
    name : str
        Setup name (``'panda'``, ``'rig2020'``, ...).
    recordings : list of Recording
        Labelled acquisitions.
    with_images : bool
        Also compute the CNN images (the slow part: ~8 ms per acquisition).
    progress : bool
        Progress bar over the images.
    cache : bool
        Read the features and images from ``data/processed/setups/`` when
        the same recordings (:func:`cracklib.pipeline.cache.recordings_digest`:
        their samples, not only their ids) were prepared before, else store
        them there: the notebooks that share a setup compute it once.

    Returns
    -------
    SetupData
    """
    if not cache:
        return SetupData(**_setup_fields(name, recordings, with_images, progress))
    from cracklib.pipeline.cache import cached_setup, recordings_digest

    # An alphanumeric file prefix; the name itself is part of the key.
    prefix = "".join(ch for ch in name if ch.isalnum() or ch == "_") or "setup"
    params = {"name": prefix, "setup": name, "recordings": recordings_digest(recordings),
              "with_images": bool(with_images)}  # fmt: skip
    fields = cached_setup(params, lambda: _setup_fields(name, recordings, with_images, progress))
    return SetupData(**fields)


def _setup_fields(name, recordings, with_images, progress) -> dict:
    from cracklib import tactile, types
    from cracklib.progress import progress_bar as tqdm
    from cracklib.tactile.signals import preprocess_many

    processed = preprocess_many(recordings)
    table = tactile.feature_table(processed)
    time_table = tactile.time_features(processed, sensors="D1,2,3+P")
    levels = tactile.resting_levels(processed)
    # Unlabelled acquisitions (the online loop deciding) get y = -1.
    y = tactile.encode_labels(table["label"]) if "label" in table else np.full(len(table), -1)
    images = None
    if with_images:
        chunks = []
        for i in tqdm(range(0, len(processed), 50), desc=f"{name} images", disable=not progress):
            batch = processed[i : i + 50]
            chunks.append(tactile.cnn_images_many(batch, channels=types.CHANNELS))
        images = np.concatenate(chunks).astype(np.float32)
    digest = hashlib.sha256(table.drop(columns="label", errors="ignore").to_numpy(float).tobytes())
    digest.update("|".join(table.index.astype(str)).encode())
    fingerprint = digest.hexdigest()[:16]
    return {"name": name, "ids": tuple(table.index.astype(str)), "y": y, "table": table,
            "time_table": time_table, "images": images, "fingerprint": fingerprint,
            "levels": levels}  # fmt: skip


def _channel_index(sensors):
    from cracklib.tactile.features import sensor_channels
    from cracklib.types import CHANNELS

    return [CHANNELS.index(c) for c in sensor_channels(sensors)]


def _xy(table, sensors, rows):
    from cracklib import tactile

    sub = tactile.select_sensors(table, sensors)
    return sub.drop(columns="label", errors="ignore").to_numpy(float)[rows]


def _xy_level(data: SetupData, sensors, rows):
    """The 'RF-level' inputs: the subset's peak statistics, heights over the resting levels."""
    from cracklib import tactile

    sub = tactile.select_sensors(data.table, sensors).iloc[rows]
    levelled = tactile.over_resting_level(sub, data.levels)
    return levelled.drop(columns="label", errors="ignore").to_numpy(float)


def _levels_digest(data: SetupData) -> str:
    """Hash of a setup's resting levels: part of the 'RF-level' cache keys."""
    values = np.ascontiguousarray(data.levels.to_numpy(float))
    return hashlib.sha256(values.tobytes()).hexdigest()[:16]


def _sensor_stem(sensors: str) -> str:
    """A sensor subset as a cache entry's name part: 'D1,2+P' -> 'D12P'."""
    return "".join(ch for ch in sensors if ch.isalnum())


def _fit_params(model, sensors, seed, train: SetupData, tr, *, epochs, batch_size):
    """The cache parameters of one (model, sensors, seed) training."""
    from cracklib.pipeline.cache import model_params

    name = {"RF": "rf", "CNN": "cnn", "M-CNN": "mcnn", "RF-time": "rftime",
            "RF-level": "rflevel"}[model]  # fmt: skip
    name += "_" + _sensor_stem(sensors)
    settings = {"model": model, "sensors": sensors, "seed": int(seed), "data": train.fingerprint}
    if model == "RF-level":
        settings["levels"] = _levels_digest(train)
    if model in ("CNN", "M-CNN"):
        from cracklib.tactile import TRAIN_THREADS

        settings.update(epochs=int(epochs), batch_size=int(batch_size), threads=TRAIN_THREADS)
    ids = [train.ids[i] for i in tr]
    return model_params(name, train_ids=ids, train_labels=np.asarray(train.y)[tr], **settings)


def _fit(model, sensors, seed, train: SetupData, tr, va, *, epochs, batch_size, cache,
         folder=None):  # fmt: skip
    from cracklib import tactile
    from cracklib.pipeline.cache import cached_fit

    params = _fit_params(model, sensors, seed, train, tr, epochs=epochs, batch_size=batch_size)

    def fit():
        if model == "RF":
            return tactile.fit_rf(_xy(train.table, sensors, tr), train.y[tr], seed=seed)
        if model == "RF-time":
            return tactile.fit_rf(_xy(train.time_table, sensors, tr), train.y[tr], seed=seed)
        if model == "RF-level":
            return tactile.fit_rf(_xy_level(train, sensors, tr), train.y[tr], seed=seed)
        ch = _channel_index(sensors)
        img = tactile.stack_images(train.images[:, ch])
        feats = _xy(train.table, sensors, slice(None)) if model == "M-CNN" else None
        val = (img[va], train.y[va]) + ((feats[va],) if feats is not None else ())
        return tactile.fit_cnn(
            img[tr], train.y[tr], features=None if feats is None else feats[tr],
            epochs=epochs, batch_size=batch_size, seed=seed, val=val,
        )  # fmt: skip

    if not cache:
        return fit()
    return _remember(cached_fit(params, fit, folder=folder), params, folder)


def _remember(net, params, folder=None):
    """Note ``net``'s cache entry (``params``, stored in ``folder``) for :func:`predict`."""
    from cracklib.pipeline.cache import key

    # its predictions beside the models' folder (data/processed/predictions/ by default)
    predictions = None if folder is None else Path(folder).parent / "predictions"
    _MODEL_KEYS[net] = (key(params), predictions)
    return net


#: The cache entry (key, predictions folder) of each model :func:`_fit` loaded or stored
#: (:func:`predict` caches its predictions under it; a model trained outside the cache has
#: none, and its predictions are never cached).
_MODEL_KEYS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


# ---------------------------------------------------------------------------
# Training in worker processes
# ---------------------------------------------------------------------------
# One worker's training setup, set once per worker by _init_worker (spawned processes).
_WORKER = {}


def _init_worker(train: SetupData, folder: str):
    _WORKER.update(train=train, folder=folder)


@contextlib.contextmanager
def _hidden_main():
    """While spawning worker processes: the caller's main module hidden from them.

    A spawned process imports the parent's script first. A script that calls
    the pipeline at its top level (no ``if __name__ == "__main__":`` guard)
    would start its work again in every worker; multiprocessing refuses that,
    and the parent's pool then waited for ever. cracklib's workers run
    cracklib's functions only, which need nothing from the script: within
    the block ``__main__`` has no ``__file__`` and no ``__spec__``, so the
    workers do not import it. Restored after.
    """
    import sys

    main = sys.modules.get("__main__")
    if main is None:
        yield
        return
    hidden = {k: main.__dict__.pop(k) for k in ("__file__",) if k in main.__dict__}
    spec = main.__dict__.get("__spec__")
    main.__spec__ = None
    try:
        yield
    finally:
        main.__dict__.update(hidden)
        main.__spec__ = spec


@contextlib.contextmanager
def _worker_environment():
    """Environment the workers start with (read when their OpenMP loads).

    Several workers share the cores: OpenMP threads that finished their
    share sleep instead of spinning (``OMP_WAIT_POLICY=PASSIVE``; measured on
    2 cores: spinning workers are slower together than one process alone).
    Set in this process while the workers are spawned (a spawned worker may
    import torch before any initializer runs), then restored; the caller's
    script is hidden from them (:func:`_hidden_main`).
    """
    import os

    old = os.environ.get("OMP_WAIT_POLICY")
    os.environ["OMP_WAIT_POLICY"] = old or "PASSIVE"
    try:
        with _hidden_main():
            yield
    finally:
        if old is None:
            os.environ.pop("OMP_WAIT_POLICY", None)


def _train_job(model, sensors, seed, epochs, batch_size):
    from cracklib.pipeline.evaluate import split_indices

    train = _WORKER["train"]
    tr, va, _ = split_indices(train.y, fractions=(0.6, 0.2, 0.2), seed=int(seed))
    _fit(model, sensors, seed, train, tr, va, epochs=epochs, batch_size=batch_size, cache=True,
         folder=_WORKER["folder"])  # fmt: skip
    return model, sensors, seed


_NETS = ("CNN", "M-CNN")


def _n_cores():
    import os

    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def pretrain(jobs, train: SetupData, *, epochs: int = 50, batch_size: int = 16, n_workers=None,
             progress: bool = False, folder=None) -> int:  # fmt: skip
    """Train the jobs missing from the model cache in parallel worker processes.

    Each job trains exactly as :func:`offline_experiment` would train it in
    this process: the same split, seed and torch thread count (one per
    training, :data:`cracklib.tactile.TRAIN_THREADS`), so the stored model is
    the same to the last bit, and ``offline_experiment`` then reads it from
    the cache. The workers are
    spawned (a fresh interpreter each, no forked OpenMP state), each gets the
    training setup once; the networks train first, then the forests.

    Parameters
    ----------
    jobs : iterable of (model, sensors, seed)
        ``model`` one of :data:`MODELS`.
    train : SetupData
        The training setup (:func:`prepare_setup`).
    epochs, batch_size : int
        CNN training, as for :func:`offline_experiment`.
    n_workers : int, optional
        Worker processes. Default: one per core (at most 8), for the forests
        and the networks alike (one thread each); on one core everything
        trains in ``offline_experiment`` itself. Each worker holds a copy of
        ``train`` (the paper profile's Panda images: ~0.2 GB) and one
        network's working memory (~0.3 GB). With a GPU, networks train in this
        process.
    progress : bool
        Progress bar over the jobs.
    folder : path-like, optional
        Model cache folder (default ``data/processed/models/``).

    Returns
    -------
    int
        How many jobs were trained (those already cached are skipped).

    Notes
    -----
    ``benchmarks/bench_pool.py`` times both kinds of job in this process and
    in workers and checks that the result tables are identical.
    """
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from multiprocessing import get_context
    from pathlib import Path

    from cracklib.check import check_int
    from cracklib.pipeline import paths
    from cracklib.pipeline.cache import has_model
    from cracklib.pipeline.evaluate import split_indices
    from cracklib.progress import progress_bar as tqdm

    if n_workers is not None:
        n_workers = check_int("n_workers", n_workers, low=1)
    folder = str(paths.PROCESSED / "models" if folder is None else Path(folder))
    missing = []
    for model, sensors, seed in jobs:
        check_option("model", model, MODELS)
        tr, _, _ = split_indices(train.y, fractions=(0.6, 0.2, 0.2), seed=int(seed))
        params = _fit_params(model, sensors, seed, train, tr, epochs=epochs, batch_size=batch_size)
        if not has_model(params, folder=folder):
            missing.append((model, sensors, int(seed)))
    nets = [job for job in missing if job[0] in _NETS]
    forests = [job for job in missing if job[0] not in _NETS]
    groups = []
    if nets and not _uses_gpu():  # a network trains on TRAIN_THREADS threads
        from cracklib.tactile import TRAIN_THREADS

        groups.append((nets, train, TRAIN_THREADS))
    if forests:  # a forest trains on one thread and reads no images
        groups.append((forests, dataclasses.replace(train, images=None), 1))
    trained = 0
    for group, setup, n_threads in groups:
        workers = min(n_workers or max(1, min(_n_cores() // n_threads, 8)), len(group))
        if workers < 2:
            continue
        pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=get_context("spawn"),
            initializer=_init_worker, initargs=(setup, folder),
        )  # fmt: skip
        try:
            with _worker_environment():  # the workers are spawned by the first submits
                futures = [pool.submit(_train_job, *job, epochs, batch_size) for job in group]
            done = as_completed(futures)
            for fut in tqdm(done, total=len(futures), desc=f"trainings ({workers} workers)",
                            disable=not progress):  # fmt: skip
                fut.result()  # a worker's error is raised here
        except BaseException:
            # An error or an interrupt: no new job starts; the running ones write
            # complete cache entries or none (atomic writes), then their workers exit.
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
        trained += len(group)
    return trained


def _uses_gpu():
    import torch

    return bool(torch.cuda.is_available())


def _proba(model, net, sensors, data: SetupData, rows):
    from cracklib import tactile

    if model == "RF":
        return net.predict_proba(_xy(data.table, sensors, rows))
    if model == "RF-time":
        return net.predict_proba(_xy(data.time_table, sensors, rows))
    if model == "RF-level":
        return net.predict_proba(_xy_level(data, sensors, rows))
    img = tactile.stack_images(data.images[:, _channel_index(sensors)][rows])
    if model == "M-CNN":
        return net.predict_proba(img, _xy(data.table, sensors, rows))
    return net.predict_proba(img)


def offline_experiment(
    train: SetupData,
    test: SetupData,
    *,
    models=MODELS,
    subsets=None,
    seeds_rf=range(10),
    seeds_cnn=range(3),
    epochs: int = 50,
    batch_size: int = 16,
    min_recall: float = 0.95,
    cache: bool = True,
    progress: bool = False,
    tests=None,
    n_workers=None,
):
    """Train every model on every sensor subset and seed; score within and across setups.

    For each seed the training setup is split 60/20/20 (stratified); the model
    trains on the 60 %, the 20 % validation part picks the recall-first
    threshold (:func:`cracklib.metrics.recall_first_threshold`), the last
    20 % is the within-setup test, and the whole test setup is the
    cross-setup test.

    Parameters
    ----------
    train, test : SetupData
        From :func:`prepare_setup` (the test setup may lack images when no
        CNN runs).
    models : sequence of {'RF', 'CNN', 'M-CNN', 'RF-time', 'RF-level'}
        ``'RF-time'`` is the Random Forest on the time-domain baseline,
        ``'RF-level'`` the RF with its peak heights over each channel's resting
        level (:func:`cracklib.tactile.over_resting_level`).
    subsets : sequence of str, optional
        Sensor subsets (default the paper's six).
    seeds_rf, seeds_cnn : iterable of int
        Seeds of the forests and of the networks.
    epochs, batch_size : int
        CNN training (the paper: 50 epochs).
    min_recall : float
        Recall target of the recall-first operating point.
    cache : bool
        Reuse trained models from ``data/processed/models/`` and the result
        table from ``data/processed/`` (keyed by the data's fingerprints,
        the jobs and the settings: a warm run scores nothing again).
    progress : bool
        Progress bar over the trainings.
    tests : mapping of str to SetupData, optional
        Further test sets scored by the same models, each under its own
        ``evaluation`` name (e.g. ``{'real': ...}``: the authors' real 2020
        recordings; nothing of them reaches the training).
    n_workers : int, optional
        Worker processes that train the models missing from the cache
        (:func:`pretrain`, whose default fills the cores; 1: train here, one
        after the other). The results are the same for any value.

    Returns
    -------
    pandas.DataFrame
        One row per (model, sensors, seed, evaluation, operating point) with
        ``accuracy``, ``precision``, ``recall``, ``f1`` (percent) and the
        ``threshold``; ``evaluation`` is ``'within'``, ``'cross'`` or a key
        of ``tests``, ``operating`` ``'0.5'`` or ``'recall-first'``.
    """
    from cracklib.tactile.features import SENSOR_SUBSETS

    for m in models:
        check_option("models", m, MODELS)
    tests = dict(tests or {})
    for name in tests:
        if name in ("within", "cross"):
            raise ValueError(f"'tests' keys must differ from 'within' and 'cross', got {name!r}.")
    subsets = list(SENSOR_SUBSETS) if subsets is None else list(subsets)
    seeds_rf = [int(v) for v in seeds_rf]
    seeds_cnn = [int(v) for v in seeds_cnn]
    jobs = [(m, s, seed) for m in models for s in subsets
            for seed in (seeds_cnn if m in _NETS else seeds_rf)]  # fmt: skip
    if not cache:
        return _score_jobs(jobs, train, test, tests, epochs, batch_size, min_recall, False,
                           progress)  # fmt: skip
    from cracklib.pipeline.cache import cached_table

    # The scores too are kept: a warm run reads one table instead of scoring every model.
    sets = {"train": train, "test": test, **{f"tests.{k}": v for k, v in tests.items()}}
    params = {"format": RESULTS_FORMAT, "table": "offline",
              # the features' fingerprints and the labels (the fingerprint hashes features only)
              "data": {k: [v.fingerprint, _labels_digest(v.y)] for k, v in sets.items()},
              "jobs": jobs, "epochs": int(epochs), "batch_size": int(batch_size),
              "min_recall": float(min_recall)}  # fmt: skip

    def compute():
        # the missing models in parallel; the scoring loop then reads them
        pretrain(jobs, train, epochs=epochs, batch_size=batch_size, n_workers=n_workers,
                 progress=progress)  # fmt: skip
        return _score_jobs(jobs, train, test, tests, epochs, batch_size, min_recall, True,
                           progress)  # fmt: skip

    return cached_table(params, compute)


def _labels_digest(y) -> str:
    return hashlib.sha256(np.asarray(y, dtype=np.int64).tobytes()).hexdigest()[:16]


def _score_jobs(jobs, train, test, tests, epochs, batch_size, min_recall, cache, progress):
    import pandas as pd

    from cracklib.metrics import classification_metrics, recall_first_threshold
    from cracklib.pipeline.evaluate import split_indices
    from cracklib.progress import progress_bar as tqdm

    rows = []
    for model, sensors, seed in tqdm(jobs, desc="trainings", disable=not progress):
        tr, va, te = split_indices(train.y, fractions=(0.6, 0.2, 0.2), seed=int(seed))
        net = _fit(model, sensors, seed, train, tr, va, epochs=epochs, batch_size=batch_size,
                   cache=cache)  # fmt: skip
        threshold = recall_first_threshold(
            train.y[va], _proba(model, net, sensors, train, va), min_recall=min_recall
        )
        evaluations = [("within", train, te), ("cross", test, slice(None))]
        evaluations += [(name, data, slice(None)) for name, data in tests.items()]
        for evaluation, data, idx in evaluations:
            proba = _proba(model, net, sensors, data, idx)
            for operating, thr in (("0.5", 0.5), ("recall-first", threshold)):
                scores = classification_metrics(data.y[idx], proba, threshold=thr)
                rows.append({"model": model, "sensors": sensors, "seed": int(seed),
                             "evaluation": evaluation, "operating": operating,
                             "threshold": float(thr), **scores})  # fmt: skip
    return pd.DataFrame(rows)


def offline_experiments(realisations, *, models=MODELS, subsets=None, seeds_rf=range(10),
                        seeds_cnn=range(3), **kwargs):  # fmt: skip
    """:func:`offline_experiment` over several data realisations, one table.

    The forests train on every realisation with every one of ``seeds_rf``;
    network seed k trains on realisation k (its data and its initialisation
    both change with k), so the networks' number of trainings stays that of
    one realisation while their spread covers both sources of variance.

    Parameters
    ----------
    realisations : sequence of (int, SetupData, SetupData)
        ``(data_seed, train, test)`` per realisation (:func:`prepare_setup`;
        a realisation's train setup needs images only when a network trains
        on it).
    models, subsets, seeds_rf, seeds_cnn
        As for :func:`offline_experiment`; ``seeds_cnn`` may not be longer
        than ``realisations`` when a network is among ``models``.
    **kwargs
        Passed to :func:`offline_experiment` (``epochs``, ``tests``, ``cache``...).

    Returns
    -------
    pandas.DataFrame
        :func:`offline_experiment`'s rows with a ``data_seed`` column.
    """
    import pandas as pd

    realisations = list(realisations)
    if not realisations:
        raise ValueError("'realisations' is empty: there is no data to train on.")
    seeds_cnn = [int(v) for v in seeds_cnn]
    if any(m in _NETS for m in models) and len(seeds_cnn) > len(realisations):
        raise ValueError(
            f"'seeds_cnn' ({len(seeds_cnn)} seeds) needs as many data realisations (network "
            f"seed k trains on realisation k), got {len(realisations)}."
        )
    frames = []
    for k, (data_seed, train, test) in enumerate(realisations):
        nets = seeds_cnn[k : k + 1]
        run = [m for m in models if m not in _NETS or nets]
        frame = offline_experiment(train, test, models=run, subsets=subsets, seeds_rf=seeds_rf,
                                   seeds_cnn=nets, **kwargs)  # fmt: skip
        frame.insert(2, "data_seed", int(data_seed))
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


_METRICS = ("accuracy", "precision", "recall", "f1")


def summarise(results, *, evaluation: str = "cross", operating: str = "0.5"):
    """Mean, spread and 95 % interval over data and model seeds, one row per (model, sensors).

    Parameters
    ----------
    results : pandas.DataFrame
        :func:`offline_experiment` or :func:`offline_experiments` rows (without a
        ``data_seed`` column: one data realisation).
    evaluation, operating : str
        Which rows.

    Returns
    -------
    pandas.DataFrame
        Columns ``model``, ``sensors``, ``n_seeds`` (model seeds),
        ``n_data_seeds``, ``n_runs``, and per metric (accuracy, precision,
        recall, F1; percent) ``<metric>_mean`` (the mean of the data seeds'
        means), ``<metric>_std`` (over all runs), ``<metric>_low`` /
        ``<metric>_high`` (:func:`cracklib.pipeline.intervals.nested_interval`:
        t over data seeds, clipped to 0-100; NaN for one run) and, for F1,
        ``f1_std_between_data`` / ``f1_std_between_model`` (NaN where the
        design cannot split them); ``interval`` names the F1 interval's method.

    Examples
    --------
    >>> import pandas as pd
    >>> runs = pd.DataFrame([{"model": "RF", "sensors": "P", "data_seed": d, "seed": s,
    ...                       "evaluation": "cross", "operating": "0.5", "accuracy": 80 + d + s,
    ...                       "precision": 80.0, "recall": 80.0, "f1": 80.0 + d + s}
    ...                      for d in (0, 2, 4) for s in (0, 1)])
    >>> row = summarise(runs).iloc[0]
    >>> int(row["n_seeds"]), int(row["n_data_seeds"]), float(row["f1_mean"]), row["interval"]
    (2, 3, 82.5, 't over 3 data seeds (each the mean of up to 2 model seeds)')
    """
    import pandas as pd

    from cracklib.pipeline.intervals import nested_interval

    sel = results[(results["evaluation"] == evaluation) & (results["operating"] == operating)]
    if "data_seed" not in sel:
        sel = sel.assign(data_seed=0)
    rows = []
    for (model, sensors), g in sel.groupby(["model", "sensors"], sort=False):
        row = {"model": model, "sensors": sensors, "n_seeds": int(g["seed"].nunique()),
               "n_data_seeds": int(g["data_seed"].nunique()), "n_runs": len(g)}  # fmt: skip
        for metric in _METRICS:
            iv = nested_interval(g, metric)
            row[f"{metric}_mean"] = iv["mean"]
            row[f"{metric}_std"] = iv["std"] if iv["std"] is not None else 0.0
            # a percentage's interval stays within 0-100 (t's symmetric interval can leave it)
            row[f"{metric}_low"] = np.nan if iv["low"] is None else max(0.0, iv["low"])
            row[f"{metric}_high"] = np.nan if iv["high"] is None else min(100.0, iv["high"])
            if metric == "f1":
                for part in ("std_between_data", "std_between_model"):
                    row[f"f1_{part}"] = np.nan if iv[part] is None else iv[part]
                row["interval"] = iv["method"]
        rows.append(row)
    return pd.DataFrame(rows)


def runs_table(results, *, evaluation: str = "cross", operating: str = "0.5"):
    """The per-run scores of one evaluation, for a results file (what the intervals come from).

    Returns
    -------
    pandas.DataFrame
        Columns ``model``, ``sensors``, ``data_seed``, ``seed`` and the four
        metrics (percent), one row per training.
    """
    sel = results[(results["evaluation"] == evaluation) & (results["operating"] == operating)]
    if "data_seed" not in sel:
        sel = sel.assign(data_seed=0)
    return sel[["model", "sensors", "data_seed", "seed", *_METRICS]].reset_index(drop=True)


def trained_model(model: str, sensors: str, seed: int, train: SetupData, *, epochs: int = 50,
                  batch_size: int = 16, cache: bool = True):  # fmt: skip
    """The model :func:`offline_experiment` trains for (model, sensors, seed), from the cache.

    Returns
    -------
    model : TrainedRF or TrainedNet
        (``.history`` holds a network's training curves.)
    split : (train, val, test) tuple of index arrays
        The split of the training setup it was trained on.
    """
    from cracklib.pipeline.evaluate import split_indices

    check_option("model", model, MODELS)
    tr, va, te = split_indices(train.y, fractions=(0.6, 0.2, 0.2), seed=int(seed))
    net = _fit(model, sensors, seed, train, tr, va, epochs=epochs, batch_size=batch_size,
               cache=cache)  # fmt: skip
    return net, (tr, va, te)


def predict(kind: str, model, sensors: str, data: SetupData, rows=slice(None)) -> np.ndarray:
    """P(crack) of a trained model on (rows of) a setup's data.

    Parameters
    ----------
    kind : {'RF', 'CNN', 'M-CNN', 'RF-time', 'RF-level'}
        Which of :data:`MODELS` ``model`` is: it decides the inputs (feature
        table, time-domain table, CNN images, images and table, or the table
        over the resting levels).
    model : TrainedRF or TrainedNet
        As :func:`trained_model` returns it (a forest for the RF kinds, a
        network for the CNN kinds).
    sensors : str
        The sensor subset it was trained on (``'D1,2,3+P'``, ...).
    data : SetupData
        The setup to classify (:func:`prepare_setup`).
    rows : slice or array of int
        Which recordings of ``data``.

    Returns
    -------
    (N,) ndarray of float
        P(crack) per recording.
    """
    check_option("kind", kind, MODELS)
    entry = _MODEL_KEYS.get(model)
    if entry is None or not data.fingerprint:
        return _proba(kind, model, sensors, data, rows)
    entry, folder = entry
    from cracklib.pipeline.cache import cached_proba

    index = np.ascontiguousarray(np.arange(len(data.y))[rows], np.int64)
    which = hashlib.sha256(index.tobytes()).hexdigest()[:16]
    params = {"name": f"{kind}_{sensors}", "model": entry, "kind": kind, "sensors": sensors,
              "data": data.fingerprint, "rows": which}  # fmt: skip
    if kind == "RF-level":
        params["levels"] = _levels_digest(data)
    return cached_proba(params, len(index), lambda: _proba(kind, model, sensors, data, rows),
                        folder=folder)  # fmt: skip


def score_models(
    test: SetupData,
    train: SetupData,
    *,
    models=("RF", "CNN", "M-CNN"),
    subsets=None,
    seeds=(0,),
    epochs: int = 50,
    batch_size: int = 16,
    threshold: float = 0.5,
):
    """Score the trained models of :func:`offline_experiment` on new acquisitions.

    The online experiments reuse the models trained on the panda data (from
    the cache) to classify the nodes the robot scanned.

    Parameters
    ----------
    test : SetupData
        The new acquisitions, labelled from their ground truth.
    train : SetupData
        The training setup the models were trained on.
    models, subsets, seeds : sequences
        What to score (default subsets: the paper's six).
    epochs, batch_size : int
        As in the training (they are part of the models' cache keys).
    threshold : float
        Decision threshold on P(crack).

    Returns
    -------
    pandas.DataFrame
        One row per (model, sensors, seed): accuracy, precision, recall, F1
        (percent) and ``n`` (nodes scored).
    """
    import pandas as pd

    from cracklib.metrics import classification_metrics
    from cracklib.tactile.features import SENSOR_SUBSETS

    subsets = list(SENSOR_SUBSETS) if subsets is None else list(subsets)
    # the models not in the cache yet train side by side (one worker per core)
    pretrain([(m, s, seed) for m in models for s in subsets for seed in seeds], train,
             epochs=epochs, batch_size=batch_size)  # fmt: skip
    rows = []
    for model in models:
        for sensors in subsets:
            for seed in seeds:
                net, _ = trained_model(model, sensors, seed, train, epochs=epochs,
                                       batch_size=batch_size)  # fmt: skip
                proba = predict(model, net, sensors, test)
                scores = classification_metrics(test.y, proba, threshold=threshold)
                rows.append({"model": model, "sensors": sensors, "seed": int(seed),
                             "n": len(test.y), **scores})  # fmt: skip
    return pd.DataFrame(rows)


def score_groups(recordings, group, train: SetupData, *, column: str = "group",
                 cache: bool = False, **kwargs):  # fmt: skip
    """:func:`score_models` on each group of recordings, one table.

    Parameters
    ----------
    recordings : list of Recording
        Labelled acquisitions (e.g. the online scans).
    group : callable
        ``group(recording) -> str``: the group a recording belongs to (its
        modality, its occluder...).
    train : SetupData
        The training setup the models were trained on.
    column : str
        Name of the groups' column, placed first.
    cache : bool
        Each group's features and images from (or into) the setups' cache
        (:func:`prepare_setup`).
    **kwargs
        Passed to :func:`score_models` (``models``, ``subsets``, ``seeds``,
        ``epochs``...).

    Returns
    -------
    pandas.DataFrame
        The rows of :func:`score_models` for every group, groups in sorted
        order, with the group in ``column``.
    """
    import pandas as pd

    recordings = list(recordings)
    if not recordings:
        raise ValueError("'recordings' is empty: there is nothing to score.")
    groups: dict = {}
    for rec in recordings:
        groups.setdefault(str(group(rec)), []).append(rec)
    frames = []
    for name in sorted(groups):
        scores = score_models(prepare_setup(name, groups[name], cache=cache), train, **kwargs)
        scores.insert(0, column, name)
        frames.append(scores)
    return pd.concat(frames, ignore_index=True)


def node_decisions(recordings, train: SetupData, classifiers, *, seed: int = 0, epochs: int = 50,
                   batch_size: int = 16, threshold: float = 0.5, cache: bool = False):  # fmt: skip
    """Each classifier's crack decision on each scanned node, with the node's exploration.

    What the bootstrap over explorations resamples
    (:func:`cracklib.pipeline.report.online_intervals`).

    Parameters
    ----------
    recordings : list of Recording
        The scanned nodes, labelled, each with ``meta['exploration']`` (and
        ``meta['modality']`` where there are several).
    train : SetupData
        The training setup the models were trained on.
    classifiers : iterable of (str, str)
        ``(model, sensors)`` pairs.
    seed, epochs, batch_size : int
        The models' seed and training settings (their cache keys).
    threshold : float
        Decision threshold on P(crack).
    cache : bool
        The nodes' features and images from (or into) the setups' cache
        (:func:`prepare_setup`).

    Returns
    -------
    pandas.DataFrame
        One row per node (index: its name): ``exploration``, ``modality``,
        ``crack`` (bool, the truth) and one bool column per classifier,
        named ``'<model> <sensors>'``.
    """
    import pandas as pd

    recordings = list(recordings)
    if not recordings:
        raise ValueError("'recordings' is empty: there is nothing to decide.")
    missing = [r.name for r in recordings if "exploration" not in r.meta]
    if missing:
        raise ValueError(
            f"{len(missing)} recordings have no meta['exploration'] (e.g. {missing[0]!r}): the "
            f"nodes' explorations are the bootstrap's units."
        )
    classifiers = [(str(m), str(s)) for m, s in classifiers]
    for m, _ in classifiers:
        check_option("model", m, MODELS)
    data = prepare_setup("nodes", recordings, with_images=any(m in _NETS for m, _ in classifiers),
                         cache=cache)  # fmt: skip
    out = pd.DataFrame({
        "exploration": [str(r.meta["exploration"]) for r in recordings],
        "modality": [str(r.meta.get("modality", "")) for r in recordings],
        "crack": [r.label == "crack" for r in recordings],
    }, index=pd.Index([r.name for r in recordings], name="node"))  # fmt: skip
    for model, sensors in classifiers:
        net, _ = trained_model(model, sensors, seed, train, epochs=epochs, batch_size=batch_size)
        out[f"{model} {sensors}"] = predict(model, net, sensors, data) >= threshold
    return out
