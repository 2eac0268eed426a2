"""Scores: skeleton precision / recall / F1 for the vision stage; classification.

Classification: :func:`classification_metrics` (percent, crack = positive),
:func:`recall_first_threshold` (the decision threshold, from validation data),
:func:`split_indices` (stratified 60/20/20), :func:`mean_std` (over seeds).
The geometry's mean relative errors are in :mod:`cracklib.geometry`.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping

import numpy as np

from cracklib._skeleton_metrics import skeleton_prf
from cracklib._validation import check_int, check_option, check_positive

__all__ = [
    "METRICS",
    "classification_metrics",
    "format_mean_std",
    "mean_std",
    "recall_first_threshold",
    "score_held_out",
    "score_vision",
    "skeleton_prf",
    "split_indices",
]

#: The keys of :func:`classification_metrics`, in the paper's column order.
METRICS = ("accuracy", "precision", "recall", "f1")


def score_vision(
    images: Mapping[str, tuple[np.ndarray, np.ndarray]],
    *,
    methods: Iterable[str] = ("paper", "robust"),
    n_repeats: int = 1,
    tol_px: float = 5.0,
    scale: float = 1.0,
    progress: bool = False,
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
    scale : float
        ``scale`` of the ``'learned'`` front end (the others ignore it).
    progress : bool
        Show a progress bar.

    Returns
    -------
    list of dict
        One row per (image, method): ``image``, ``method``, ``precision``,
        ``recall``, ``f1``, ``ms`` (median wall time of
        :func:`cracklib.vision.analyse`, milliseconds), ``n_branches``.

    Examples
    --------
    >>> from cracklib.io import load_real_crack
    >>> rows = score_vision({"001": load_real_crack("001")}, methods=["robust"])
    >>> sorted(rows[0])
    ['f1', 'image', 'method', 'ms', 'n_branches', 'precision', 'recall']
    """
    from cracklib.vision import METHODS, analyse

    methods = [check_option("methods", m, METHODS) for m in methods]
    n_repeats = check_int("n_repeats", n_repeats, low=1)
    tol_px = check_positive("tol_px", tol_px, allow_zero=True)
    from cracklib._progress import progress_bar as tqdm

    rows = []
    jobs = [(i, m) for i in images for m in methods]
    for image_id, method in tqdm(jobs, desc="vision", disable=not progress):
        image, truth = images[image_id]
        times = []
        for _ in range(n_repeats):
            t0 = time.perf_counter()
            graph = analyse(image, method=method, scale=scale if method == "learned" else 1.0)
            times.append(time.perf_counter() - t0)
        p, r, f = skeleton_prf(graph.skeleton, truth, tol_px=tol_px)
        rows.append(
            {
                "image": image_id,
                "method": method,
                "precision": p,
                "recall": r,
                "f1": f,
                "ms": 1000.0 * float(np.median(times)),
                "n_branches": graph.n_branches,
            }
        )
    return rows


# ---------------------------------------------------------------------------
# Classification
# ---------------------------------------------------------------------------
def _binary(name: str, values) -> np.ndarray:
    """0/1 labels (crack = 1) from 'crack'/'no_crack', booleans or 0/1."""
    arr = np.asarray(values)
    if arr.ndim != 1:
        raise ValueError(f"{name!r} must be 1D, got shape {arr.shape}.")
    if arr.dtype.kind in "OUS":
        allowed = ("crack", "no_crack")
        for v in set(arr.tolist()):
            check_option(name, v, allowed)
        return (arr == "crack").astype(np.int64)
    if arr.dtype.kind not in "biuf" or not np.all(np.isin(arr, (0, 1))):
        raise ValueError(f"{name!r} must hold 0/1, booleans or 'crack'/'no_crack'.")
    return arr.astype(np.int64)


def _proba(name: str, values, n: int) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{name!r} must have shape ({n},) like the labels, got {arr.shape}.")
    if not np.all(np.isfinite(arr)) or np.any((arr < 0) | (arr > 1)):
        raise ValueError(f"{name!r} must hold probabilities in [0, 1].")
    return arr


def classification_metrics(y_true, proba, *, threshold: float = 0.5) -> dict:
    """Accuracy, precision, recall and F1 of crack detection, in percent.

    Parameters
    ----------
    y_true : (N,) array_like
        True labels: 1 / True / ``'crack'`` is the positive class.
    proba : (N,) array_like of float
        P(crack) of each sample (``predict_proba`` of :mod:`cracklib.models`),
        or hard 0/1 predictions.
    threshold : float
        A sample is predicted a crack when ``proba >= threshold``.

    Returns
    -------
    dict
        ``accuracy``, ``precision``, ``recall``, ``f1`` as percentages
        (0-100, as the paper's tables), without warnings in degenerate cases.
        Where the samples hold no true crack (a group of painted cracks),
        recall is undefined (NaN); so are precision and F1 when nothing is
        predicted a crack either (no false alarm: accuracy 100). Precision is
        0 when cracks exist and none is predicted (nothing found); F1 is
        ``2 TP / (2 TP + FP + FN)``, 0 when no true positive. Computed with
        scikit-learn's ``accuracy_score``, ``precision_score``, ``recall_score``
        and ``f1_score`` (``zero_division`` for the cases above).

    References
    ----------
    Palermo et al., tables "tb:offline_true" and the online results:
    accuracy, precision, recall and F1 score, in percent.

    Examples
    --------
    >>> m = classification_metrics([1, 1, 0, 0], [0.9, 0.2, 0.6, 0.1])
    >>> [round(m[k], 2) for k in METRICS]
    [50.0, 50.0, 50.0, 50.0]
    >>> classification_metrics([1, 0], [0.1, 0.2])["precision"]  # nothing predicted
    0.0
    >>> classification_metrics([0, 0], [0.1, 0.2])  # no crack, no false alarm
    {'accuracy': 100.0, 'precision': nan, 'recall': nan, 'f1': nan}
    """
    y = _binary("y_true", y_true)
    if y.size == 0:
        raise ValueError("'y_true' is empty.")
    p = _proba("proba", proba, y.size)
    threshold = check_positive("threshold", threshold, allow_zero=True)
    return _metrics(y, p >= threshold)


def _metrics(y: np.ndarray, pred: np.ndarray) -> dict:
    """scikit-learn's scores of 0/1 labels ``y`` and bool predictions ``pred``, in percent.

    ``zero_division`` gives the degenerate cases of :func:`classification_metrics`:
    recall NaN without a true crack; precision NaN without a true or a predicted crack,
    0 with cracks and none predicted; F1 NaN when neither, 0 without a true positive.
    With a true positive, F1 is the harmonic mean ``2 P R / (P + R)`` of the two
    scores: the arithmetic the results files were written with (scikit-learn's
    ``2 TP / (2 TP + FP + FN)``, the same number, can differ from it in the last bit).
    """
    from sklearn.metrics import accuracy_score, f1_score, precision_score, recall_score

    pred = pred.astype(np.int64)
    undefined = float("nan")
    no_crack = not y.any()
    accuracy = accuracy_score(y, pred)
    precision = precision_score(y, pred, zero_division=undefined if no_crack else 0.0)
    recall = recall_score(y, pred, zero_division=undefined)
    if precision > 0 and recall > 0:  # a true positive
        f1 = 2 * precision * recall / (precision + recall)
    else:
        f1 = f1_score(y, pred, zero_division=undefined)
    return {
        "accuracy": 100.0 * float(accuracy),
        "precision": 100.0 * float(precision),
        "recall": 100.0 * float(recall),
        "f1": 100.0 * float(f1),
    }


def recall_first_threshold(y_val, proba_val, *, min_recall: float = 0.95) -> float:
    """The highest decision threshold whose validation recall reaches ``min_recall``.

    A missed crack weighs more than a false alarm (it grows unseen), so the
    threshold is lowered from the top until at least ``min_recall`` of the
    validation cracks score at or above it; among such thresholds the
    highest keeps the most precision. Choose it on validation data only,
    then apply it to the test data.

    Parameters
    ----------
    y_val : (N,) array_like
        Validation labels (crack = 1).
    proba_val : (N,) array_like of float
        Validation P(crack).
    min_recall : float
        Recall target, fraction in (0, 1].

    Returns
    -------
    float
        The ``ceil(min_recall * n_cracks)``-th highest P(crack) among the
        validation cracks. Without any validation crack there is nothing to
        tune, and the default 0.5 is returned.

    Examples
    --------
    >>> y = [1, 1, 1, 1, 0, 0]
    >>> p = [0.9, 0.8, 0.4, 0.3, 0.35, 0.1]
    >>> recall_first_threshold(y, p, min_recall=0.75)  # 3 of 4 cracks
    0.4
    >>> recall_first_threshold(y, p, min_recall=1.0)
    0.3
    >>> recall_first_threshold([0, 0], [0.2, 0.7])  # no crack: the default
    0.5
    """
    y = _binary("y_val", y_val)
    p = _proba("proba_val", proba_val, y.size)
    min_recall = check_positive("min_recall", min_recall)
    if min_recall > 1:
        raise ValueError(f"'min_recall' must be a fraction in (0, 1], got {min_recall!r}.")
    pos = np.sort(p[y == 1])[::-1]
    if pos.size == 0:
        return 0.5
    k = int(np.ceil(min_recall * pos.size - 1e-9))
    return float(pos[max(k, 1) - 1])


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
    from cracklib._validation import check_rng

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
) -> dict:
    """Skeleton scores of held-out image sets: per source, and pooled over the crop sets.

    Parameters
    ----------
    sets : mapping of str to iterable of dict
        Source name -> its images, dicts with ``name``, ``photo``, ``grey``
        and ``mask`` (e.g. :func:`cracklib.segmenter.held_out` of
        :func:`cracklib.segmenter.load_folder`), scored in this order.
    methods : iterable of {'paper', 'robust', 'learned'}
        Front ends to score.
    tol_px : mapping of str to float, optional
        Matching tolerance of a source, pixels (:func:`skeleton_prf`).
    default_tol_px : float
        Tolerance of the sources not in ``tol_px``, pixels.
    photographs : iterable of str
        Sources of whole photographs; every other source is a crop set, and
        the crop sets are also scored together (``crops_pooled``).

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
    >>> from cracklib.io import load_real_crack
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

    from cracklib.vision import METHODS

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
