"""Emulated data sets and online explorations, run by the pipeline and cached.

The emulator produces recordings (:func:`emulator.acquire.make_dataset`) and
an online rig (:func:`emulator.rig.open_rig`); the pipeline runs its loop
(:func:`cracklib.pipeline.online.explore_scene`) on that rig and stores what came out
(:mod:`cracklib.pipeline.cache`):

- :func:`load_or_make_dataset`: a labelled training / test set of one setup,
  in ``data/raw/<setup>-<key>/``;
- :func:`explore_surface`: the online loop on one emulated surface, its scans
  labelled from the geometry; :func:`run_explorations` over every run of
  :func:`emulator.rig.modality_runs`;
- :func:`load_or_explore`: those explorations, in
  ``data/processed/online-<key>/``.

Each key covers the emulator's constants (the finger's YAML and the tile
definitions), so changing the physics makes new data.

The emulator is imported inside the functions (importing it loads PyBullet).

Examples
--------
>>> p = dataset_params("rig2020", n_per_class=2, seed=0)
>>> p["setup"], p["version"], "physics" in p
('rig2020', 3, False)
>>> dataset_folder("rig2020", p).parent.name
'raw'
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path

from cracklib.check import check_rng
from cracklib.pipeline import cache, paths

__all__ = [
    "dataset_folder",
    "dataset_params",
    "explorations_params",
    "explore_surface",
    "load_or_explore",
    "load_or_make_calibration",
    "load_or_make_dataset",
    "make_missing_datasets",
    "run_explorations",
    "write_sample_recordings",
]

#: Version of an emulated data set (part of its key). 2: ``meta["physics"]`` (the contact audit);
#: 3: the true graph keeps a spur whose lobe is as long as it is wide (labels and truth change
#: on crack-complex-3). (A change of the emulator's constants changes the key through the YAML
#: texts.)
DATASET_VERSION = 3
#: Format of a cached exploration (part of its key). 4: the measured lengths over the
#: branches' simplified polylines (:func:`cracklib.vision.branch_polyline`); 5: the true
#: lengths are the grooves' extents (:meth:`emulator.truth.TruthGraph.extent_m`); 6: the true
#: graph's spur rule (:data:`DATASET_VERSION` 3); 7: the vision's junctions where the arms'
#: centre lines meet (lengths, orientations; the midpoints, so the plans, stay the chain's);
#: 8: a terminal branch whose lobe beyond its host's rim is shorter than its own width is a
#: bulge of the rim, not a branch (the true graph's rule, on the vision's side); 9: each
#: exploration and each scan draws from its own noise stream (emulator.acquire.ScanNoise).
EXPLORATIONS_FORMAT = "online/9"


def _emulator_constants() -> dict:
    """The texts of the finger's constants and the tile definitions (part of every key)."""
    return {
        "finger_yaml": (paths.ROOT / "emulator" / "finger.yaml").read_text(),
        "tiles_yaml": (paths.SAMPLES / "tiles.yaml").read_text(),
    }


# ---------------------------------------------------------------------------
# Training / test data sets
# ---------------------------------------------------------------------------
def dataset_params(setup: str, *, n_per_class: int = 150, seed: int = 0,
                   px_per_m: float = 4000.0, noise_scale: float = 1.0,
                   physics=None) -> dict:  # fmt: skip
    """The parameters that identify an emulated data set (its cache key's input).

    ``noise_scale`` and ``physics`` enter only when they differ from the
    documented sensor (1 and none), so its data sets keep their key.

    Raises
    ------
    TypeError
        ``seed`` is not an int.
    ValueError
        A bad key or value in ``physics`` (named), before any work.
    """
    return _dataset_params(setup, n_per_class, seed, px_per_m, noise_scale, physics)[0]


def _dataset_params(setup, n_per_class, seed, px_per_m, noise_scale, physics):
    """:func:`dataset_params` and the parsed ``physics`` overrides."""
    from emulator import acquire

    if not isinstance(seed, int) or isinstance(seed, bool):
        raise TypeError(f"'seed' must be an int for a cached data set, got {type(seed).__name__}.")
    params = {
        "setup": setup, "n_per_class": n_per_class, "seed": seed, "px_per_m": px_per_m,
        **_emulator_constants(), "version": DATASET_VERSION,
    }  # fmt: skip
    if noise_scale != 1.0:  # the documented sensor keeps its cache key
        params["noise_scale"] = float(noise_scale)
    physics = acquire._physics(physics)
    acquire._setups(float(noise_scale), physics)  # a bad key fails here, not after a cache miss
    if physics:
        params["physics"] = dict(sorted(physics.items()))
    return params, physics


def dataset_folder(setup: str, params: Mapping, *, folder=None) -> Path:
    """``<folder>/<setup>-<key>`` (default ``data/raw/``): where the data set of ``params`` is."""
    folder = paths.RAW if folder is None else Path(folder)
    return folder / f"{setup}-{cache.key(params)}"


def load_or_make_dataset(setup: str, *, n_per_class: int = 150, seed: int = 0,
                         px_per_m: float = 4000.0, noise_scale: float = 1.0,
                         physics=None, progress: bool = False, folder=None) -> list:  # fmt: skip
    """A data set from ``data/raw/`` if one with the same parameters exists, else made and saved.

    The cache key (:func:`dataset_params`) covers the parameters, the finger's
    YAML and the tile definitions, so changing the physics regenerates the
    data. Writing is atomic (:func:`cracklib.pipeline.cache.write_dataset`).

    Parameters
    ----------
    setup, n_per_class, px_per_m, noise_scale, physics, progress
        As :func:`emulator.acquire.make_dataset`. ``noise_scale`` and
        ``physics`` enter the cache key only when they differ from the
        documented sensor (1 and none), so its data sets keep their key.
    seed : int
        Random source (an int: it is part of the key).
    folder : path-like, optional
        Where the data sets live (default ``data/raw/``).

    Returns
    -------
    list of Recording

    Raises
    ------
    ValueError
        As :func:`emulator.acquire.make_dataset` (a bad ``physics`` key before
        the cache is read).
    cracklib.pipeline.cache.CacheError
        The entry exists but cannot be read.
    """
    from emulator import acquire

    params, physics = _dataset_params(setup, n_per_class, seed, px_per_m, noise_scale, physics)
    path = dataset_folder(setup, params, folder=folder)
    recs = cache.read_dataset(path, cache.key(params))
    if recs is not None:
        return recs
    recs = acquire.make_dataset(setup, n_per_class=n_per_class, seed=seed, px_per_m=px_per_m,
                                noise_scale=noise_scale, physics=physics,
                                progress=progress)  # fmt: skip
    cache.write_dataset(path, recs, params=params)
    return recs


def load_or_make_calibration(*, seed: int = 0, n_repeats: int = 3, noise_scale: float = 1.0,
                             physics=None, angles_deg=None, progress: bool = False,
                             folder=None):  # fmt: skip
    """The width-calibration scans from ``data/raw/calibration-<key>/``, else scanned and saved.

    :func:`emulator.calibration.calibration_scans`: the Panda finger across
    the calibration print's grooves of known widths. The key covers its
    parameters and the emulator's constants (the finger's YAML and the tile
    definitions), so a finger with another spot is calibrated anew.

    Parameters
    ----------
    seed : int
        Random source (an int: part of the key).
    n_repeats, noise_scale, physics, angles_deg, progress
        As :func:`emulator.calibration.calibration_scans` (``angles_deg`` None:
        its default).
    folder : path-like, optional
        Where the entries live (default ``data/raw/``).

    Returns
    -------
    recordings : list of Recording
    path : Path
        The cached data set.
    """
    from emulator import acquire, calibration

    if not isinstance(seed, int) or isinstance(seed, bool):
        raise TypeError(f"'seed' must be an int for cached scans, got {type(seed).__name__}.")
    physics = acquire._physics(physics)
    acquire._setups(float(noise_scale), physics)  # a bad key fails here, not after a cache miss
    angles = calibration.CALIBRATION_ANGLES_DEG if angles_deg is None else tuple(angles_deg)
    params = {**calibration.calibration_params(seed=seed, n_repeats=n_repeats,
                                               noise_scale=noise_scale, physics=physics,
                                               angles_deg=angles),
              **_emulator_constants()}  # fmt: skip
    path = dataset_folder("calibration", params, folder=folder)
    recs = cache.read_dataset(path, cache.key(params))
    if recs is not None:
        return recs, path
    recs = calibration.calibration_scans(seed=seed, n_repeats=n_repeats, noise_scale=noise_scale,
                                         physics=physics, angles_deg=angles,
                                         progress=progress)  # fmt: skip
    cache.write_dataset(path, recs, params=params)
    return recs, path


def _make_one(setup, kwargs):
    load_or_make_dataset(setup, **kwargs)  # the worker writes the cache entry; nothing returned


def make_missing_datasets(specs, *, n_per_class: int = 150, px_per_m: float = 4000.0,
                          noise_scale: float = 1.0, physics=None, n_workers=None,
                          progress: bool = False, folder=None) -> int:  # fmt: skip
    """Make the data sets of several (setup, seed) missing from the cache, side by side.

    Each missing data set is made in a worker process (spawned; one per core,
    at most one per data set) by :func:`load_or_make_dataset` and written to
    the cache, where :func:`load_or_make_dataset` then reads it: the same
    recordings for any number of workers (the generator is seeded per data set).

    Parameters
    ----------
    specs : sequence of (str, int)
        ``(setup, seed)`` per data set.
    n_per_class, px_per_m, noise_scale, physics, folder
        As :func:`load_or_make_dataset`, the same for every data set.
    n_workers : int, optional
        Worker processes (default: the cores; 1: one after the other, here).
    progress : bool
        A progress bar over the data sets made.

    Returns
    -------
    int
        How many data sets were made.
    """
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from multiprocessing import get_context

    from cracklib.check import check_int
    from cracklib.pipeline.experiments import _n_cores
    from cracklib.progress import progress_bar

    specs = [(str(setup), int(seed)) for setup, seed in specs]
    folder = paths.RAW if folder is None else Path(folder)  # resolved here, for the workers
    kwargs = {"n_per_class": n_per_class, "px_per_m": px_per_m, "noise_scale": noise_scale,
              "physics": physics, "folder": folder}  # fmt: skip
    missing = []
    for setup, seed in dict.fromkeys(specs):
        params, _ = _dataset_params(setup, n_per_class, seed, px_per_m, noise_scale, physics)
        path = dataset_folder(setup, params, folder=folder)
        if not cache.has_dataset(path, cache.key(params)):
            missing.append((setup, seed))
    workers = _n_cores() if n_workers is None else check_int("n_workers", n_workers, low=1)
    workers = min(workers, len(missing))
    if workers < 2:
        for setup, seed in missing:
            load_or_make_dataset(setup, seed=seed, progress=progress, **kwargs)
    else:
        from cracklib.pipeline.experiments import _hidden_main

        pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"))
        try:
            with _hidden_main():  # the workers are spawned by the first submits
                futures = [pool.submit(_make_one, setup, {**kwargs, "seed": seed})
                           for setup, seed in missing]  # fmt: skip
            for fut in progress_bar(as_completed(futures), total=len(futures),
                                    desc=f"data sets ({workers} workers)",
                                    disable=not progress):  # fmt: skip
                fut.result()  # a worker's error is raised here
        except BaseException:
            # An error or an interrupt: nothing new starts; the running workers write a
            # complete data set or none (atomic writes), then exit.
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
    return len(missing)


def write_sample_recordings(folder, *, n_per_class: int = 10, seed: int = 0):
    """Write the example recordings folder (``data/samples/recordings``).

    ``n_per_class`` scans per class of each setup (panda, rig2020), in the
    collaborators' format of :func:`cracklib.pipeline.io.load_recordings`, gzipped.
    Regenerate with ``python -c "from cracklib.pipeline.datasets import
    write_sample_recordings as w; w('data/samples/recordings')"``.
    """
    from cracklib.pipeline import io
    from emulator import acquire

    recs = []
    for setup in acquire.DATASET_SETUPS:
        recs += acquire.make_dataset(setup, n_per_class=n_per_class, seed=seed)
    return io.write_recordings(folder, recs, compress=True)


# ---------------------------------------------------------------------------
# Online explorations on the emulated rig
# ---------------------------------------------------------------------------
def explore_surface(
    surface,
    tile_pose,
    *,
    detector,
    classify,
    rng=None,
    meta=None,
    threshold: float = 0.5,
    vision_method: str = "paper",
    offset_m: float = 0.015,
    noise_scale: float = 1.0,
    paper_truth=None,
):
    """Run the online loop on one emulated surface and label its scans from the geometry.

    The loop (:func:`cracklib.pipeline.online.explore_scene`) runs on the rig of
    :func:`emulator.rig.open_rig` (a fresh World, a newly mounted panda
    finger); :func:`emulator.rig.label_scans` then adds each recording's
    ground truth, its match to the true graph and what vision measured.

    Parameters
    ----------
    surface : emulator.surfaces.Surface
        The tile or board.
    tile_pose : emulator.surfaces.TilePose
        Where it lies.
    detector, classify
        As for :func:`cracklib.pipeline.online.explore_scene`.
    rng : None, int or numpy.random.Generator
        Random source of the mounting and the sensor noise.
    meta : dict, optional
        Added to every recording (exploration id, modality...).
    threshold, vision_method, offset_m
        As for :func:`cracklib.pipeline.online.explore_scene`.
    noise_scale : float
        Scale of the finger's white noise (see :func:`emulator.acquire.make_dataset`).
    paper_truth : list of dict, optional
        :func:`emulator.rig.plain_render_truth` of the surface: adds
        ``truth_paper`` (the paper's protocol) to every recording.

    Returns
    -------
    result : cracklib.pipeline.online.SceneResult
    recordings : list of Recording
        Every completed scan, labelled.
    """
    from cracklib.pipeline.online import explore_scene
    from emulator.rig import label_scans, open_rig

    with open_rig(surface, tile_pose, rng=rng, noise_scale=noise_scale) as rig:
        result = explore_scene(
            rig, detector=detector, classify=classify, threshold=threshold,
            vision_method=vision_method, offset_m=offset_m, meta=meta,
        )  # fmt: skip
        labelled = label_scans(rig, result, meta=meta, paper_truth=paper_truth)
    return result, labelled


def run_explorations(runs, *, detector, classify, rng, noise_scale: float = 1.0,
                     progress: bool = True):  # fmt: skip
    """Explore every run of :func:`emulator.rig.modality_runs`: the scans, a row per exploration.

    Returns
    -------
    recordings : list of Recording
        Every scan, labelled, with ``exploration``, ``modality`` and ``tile_id``.
    explorations : pandas.DataFrame
        Per exploration: detections, nodes, true branches (groove edges of the
        true graph) and cracks, found branches, empty crops, skipped scans,
        robot seconds.

    Notes
    -----
    Tiles (not boards) also get the paper's ground truth
    (:func:`emulator.rig.plain_render_truth`, once per tile), as
    ``truth_paper`` per scan.

    ``rng`` gives one draw, the root of every exploration's own stream
    (seeded by the root and the exploration's index), and each scan draws its
    noise from a stream keyed by its line (:class:`emulator.acquire.ScanNoise`):
    a change that adds or drops scans leaves every other scan's noise as it
    was, so two versions of the loop compare scan for scan.
    """
    import numpy as np
    import pandas as pd

    from cracklib.progress import progress_bar as tqdm
    from emulator.rig import plain_render_truth

    root = int(check_rng(rng).integers(2**63))  # one draw: each exploration its own stream
    online, rows, plain = [], [], {}
    for i, (modality, tile_id, s, p) in enumerate(
        tqdm(runs, desc="explorations", disable=not progress)
    ):
        ex = f"e{i:03d}"
        paper_truth = None
        if not tile_id.startswith("board-") and s.cracks:  # a tile: the paper's protocol
            if tile_id not in plain:
                plain[tile_id] = plain_render_truth(s, detector=detector)
            paper_truth = plain[tile_id]
        res, recs = explore_surface(
            s, p, detector=detector, classify=classify, noise_scale=noise_scale,
            rng=np.random.default_rng(np.random.SeedSequence([root, i])),
            meta={"exploration": ex, "modality": modality, "tile_id": tile_id},
            paper_truth=paper_truth,
        )  # fmt: skip
        online += recs
        rows.append({"exploration": ex, "modality": modality, "tile": tile_id,
                     "detections": len(res.boxes_px), "nodes": res.n_nodes,
                     "true branches": sum(e.is_groove for e in s.truth.edges),
                     "true cracks": len({e.crack for e in s.truth.edges if e.is_groove}),
                     "branches found": sum(c.n_branches for c in res.cracks),
                     "empty crops": sum(c.note == "empty graph" for c in res.cracks),
                     "skipped scans": sum(len(c.failures) for c in res.cracks),
                     "robot s": res.robot_time_s})  # fmt: skip
    return online, pd.DataFrame(rows)


def explorations_params(key_params: Mapping) -> dict:
    """``key_params`` plus the emulator's constants and the format tag: an exploration's key input.

    Examples
    --------
    >>> p = explorations_params({"seed": 1})
    >>> p["seed"], p["format"], sorted(p)
    (1, 'online/9', ['finger_yaml', 'format', 'seed', 'tiles_yaml'])
    """
    if not isinstance(key_params, Mapping):
        raise TypeError(f"'key_params' must be a mapping, got {type(key_params).__name__}.")
    return {**dict(key_params), **_emulator_constants(), "format": EXPLORATIONS_FORMAT}


def load_or_explore(key_params: Mapping, explore_fn: Callable, *,
                    folder: str | os.PathLike | None = None):  # fmt: skip
    """The online scans from ``data/processed/online-<key>/`` or, on a miss, explored and saved.

    Parameters
    ----------
    key_params : mapping
        Everything that changes the scans (seed, counts, detector key, the
        online classifier's parameters, noise); the emulator's constants
        (finger and tile definitions) are added here (:func:`explorations_params`).
    explore_fn : callable
        ``explore_fn() -> (recordings, explorations)``, as
        :func:`run_explorations`; called only on a cache miss.
    folder : path-like, optional
        Where the entries live (default ``data/processed/``).

    Returns
    -------
    recordings : list of Recording
    explorations : pandas.DataFrame
    folder : Path
        The cached data set (with ``explorations.parquet`` beside its table).

    Raises
    ------
    cracklib.pipeline.cache.CacheError
        The entry exists but cannot be read.
    """
    if not callable(explore_fn):
        raise TypeError(f"'explore_fn' must be callable, got {type(explore_fn).__name__}.")
    params = explorations_params(key_params)
    entry_key = cache.key(params)
    path = (paths.PROCESSED if folder is None else Path(folder)) / f"online-{entry_key}"
    got = cache.read_explorations(path, entry_key)
    if got is not None:
        return got[0], got[1], path
    recordings, explorations = explore_fn()
    cache.write_explorations(path, recordings, explorations, params=params)
    return recordings, explorations, path
