"""Evaluation helpers of the pipeline: vision scores, splits, summaries.

Scoring (and timing) the vision front ends on photographs, seeded splits,
mean +- std summaries.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping

import numpy as np

from cracklib.check import check_int, check_option, check_positive
from cracklib.metrics import mask_width_px, skeleton_prf

__all__ = [
    "score_vision",
    "split_indices",
    "mean_std",
    "format_mean_std",
    "score_held_out",
    "score_leave_one_out",
    "score_folds",
    "f1_by_width",
]


def score_vision(
    images: Mapping[str, tuple[np.ndarray, np.ndarray]],
    *,
    methods: Iterable[str] = ("paper", "robust"),
    n_repeats: int = 1,
    tol_px: float = 5.0,
    tol_width_fraction: float = 0.0,
    scale: float = 1.0,
    progress: bool = False,
    graphs: dict | None = None,
) -> list[dict]:
    """Skeleton F1 and time per image of each vision front end.

    Parameters
    ----------
    images : mapping of str to (image, true_mask)
        Image id -> ((M, N, 3) or (M, N) image, (M, N) bool ground-truth mask).
    methods : iterable of {'paper', 'robust', 'learned'}
        Front ends to score.
    n_repeats : int
        Timing repeats per image; the median is reported.
    tol_px : float
        Matching tolerance of :func:`skeleton_prf`, pixels.
    tol_width_fraction : float
        Where > 0, an image's tolerance is the larger of ``tol_px`` and this fraction of
        its true crack's width (:func:`cracklib.metrics.mask_width_px`): 0.5 accepts a
        centre line anywhere inside the drawn crack, which a fixed tolerance does not for
        cracks wider than twice it (README, *Where CRACK500's figure stops*).
    scale : float
        ``scale`` of the ``'learned'`` front end (the others ignore it).
    progress : bool
        Show a progress bar.
    graphs : dict, optional
        Graphs to reuse, filled as they are analysed: pass one dict to two calls on the
        same images (another tolerance) and the second scores the first's graphs instead
        of analysing every image again (its ``ms`` are the first call's). A graph is reused
        only for the same image array (``is``), front end and ``scale``, and for
        ``'learned'`` the same weights file (path and modification time) and thresholds.

    Returns
    -------
    list of dict
        One row per (image, method): ``image``, ``method``, ``precision``,
        ``recall``, ``f1``, ``ms`` (median wall time of
        :func:`cracklib.vision.analyse`, milliseconds), ``n_branches``.

    Examples
    --------
    >>> from cracklib.pipeline.io import load_real_crack
    >>> images = {"001": load_real_crack("001")}
    >>> cache = {}
    >>> rows = score_vision(images, methods=["robust"], graphs=cache)
    >>> sorted(rows[0])
    ['f1', 'image', 'method', 'ms', 'n_branches', 'precision', 'recall']
    >>> wide = score_vision(images, methods=["robust"], tol_px=8.0, graphs=cache)  # no re-analysis
    >>> wide[0]["ms"] == rows[0]["ms"], wide[0]["f1"] >= rows[0]["f1"]
    (True, True)
    """
    from cracklib.vision.graph import METHODS, analyse

    methods = [check_option("methods", m, METHODS) for m in methods]
    n_repeats = check_int("n_repeats", n_repeats, low=1)
    tol_px = check_positive("tol_px", tol_px, allow_zero=True)
    tol_width_fraction = check_positive("tol_width_fraction", tol_width_fraction, allow_zero=True)
    from cracklib.progress import progress_bar as tqdm

    if graphs is not None and not isinstance(graphs, dict):
        raise TypeError(f"'graphs' must be a dict (or None), got {type(graphs).__name__}.")
    rows, widths = [], {}
    jobs = [(i, m) for i in images for m in methods]
    for image_id, method in tqdm(jobs, desc="vision", disable=not progress):
        image, truth = images[image_id]
        own_scale = scale if method == "learned" else 1.0
        if graphs is not None:  # the key stats the weights file: only where there is a cache
            key = (image_id, method, own_scale, _front_end_state(method))
        cached = graphs.get(key) if graphs is not None else None
        if cached is not None and cached[0] is image:
            _, graph, ms = cached
        else:
            times = []
            for _ in range(n_repeats):
                t0 = time.perf_counter()
                graph = analyse(image, method=method, scale=own_scale)
                times.append(time.perf_counter() - t0)
            ms = 1000.0 * float(np.median(times))
            if graphs is not None:
                graphs[key] = (image, graph, ms)
        tol = tol_px
        if tol_width_fraction > 0:
            if image_id not in widths:  # once per image, not per front end
                widths[image_id] = mask_width_px(truth)
            if np.isfinite(widths[image_id]):
                tol = max(tol, tol_width_fraction * widths[image_id])
        p, r, f = skeleton_prf(graph.skeleton, truth, tol_px=tol)
        rows.append(
            {
                "image": image_id,
                "method": method,
                "precision": p,
                "recall": r,
                "f1": f,
                "ms": ms,
                "n_branches": graph.n_branches,
            }
        )
    return rows


def _mean_scores(rows) -> dict:
    """Means of ``precision``, ``recall`` and ``f1`` over score rows (NaN where there are none)."""
    return {k: float(np.mean([x[k] for x in rows])) if rows else float("nan")
            for k in ("precision", "recall", "f1")}  # fmt: skip


def _front_end_state(method: str) -> tuple:
    """What a front end's graph depends on besides the image and scale (:func:`score_vision`)."""
    if method != "learned":
        return ()
    from cracklib.vision import segmenter

    path = segmenter.weights_path()
    version = path.stat().st_mtime_ns if path.exists() else None  # a file retrained in place
    return (str(path.resolve()), version, segmenter.LOW_THRESHOLD, segmenter.THRESHOLD)


def split_indices(y, *, fractions=(0.6, 0.2, 0.2), seed) -> tuple:
    """Stratified train / validation / test indices.

    Parameters
    ----------
    y : (N,) array_like
        Labels (any hashable values); each class is split in the same
        proportions.
    fractions : (3,) tuple of float
        Train, validation and test shares, summing to 1 (the paper: 60/20/20);
        validation or test may be 0.
    seed : int or numpy.random.Generator
        Shuffles each class.

    Returns
    -------
    train, val, test : ndarray of int
        Disjoint, sorted, together every index once. Per class, the counts
        are rounded by largest remainder (the training share first on ties).

    Examples
    --------
    >>> tr, va, te = split_indices([0] * 5 + [1] * 5, seed=0)
    >>> len(tr), len(va), len(te)
    (6, 2, 2)
    """
    from cracklib.check import check_rng

    labels = np.asarray(y)
    if labels.ndim != 1 or labels.size == 0:
        raise ValueError(f"'y' must be a non-empty 1D array, got shape {labels.shape}.")
    fr = np.asarray(fractions, dtype=float)
    if fr.shape != (3,) or np.any(fr < 0) or not np.isclose(fr.sum(), 1.0) or fr[0] <= 0:
        raise ValueError(
            f"'fractions' must be 3 non-negative shares summing to 1 with a positive "
            f"training share, got {tuple(fractions)}."
        )
    rng = check_rng(seed)
    parts = ([], [], [])
    for cls in sorted(set(labels.tolist()), key=str):
        idx = np.flatnonzero(labels == cls)
        idx = idx[rng.permutation(idx.size)]
        exact = fr * idx.size
        counts = np.floor(exact).astype(int)
        order = np.argsort(-(exact - counts), kind="stable")
        counts[order[: idx.size - counts.sum()]] += 1
        bounds = np.cumsum(counts)[:-1]
        for part, chunk in zip(parts, np.split(idx, bounds), strict=True):
            part.append(chunk)
    return tuple(np.sort(np.concatenate(p)).astype(np.int64) for p in parts)


def mean_std(rows: Iterable[Mapping], *, keys=None, ddof: int = 0) -> dict:
    """Mean and standard deviation of each metric over rows (e.g. seeds).

    Parameters
    ----------
    rows : iterable of mapping
        One mapping of numbers per run (:func:`classification_metrics`).
    keys : iterable of str, optional
        Metrics to summarise; default every numeric key of the first row.
    ddof : int
        Delta degrees of freedom of the std (0: population, numpy's default).

    Returns
    -------
    dict
        ``key -> {'mean': float, 'std': float, 'n': int}``.

    Examples
    --------
    >>> s = mean_std([{"f1": 80.0}, {"f1": 90.0}])
    >>> s["f1"]
    {'mean': 85.0, 'std': 5.0, 'n': 2}
    >>> format_mean_std(s["f1"])
    '85.00 ± 5.00'
    """
    rows = list(rows)
    if not rows:
        raise ValueError("'rows' must hold at least one row, got none.")
    if keys is None:
        keys = [k for k, v in rows[0].items() if isinstance(v, int | float | np.number)]
    out = {}
    for k in keys:
        try:
            vals = np.array([float(r[k]) for r in rows])
        except KeyError:
            raise ValueError(f"every row must hold {k!r}.") from None
        std = float(np.std(vals, ddof=ddof)) if vals.size > ddof else float("nan")
        out[k] = {"mean": float(np.mean(vals)), "std": std, "n": int(vals.size)}
    return out


def format_mean_std(summary: Mapping, *, digits: int = 2) -> str:
    """``'mean ± std'`` of one entry of :func:`mean_std`, as the paper's tables.

    Examples
    --------
    >>> format_mean_std({"mean": 88.564, "std": 0.831})
    '88.56 ± 0.83'
    """
    return f"{summary['mean']:.{digits}f} ± {summary['std']:.{digits}f}"


def score_held_out(
    sets: Mapping[str, Iterable[Mapping]],
    *,
    methods: Iterable[str] = ("paper", "robust", "learned"),
    tol_px: Mapping[str, float] | None = None,
    default_tol_px: float = 3.0,
    photographs: Iterable[str] = ("CrackForest",),
    tol_width_fraction: float = 0.0,
    graphs: dict | None = None,
) -> dict:
    """Skeleton scores of held-out image sets: per source, and pooled over the crop sets.

    Parameters
    ----------
    sets : mapping of str to iterable of dict
        Source name -> its images, dicts with ``name``, ``photo``, ``grey``
        and ``mask`` (e.g. :func:`cracklib.vision.segmenter.held_out` of
        :func:`cracklib.pipeline.training.load_folder`), scored in this order.
    methods : iterable of {'paper', 'robust', 'learned'}
        Front ends to score.
    tol_px : mapping of str to float, optional
        Matching tolerance of a source, pixels (:func:`skeleton_prf`).
    default_tol_px : float
        Tolerance of the sources not in ``tol_px``, pixels.
    photographs : iterable of str
        Sources of whole photographs; every other source is a crop set, and
        the crop sets are also scored together (``crops_pooled``).
    tol_width_fraction : float
        As in :func:`score_vision` (0: the fixed tolerances alone).
    graphs : dict, optional
        As in :func:`score_vision` (one entry per source): a second call with the same
        dict scores the first's graphs at another tolerance.

    Returns
    -------
    dict
        ``rows``: :func:`score_vision`'s rows with ``source`` added;
        ``per_source``: ``{source: {method: {'precision', 'recall', 'f1'}}}``,
        the means over the source's images (sources sorted by name);
        ``crops_pooled``: ``{method: {'precision', 'recall', 'f1'}}``, the
        means over every image of the crop sets together (``{}`` without
        any); ``counts``: ``{source: {'images': n, 'photos': n}}``.

    Examples
    --------
    >>> from cracklib.pipeline.io import load_real_crack
    >>> grey, mask = load_real_crack("001")
    >>> crop = {"name": "c", "photo": "c", "grey": grey[100:200, 100:300],
    ...         "mask": mask[100:200, 100:300]}
    >>> full = {"name": "001", "photo": "001", "grey": grey, "mask": mask}
    >>> s = score_held_out({"CrackForest": [full], "crops": [crop]}, methods=["robust"],
    ...                    tol_px={"CrackForest": 5.0})
    >>> sorted(s["per_source"]), sorted(s["crops_pooled"]["robust"])
    (['CrackForest', 'crops'], ['f1', 'precision', 'recall'])
    >>> s["crops_pooled"] == s["per_source"]["crops"], s["counts"]["crops"]
    (True, {'images': 1, 'photos': 1})
    """
    import pandas as pd

    from cracklib.vision.graph import METHODS

    methods = [check_option("methods", m, METHODS) for m in methods]
    tol_px = dict(tol_px or {})
    photographs = set(photographs)
    sets = {source: list(images) for source, images in sets.items()}
    rows, counts = [], {}
    for source, images in sets.items():
        scored = score_vision(
            {r["name"]: (r["grey"], r["mask"]) for r in images},
            methods=methods,
            tol_px=tol_px.get(source, default_tol_px),
            tol_width_fraction=tol_width_fraction,
            graphs=None if graphs is None else graphs.setdefault(source, {}),
        )
        for x in scored:
            x["source"] = source
        rows += scored
        counts[source] = {"images": len(images), "photos": len({r["photo"] for r in images})}
    keys = ["precision", "recall", "f1"]
    table = pd.DataFrame(rows, columns=["image", "method", *keys, "ms", "n_branches", "source"])

    def means(frame, by) -> dict:
        out = {}
        for key, row in frame.groupby(by)[keys].mean().iterrows():
            *outer, method = key if isinstance(key, tuple) else (key,)
            target = out.setdefault(outer[0], {}) if outer else out
            target[method] = {k: float(row[k]) for k in keys}
        return out

    crops = table[~table["source"].isin(photographs)]
    return {
        "rows": rows,
        "per_source": means(table, ["source", "method"]),
        "crops_pooled": means(crops, "method") if len(crops) else {},
        "counts": counts,
    }


def score_leave_one_out(
    sets: Mapping[str, Iterable[Mapping]],
    *,
    weights_dir=None,
    tol_px: Mapping[str, float] | None = None,
    default_tol_px: float = 3.0,
    photographs: Iterable[str] = ("CrackForest",),
    tol_width_fraction: float = 0.0,
    graphs: dict | None = None,
) -> dict:
    """The learned front end on data sets it never saw, each scored by weights trained without it.

    A collaborator's camera is a data set the segmenter never saw, not a photograph of a
    data set it trained on. For each source of ``sets`` with a ``without-<source>.pt`` in
    ``weights_dir`` (``make segmenter-lodo``), every one of its images is scored with those
    weights (:func:`score_vision`, ``method="learned"``).

    Parameters
    ----------
    sets : mapping of str to iterable of dict
        Source name -> all its images (:func:`cracklib.pipeline.training.load_folder`).
    weights_dir : path, optional
        Folder of the leave-one-out weights (default
        :data:`cracklib.vision.segmenter.LODO_WEIGHTS`).
    tol_px, default_tol_px, photographs, tol_width_fraction, graphs
        As in :func:`score_held_out`.

    Returns
    -------
    dict
        ``per_source``: ``{source: {'precision', 'recall', 'f1', 'images', 'photos',
        'weights'}}`` for the sources with weights (sorted by name); ``crops_mean``: the
        mean F1 over the crop sources' images together (NaN without any); ``missing``:
        the sources without weights.

    Examples
    --------
    >>> s = score_leave_one_out({"CrackForest": []}, weights_dir="no-such-folder")
    >>> s["per_source"], s["missing"]
    ({}, ['CrackForest'])
    """
    from pathlib import Path

    from cracklib.vision import segmenter

    folder = Path(weights_dir) if weights_dir is not None else segmenter.LODO_WEIGHTS
    tol_px = dict(tol_px or {})
    photographs = set(photographs)
    per_source, missing, crop_f1 = {}, [], []
    for source in sorted(sets):
        images = list(sets[source])
        weights = folder / f"without-{source}.pt"
        if not weights.exists():
            missing.append(source)
            continue
        seen = set(segmenter.read_meta(weights).get("train_photos", {}))
        if source in seen:
            raise ValueError(f"{weights} was trained on {source!r}: not a leave-one-out model.")
        with segmenter.use_weights(weights):
            rows = score_vision(
                {r["name"]: (r["grey"], r["mask"]) for r in images},
                methods=["learned"],
                tol_px=tol_px.get(source, default_tol_px),
                tol_width_fraction=tol_width_fraction,
                graphs=None if graphs is None else graphs.setdefault(source, {}),
            )
        scores = _mean_scores(rows)
        photos = len({r["photo"] for r in images})
        per_source[source] = {**scores, "images": len(images), "photos": photos,
                              "weights": weights.name}  # fmt: skip
        if source not in photographs:
            crop_f1 += [x["f1"] for x in rows]
    return {
        "per_source": per_source,
        "crops_mean": float(np.mean(crop_f1)) if crop_f1 else float("nan"),
        "missing": missing,
    }


def score_folds(
    sets: Mapping[str, Iterable[Mapping]],
    weights: Iterable,
    *,
    tol_px: Mapping[str, float] | None = None,
    default_tol_px: float = 3.0,
    photographs: Iterable[str] = ("CrackForest",),
    tol_width_fraction: float = 0.0,
    graphs: dict | None = None,
) -> dict:
    """Cross-validation by photograph: every photograph scored by the fold that held it out.

    The shipped weights hold out one block of each data set's photographs
    (:func:`cracklib.vision.segmenter.split_by_photo`, ``fold=0``); on 3 CrackForest
    photographs that is a thin figure. ``make segmenter-folds`` trains the other blocks'
    weights (``fold=1..3``): with the shipped file, each photograph is held out once, and its
    images are scored (``method="learned"``) by the weights that never trained on it.

    Parameters
    ----------
    sets : mapping of str to iterable of dict
        Source name -> all its images (:func:`cracklib.pipeline.training.load_folder`).
    weights : iterable of path
        The folds' weights files; each scores the rows it holds out
        (:func:`cracklib.vision.segmenter.held_out`). Two files that hold out one photograph
        are refused (not folds of one split).
    tol_px, default_tol_px, photographs, tol_width_fraction, graphs
        As in :func:`score_held_out` (a ``graphs`` dict filled by :func:`score_held_out` with
        the shipped weights on their held-out rows serves fold 0 without analysing again).

    Returns
    -------
    dict
        ``per_source``: ``{source: {'precision', 'recall', 'f1', 'images', 'photos'}}``,
        means over the source's scored images (sorted by name); ``per_fold``: one dict a
        weights file, ``weights`` (its name) and ``{source: f1}`` of the rows it held out;
        ``crops_mean``: the mean F1 over the crop sources' scored images (NaN without any);
        ``unscored``: ``{source: photographs no file held out}`` (empty when the folds cover
        every photograph); ``rows``: :func:`score_held_out`'s rows, ``weights`` added.

    Examples
    --------
    >>> score_folds({"CrackForest": []}, [])
    Traceback (most recent call last):
    ...
    ValueError: 'weights' is empty: give the folds' weights files (make segmenter-folds).
    """
    from pathlib import Path

    from cracklib.vision import segmenter

    files = [Path(w) for w in weights]
    if not files:
        raise ValueError(
            "'weights' is empty: give the folds' weights files (make segmenter-folds)."
        )
    sets = {source: list(images) for source, images in sets.items()}
    photographs = set(photographs)
    held_by, rows, per_fold = {}, [], []
    for i, path in enumerate(files):
        held = {source: segmenter.held_out(images, path) for source, images in sets.items()}
        for source, images in held.items():
            for r in images:
                other = held_by.setdefault((source, r["photo"]), i)
                if other != i:
                    raise ValueError(
                        f"photograph {source}/{r['photo']} is held out by both {files[other]} and "
                        f"{path}: not folds of one split."
                    )
        held = {source: images for source, images in held.items() if images}
        with segmenter.use_weights(path):
            scored = score_held_out(
                held, methods=["learned"], tol_px=tol_px, default_tol_px=default_tol_px,
                photographs=photographs, tol_width_fraction=tol_width_fraction, graphs=graphs,
            )  # fmt: skip
        for x in scored["rows"]:
            x["weights"] = path.name
        rows += scored["rows"]
        f1 = {source: v["learned"]["f1"] for source, v in scored["per_source"].items()}
        per_fold.append({"weights": path.name, **f1})
    per_source = {}
    for source in sorted(sets):
        mine = [x for x in rows if x["source"] == source]
        if mine:
            photos = sum(1 for s, _ in held_by if s == source)
            per_source[source] = {**_mean_scores(mine), "images": len(mine), "photos": photos}
    unscored = {}
    for source, images in sets.items():
        left = sorted({r["photo"] for r in images} - {p for s, p in held_by if s == source})
        if left:
            unscored[source] = left
    crop_f1 = [x["f1"] for x in rows if x["source"] not in photographs]
    return {
        "per_source": per_source,
        "per_fold": per_fold,
        "crops_mean": float(np.mean(crop_f1)) if crop_f1 else float("nan"),
        "unscored": unscored,
        "rows": rows,
    }


def f1_by_width(
    scores: Mapping, sets: Mapping[str, Iterable[Mapping]], *, method: str = "learned",
    edges_px: Iterable[float] = (10.0, 20.0, 30.0),
) -> list[dict]:  # fmt: skip
    """Skeleton scores by the true crack's width: which cracks a front end misses.

    A skeleton score's tolerance is a fixed number of pixels, so the same centre-line
    error is a small share of a wide crack and a large one of a hairline; and a wide
    crack's centre line is only as sure as its hand-drawn outline. Each image's score
    (``scores["rows"]``, from :func:`score_held_out`) is filed under its true mask's
    width (:func:`cracklib.metrics.mask_width_px`) in the bands that ``edges_px`` cut;
    an image whose mask is empty has no width and is in no band.

    Parameters
    ----------
    scores : dict
        :func:`score_held_out`'s result.
    sets : mapping of str to iterable of dict
        The same images (``name`` and ``mask`` are read).
    method : {'paper', 'robust', 'learned'}
        Front end whose rows are filed.
    edges_px : iterable of float
        Increasing band edges, pixels: bands ``[0, e0)``, ``[e0, e1)``, ..., ``[e_last, inf)``.

    Returns
    -------
    list of dict
        One per (source, band) with images in it, in the sources' order then by width:
        ``source``, ``band`` (e.g. ``'10-20 px'``), ``images``, ``width_px`` (their median
        width), ``precision``, ``recall``, ``f1`` (means over the band's images).

    Examples
    --------
    >>> import numpy as np
    >>> def bar(name, w):
    ...     m = np.zeros((60, 90), bool); m[20:20 + w, 5:85] = True
    ...     return {"name": name, "photo": name, "grey": np.where(m, 60, 150).astype(np.uint8),
    ...             "mask": m}
    >>> sets = {"bars": [bar("thin", 3), bar("wide", 25)]}
    >>> s = score_held_out(sets, methods=["robust"])
    >>> [(r["band"], r["images"]) for r in f1_by_width(s, sets, method="robust")]
    [('0-10 px', 1), ('20-30 px', 1)]
    """
    from cracklib.vision.graph import METHODS

    method = check_option("method", method, METHODS)
    edges = [float(e) for e in edges_px]
    valid = all(np.isfinite(e) and e > 0 for e in edges) and edges == sorted(set(edges))
    if not edges or not valid:
        raise ValueError(f"'edges_px' must be increasing positive numbers, got {edges}.")
    bounds = [0.0, *edges, float("inf")]
    labels = [f"{lo:g}-{hi:g} px" if np.isfinite(hi) else f">= {lo:g} px"
              for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]  # fmt: skip
    out = []
    for source, images in sets.items():
        width = {r["name"]: mask_width_px(r["mask"]) for r in images}
        rows = [x for x in scores["rows"] if x["source"] == source and x["method"] == method]
        unknown = sorted({x["image"] for x in rows} - set(width))
        if unknown:
            raise ValueError(f"'sets'[{source!r}] lacks the scored images {unknown[:3]}.")
        band = {x["image"]: int(np.searchsorted(edges, width[x["image"]], side="right"))
                for x in rows if np.isfinite(width[x["image"]])}  # fmt: skip
        for k, label in enumerate(labels):
            sel = [x for x in rows if band.get(x["image"]) == k]
            if not sel:
                continue
            out.append({
                "source": source, "band": label, "images": len(sel),
                "width_px": float(np.median([width[x["image"]] for x in sel])),
                **_mean_scores(sel),
            })  # fmt: skip
    return out
