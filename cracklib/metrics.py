"""Scores: classification, skeleton, detection and geometry errors.

Classification metrics (scikit-learn), skeleton precision / recall / F1,
detection AP, the geometry's mean relative errors, and the one-to-one
matching of measured crack branches to the true ones they trace
(:func:`match_branches`, implemented in ``cracklib._matching``).

Everything here compares a measurement with a ground truth; nothing reads
files or trains.
"""

from __future__ import annotations

import math

import numpy as np
from skimage.morphology import skeletonize

from cracklib._matching import BranchMatch, match_branches
from cracklib._ndimage import edt
from cracklib.check import (
    check_option,
    check_positive,
)

__all__ = [
    "BranchMatch",
    "match_branches",
    "skeleton_prf",
    "mask_width_px",
    "METRICS",
    "classification_metrics",
    "recall_first_threshold",
    "box_iou",
    "average_precision",
    "orientation_error_rad",
    "ORIENTATION_DEFINITIONS",
    "orientation_relative_error",
    "mean_relative_error",
    "branch_count_errors",
    "branch_count_per_crack",
    "WIDTH_LABELS",
    "geometry_mre",
    "mre_by_classifier",
    "two_sample_test",
]


def _within(points: np.ndarray, reference: np.ndarray, tol_px: float) -> int:
    """Count ``True`` pixels of ``points`` within ``tol_px`` of ``reference``."""
    # distance from every pixel to the nearest True pixel of ``reference``
    dist = edt(~reference)
    return int(np.count_nonzero(dist[points] <= tol_px))


def skeleton_prf(
    pred_skeleton: np.ndarray,
    true_mask: np.ndarray,
    *,
    tol_px: float = 5.0,
) -> tuple[float, float, float]:
    """Precision, recall and F1 of a predicted skeleton against a true mask.

    The ground-truth skeleton is ``skimage.morphology.skeletonize(true_mask)``.
    Precision is the share of predicted skeleton pixels lying within
    ``tol_px`` (Euclidean distance) of the ground-truth skeleton; recall is
    the share of ground-truth skeleton pixels lying within ``tol_px`` of the
    predicted skeleton; F1 is their harmonic mean.

    Parameters
    ----------
    pred_skeleton : ndarray of bool, shape (M, N)
        Predicted one-pixel-wide crack centre lines.  Any array that is
        truthy where a crack is predicted is accepted; it is not skeletonized
        again.
    true_mask : ndarray of bool, shape (M, N)
        Ground-truth crack mask (may be several pixels wide).
    tol_px : float, default 5.0
        Matching tolerance in pixels (inclusive), must be >= 0.

    Returns
    -------
    precision : float
        In [0, 1].
    recall : float
        In [0, 1].
    f1 : float
        In [0, 1].

    Notes
    -----
    Empty cases: if both the prediction and the ground-truth skeleton are
    empty the result is ``(1.0, 1.0, 1.0)`` (nothing to find, nothing
    wrongly found).  If exactly one side is empty the undefined ratio is
    set to 0 (the ``zero_division=0`` convention), so the result is
    ``(0.0, 0.0, 0.0)``.

    Examples
    --------
    >>> import numpy as np
    >>> truth = np.zeros((20, 20), bool)
    >>> truth[9:12, 2:18] = True            # a 3-px-wide horizontal crack
    >>> pred = np.zeros((20, 20), bool)
    >>> pred[12, 2:18] = True               # centre line 2 px too low
    >>> skeleton_prf(pred, truth, tol_px=3.0)
    (1.0, 1.0, 1.0)
    >>> pred[2, 2:18] = True                # plus a spurious line far away
    >>> p, r, f = skeleton_prf(pred, truth, tol_px=3.0)
    >>> round(p, 2), round(r, 2), round(f, 3)
    (0.5, 1.0, 0.667)
    >>> skeleton_prf(np.zeros((5, 5), bool), np.zeros((5, 5), bool))
    (1.0, 1.0, 1.0)
    >>> skeleton_prf(np.zeros((20, 20), bool), truth)
    (0.0, 0.0, 0.0)
    """
    pred = np.asarray(pred_skeleton).astype(bool, copy=False)
    truth = np.asarray(true_mask).astype(bool, copy=False)
    if pred.ndim != 2 or pred.shape != truth.shape:
        raise ValueError(
            "'pred_skeleton' and 'true_mask' must be 2-D arrays of the same "
            f"shape, got {pred.shape} and {truth.shape}."
        )
    tol_px = float(tol_px)
    if not np.isfinite(tol_px) or tol_px < 0:
        raise ValueError(f"'tol_px' must be a finite number >= 0, got {tol_px}.")

    true_skel = skeletonize(truth)
    n_pred = int(np.count_nonzero(pred))
    n_true = int(np.count_nonzero(true_skel))
    if n_pred == 0 and n_true == 0:
        return 1.0, 1.0, 1.0
    if n_pred == 0 or n_true == 0:
        return 0.0, 0.0, 0.0

    precision = _within(pred, true_skel, tol_px) / n_pred
    recall = _within(true_skel, pred, tol_px) / n_true
    denom = precision + recall
    f1 = 2.0 * precision * recall / denom if denom > 0 else 0.0
    return float(precision), float(recall), float(f1)


def mask_width_px(true_mask: np.ndarray) -> float:
    """Width of a mask's cracks at their centre line, pixels (the median along it).

    The centre line is :func:`skeleton_prf`'s ground-truth skeleton (``skimage``'s); a
    skeleton pixel ``d`` from the nearest pixel outside the mask lies on a crack ``2 d - 1``
    pixels wide (odd widths exactly, even ones a pixel narrow). This is the width that a
    prediction's centre line must be found within ``tol_px`` of: a 3 px tolerance is a third
    of a 9 px crack's width and a tenth of a 30 px one's. NaN for an empty mask.

    Examples
    --------
    >>> import numpy as np
    >>> bar = np.zeros((40, 60), bool)
    >>> bar[15:22, 5:55] = True  # 7 px wide
    >>> mask_width_px(bar)
    7.0
    >>> mask_width_px(np.zeros((5, 5), bool))
    nan
    """
    mask = np.asarray(true_mask)
    if mask.ndim != 2:
        raise ValueError(f"'true_mask' must be a 2-D array, got shape {mask.shape}.")
    mask = mask.astype(bool, copy=False)
    skel = skeletonize(mask)
    if not skel.any():
        return float("nan")
    return float(np.median(2.0 * edt(mask)[skel] - 1.0))


#: The keys of :func:`classification_metrics`, in the paper's column order.
METRICS = ("accuracy", "precision", "recall", "f1")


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
        P(crack) of each sample (``predict_proba`` of :mod:`cracklib.tactile.models`),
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


def _check_boxes(name: str, boxes) -> np.ndarray:
    arr = np.asarray(boxes, dtype=float)
    if arr.size == 0:
        return arr.reshape(0, 4)
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ValueError(f"{name!r} must have shape (K, 4), got {arr.shape}.")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name!r} contains NaN or infinite coordinates.")
    if np.any(arr[:, 2] < arr[:, 0]) or np.any(arr[:, 3] < arr[:, 1]):
        raise ValueError(f"{name!r} must hold (x0, y0, x1, y1) boxes with x0 <= x1 and y0 <= y1.")
    return arr


# ---------------------------------------------------------------------------
# Boxes and average precision
# ---------------------------------------------------------------------------
def box_iou(a, b) -> np.ndarray:
    """Intersection over union of two sets of boxes.

    Parameters
    ----------
    a : (N, 4) array_like of float
        ``(x0, y0, x1, y1)`` boxes, pixels.
    b : (M, 4) array_like of float
        Boxes, pixels.

    Returns
    -------
    (N, M) ndarray of float
        IoU in [0, 1] (0 for boxes of zero area).

    Examples
    --------
    >>> box_iou([[0, 0, 10, 10]], [[0, 0, 10, 10], [5, 0, 15, 10], [20, 20, 30, 30]]).round(3)
    array([[1.   , 0.333, 0.   ]])
    """
    a, b = _check_boxes("a", a), _check_boxes("b", b)
    return _iou(a, b)


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    lo = np.maximum(a[:, None, :2], b[None, :, :2])
    hi = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.prod(np.clip(hi - lo, 0.0, None), axis=2)
    area_a = np.prod(a[:, 2:] - a[:, :2], axis=1)
    area_b = np.prod(b[:, 2:] - b[:, :2], axis=1)
    union = area_a[:, None] + area_b[None, :] - inter
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def average_precision(
    pred_boxes,
    pred_scores,
    gt_boxes,
    *,
    iou_threshold: float = 0.5,
    score_threshold: float = 0.5,
) -> dict:
    """VOC-style average precision of detections over a set of images.

    Detections of all images are ranked by score; each one, in that order, is
    a true positive when its best-overlapping ground-truth box (IoU >=
    ``iou_threshold``) is not yet taken, otherwise a false positive (so a
    duplicate detection of a crack is a false positive). AP is the area under
    the precision-recall curve made monotone (every-point interpolation of
    PASCAL VOC 2010 onwards).

    Parameters
    ----------
    pred_boxes : sequence of (K_i, 4) array_like of float
        Detected boxes of each image, pixels.
    pred_scores : sequence of (K_i,) array_like of float
        Their scores.
    gt_boxes : sequence of (G_i, 4) array_like of float
        Ground-truth boxes of each image, pixels.
    iou_threshold : float
        Least IoU of a true positive (0.5: AP50).
    score_threshold : float
        Score from which detections count for ``precision`` and ``recall``.

    Returns
    -------
    dict
        ``ap`` (NaN without ground truth), ``precision`` and ``recall`` of the
        detections scoring >= ``score_threshold`` (NaN when undefined),
        ``n_images``, ``n_gt``, ``n_detections`` (above the threshold).

    Examples
    --------
    Two images with one crack each; the crack of the first is found, a box
    beside the crack of the second is a false positive:

    >>> gt = [[[0, 0, 10, 10]], [[0, 0, 10, 10]]]
    >>> r = average_precision([[[0, 0, 10, 10]], [[50, 50, 60, 60]]], [[0.9], [0.8]], gt)
    >>> r["ap"], r["precision"], r["recall"]
    (0.5, 0.5, 0.5)
    """
    if not (len(pred_boxes) == len(pred_scores) == len(gt_boxes)):
        raise ValueError(
            "'pred_boxes', 'pred_scores' and 'gt_boxes' must hold one entry per image, got "
            f"{len(pred_boxes)}, {len(pred_scores)} and {len(gt_boxes)}."
        )
    check_positive("iou_threshold", iou_threshold)
    if iou_threshold > 1:
        raise ValueError(f"'iou_threshold' must be in (0, 1], got {iou_threshold!r}.")
    check_positive("score_threshold", score_threshold, allow_zero=True)
    preds, scores, gts = [], [], []
    for i, (pb, ps, gb) in enumerate(zip(pred_boxes, pred_scores, gt_boxes, strict=True)):
        pb = _check_boxes(f"pred_boxes[{i}]", pb)
        ps = np.asarray(ps, dtype=float).reshape(-1)
        if len(ps) != len(pb):
            raise ValueError(
                f"'pred_scores[{i}]' must hold one score per box ({len(pb)}), got {len(ps)}."
            )
        preds.append(pb)
        scores.append(ps)
        gts.append(_check_boxes(f"gt_boxes[{i}]", gb))
    return _average_precision(preds, scores, gts, float(iou_threshold), float(score_threshold))


def _average_precision(preds, scores, gts, iou_threshold, score_threshold) -> dict:
    n_gt = int(sum(len(g) for g in gts))
    image = np.concatenate([np.full(len(s), i) for i, s in enumerate(scores)] + [np.zeros(0)])
    index = np.concatenate([np.arange(len(s)) for s in scores] + [np.zeros(0)]).astype(int)
    score = np.concatenate([*scores, np.zeros(0)])
    order = np.argsort(-score, kind="stable")
    taken = [np.zeros(len(g), bool) for g in gts]
    tp = np.zeros(len(order), bool)
    for rank, k in enumerate(order):
        i = int(image[k])
        if len(gts[i]) == 0:
            continue
        ious = _iou(preds[i][index[k]][None, :], gts[i])[0]
        j = int(np.argmax(ious))
        if ious[j] >= iou_threshold and not taken[i][j]:
            taken[i][j] = True
            tp[rank] = True
    cum_tp = np.cumsum(tp)
    n_det = np.arange(1, len(order) + 1)
    if n_gt == 0:
        ap = math.nan
    else:
        recall = cum_tp / n_gt
        precision = cum_tp / n_det
        mrec = np.concatenate([[0.0], recall, [1.0]])
        mpre = np.concatenate([[0.0], precision, [0.0]])
        mpre = np.maximum.accumulate(mpre[::-1])[::-1]
        step = np.flatnonzero(mrec[1:] != mrec[:-1])
        ap = float(np.sum((mrec[step + 1] - mrec[step]) * mpre[step + 1]))
    above = int(np.sum(score >= score_threshold))
    hits = int(cum_tp[above - 1]) if above else 0
    return {
        "ap": ap,
        "precision": hits / above if above else math.nan,
        "recall": hits / n_gt if n_gt else math.nan,
        "n_images": len(gts),
        "n_gt": n_gt,
        "n_detections": above,
    }


def orientation_error_rad(measured, true) -> np.ndarray:
    """Absolute difference of orientations modulo pi, in [0, pi/2].

    Examples
    --------
    >>> np.degrees(orientation_error_rad(np.radians(179.0), np.radians(1.0))).round(6)
    np.float64(2.0)
    """
    d = np.mod(np.asarray(measured, float) - np.asarray(true, float), np.pi)
    return np.minimum(d, np.pi - d)


#: Definitions of an orientation's relative error (:func:`orientation_relative_error`).
ORIENTATION_DEFINITIONS = ("paper", "of_90")


def orientation_relative_error(measured, true, *, definition: str = "paper") -> np.ndarray:
    """Relative error of an orientation.

    Parameters
    ----------
    measured, true : array_like of float
        Orientations, rad (any range: compared modulo pi).
    definition : {'paper', 'of_90'}
        ``'paper'``: the paper's mean relative error, the angular error over
        the true angle (atan2 of end minus start, folded into [0, pi)); it
        grows without bound for branches near 0 rad, and is NaN at exactly 0.
        ``'of_90'``: the angular error over the largest possible error, pi / 2
        (bounded, frame-independent; a reader comparing setups needs it).

    Examples
    --------
    >>> float(orientation_relative_error(np.radians(33), np.radians(30)))  # 3 / 30
    0.1
    >>> float(orientation_relative_error(np.radians(33), np.radians(30), definition="of_90"))
    0.0333...
    """
    check_option("definition", definition, ORIENTATION_DEFINITIONS)
    err = orientation_error_rad(measured, true)
    if definition == "of_90":
        return err / (np.pi / 2)
    t = np.mod(np.asarray(true, float), np.pi)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(t > 0, err / np.where(t > 0, t, 1.0), np.nan)


def mean_relative_error(measured, true) -> float:
    """Mean of |measured - true| / |true| over the pairs with a measurement.

    NaN or None measurements are left out (count them separately); true values
    must be non-zero.

    Examples
    --------
    >>> mean_relative_error([1.1, 1.8, None], [1.0, 2.0, 3.0])
    0.1
    """
    m = np.array([np.nan if v is None else v for v in measured], float)
    t = np.asarray(true, float)
    if m.shape != t.shape:
        raise ValueError(f"'measured' and 'true' differ in shape: {m.shape} and {t.shape}.")
    if np.any(t == 0):
        raise ValueError("'true' holds zeros: a relative error needs non-zero true values.")
    ok = np.isfinite(m)
    if not ok.any():
        return float("nan")
    return float(np.mean(np.abs(m[ok] - t[ok]) / np.abs(t[ok])))


def _rel(measured, true):
    ok = measured is not None and true is not None and true == true and true != 0
    return abs(measured - true) / abs(true) if ok and measured == measured else np.nan


def branch_count_errors(nodes, is_crack, true_branches):
    """Relative error of the paper's branch count, per exploration (a whole surface).

    The paper's count (+1 for each scanned segment classified as crack)
    against a surface's true branch count; boards with several cracks are
    pooled. :func:`branch_count_per_crack` scores each crack on its own.

    Parameters
    ----------
    nodes : pandas.DataFrame
        From :func:`characterise_nodes` (its ``exploration`` column).
    is_crack : (N,) array_like of bool
        A model's decision per node (same order as ``nodes``).
    true_branches : mapping of str to int
        Exploration -> number of true branches (explorations with none are
        left out: a relative error needs a true count).

    Returns
    -------
    pandas.DataFrame
        ``exploration``, ``counted`` (+1 per node classified crack), ``true``,
        ``rel_err``.
    """
    import pandas as pd

    counted = (
        pd.Series(np.asarray(is_crack, bool), index=nodes.index)
        .groupby(nodes["exploration"])
        .sum()
    )
    rows = [{"exploration": e, "counted": int(counted.get(e, 0)), "true": int(n),
             "rel_err": abs(int(counted.get(e, 0)) - n) / n}
            for e, n in true_branches.items() if n > 0]  # fmt: skip
    return pd.DataFrame(rows, columns=["exploration", "counted", "true", "rel_err"])


def branch_count_per_crack(nodes, is_crack, *, truth: str = "true_crack_branches"):
    """Relative error of the paper's branch count, per detection matched to a true crack.

    Parameters
    ----------
    nodes : pandas.DataFrame
        From :func:`characterise_nodes` (``detection`` and the ``truth`` column).
    is_crack : (N,) array_like of bool
        A model's decision per node (same order as ``nodes``).
    truth : {'true_crack_branches', 'paper_true_branches'}
        The true count: the groove branches of the crack the detection covers
        most (physical protocol), or the branches vision finds on the plain
        render (the paper's protocol). Detections without a true count
        (a false detection, paint, a folder without the metadata) are left out.

    Returns
    -------
    pandas.DataFrame
        ``detection``, ``counted``, ``true``, ``rel_err``.

    Examples
    --------
    >>> import pandas as pd
    >>> nodes = pd.DataFrame({"detection": ["e0-d0"] * 3 + ["e1-d0"],
    ...                       "true_crack_branches": [3, 3, 3, 0]})
    >>> branch_count_per_crack(nodes, [True, True, False, True]).to_dict("records")
    [{'detection': 'e0-d0', 'counted': 2, 'true': 3, 'rel_err': 0.333...}]
    """
    import pandas as pd

    check_option("truth", truth, ("true_crack_branches", "paper_true_branches"))
    decided = np.asarray(is_crack, bool)
    if decided.shape != (len(nodes),):
        raise ValueError(f"'is_crack' must hold one decision per node ({len(nodes)}), got "
                         f"{decided.shape}.")  # fmt: skip
    frame = pd.DataFrame({"detection": nodes["detection"].to_numpy(), "counted": decided,
                          "true": nodes[truth].to_numpy(float)})  # fmt: skip
    grouped = frame.groupby("detection", sort=True)
    out = grouped.agg(counted=("counted", "sum"), true=("true", "first")).reset_index()
    out = out[out["true"] > 0].astype({"counted": int, "true": int})
    out["rel_err"] = (out["counted"] - out["true"]).abs() / out["true"]
    return out.reset_index(drop=True)


#: Column name of each width method in :func:`geometry_mre`'s tables.
WIDTH_LABELS = {"paper": "width (paper)", "subsample": "width (sub-sample)",
                "fused": "width (fused P + D)", "half": "width (half level)",
                "calibrated": "width (calibrated)"}  # fmt: skip


def geometry_mre(nodes, is_crack, *, true_branches=None) -> dict:
    """One model's mean relative errors (percent), both protocols, over the nodes it confirmed.

    Parameters
    ----------
    nodes : pandas.DataFrame
        From :func:`characterise_nodes`.
    is_crack : (N,) array_like of bool
        The model's decision per node.
    true_branches : mapping of str to int, optional
        Exploration -> true branch count, for the per-surface branch count
        (the earlier definition, boards pooled).

    Returns
    -------
    dict
        ``confirmed``; physical protocol: one ``width (...)`` per method,
        ``length``, ``orientation`` (the paper's definition),
        ``orientation (of 90 deg)``, ``orientation error (deg)``, ``branches``
        (per crack; per exploration for a folder without detection truth),
        ``branches (per surface)``; the paper's protocol: the same names with
        `` [paper protocol]``; ``no width (half level)``: the share of
        confirmed crack nodes without a half-level width (and ``no width
        (calibrated)`` where the nodes have calibrated widths: below the
        resolution besides). NaN where nothing
        can be scored.
    """
    decided = np.asarray(is_crack, bool)
    if decided.shape != (len(nodes),):
        raise ValueError(f"'is_crack' must hold one decision per node ({len(nodes)}), got "
                         f"{decided.shape}.")  # fmt: skip
    sel = nodes[decided]

    def pct(column):
        return 100 * float(sel[column].mean()) if column in sel and sel[column].notna().any() \
            else float("nan")  # fmt: skip

    out = {"confirmed": int(decided.sum())}
    for m, label in WIDTH_LABELS.items():
        if f"rel_err_width_{m}" in nodes:
            out[label] = pct(f"rel_err_width_{m}")
    out["length"] = pct("rel_err_length")
    out["orientation"] = pct("rel_err_orientation")
    out["orientation (of 90 deg)"] = pct("rel_err_orientation_of_90")
    out["orientation error (deg)"] = (
        float(sel["orientation_err_deg"].mean()) if sel["orientation_err_deg"].notna().any()
        else float("nan")
    )  # fmt: skip
    per_surface = (branch_count_errors(nodes, decided, true_branches)
                   if true_branches else None)  # fmt: skip
    if nodes["true_crack_branches"].notna().any():
        counts = branch_count_per_crack(nodes, decided)
    else:
        counts = per_surface
    out["branches"] = (100 * float(counts["rel_err"].mean())
                       if counts is not None and len(counts) else float("nan"))  # fmt: skip
    out["branches (per surface)"] = (100 * float(per_surface["rel_err"].mean())
                                     if per_surface is not None and len(per_surface)
                                     else float("nan"))  # fmt: skip
    out["width (paper) [paper protocol]"] = pct("paper_rel_err_width_paper")
    out["length [paper protocol]"] = pct("paper_rel_err_length")
    out["orientation [paper protocol]"] = pct("paper_rel_err_orientation")
    if nodes["paper_true_branches"].notna().any():
        paper_counts = branch_count_per_crack(nodes, decided, truth="paper_true_branches")
        out["branches [paper protocol]"] = (100 * float(paper_counts["rel_err"].mean())
                                            if len(paper_counts) else float("nan"))  # fmt: skip
    else:
        out["branches [paper protocol]"] = float("nan")
    cracks = sel[sel["label"] == "crack"]
    out["no width (half level)"] = (float(cracks["width_half_m"].isna().mean())
                                    if "width_half_m" in cracks and len(cracks)
                                    else float("nan"))  # fmt: skip
    if "width_calibrated_m" in cracks:
        out["no width (calibrated)"] = (float(cracks["width_calibrated_m"].isna().mean())
                                        if len(cracks) else float("nan"))  # fmt: skip
    return out


def mre_by_classifier(nodes, decide, classifiers, *, true_branches=None):
    """:func:`geometry_mre` for each classifier: one row per model and sensor subset.

    Parameters
    ----------
    nodes : pandas.DataFrame
        From :func:`characterise_nodes`.
    decide : callable
        ``decide(model, sensors) -> (N,) array_like of bool``: the classifier's
        crack decision per node (e.g. P(crack) >= a threshold). Called once per
        classifier, in the order of ``classifiers``.
    classifiers : iterable of (str, str)
        ``(model, sensors)`` pairs, e.g. ``("RF", "D1,2+P")``.
    true_branches : mapping of str to int, optional
        As for :func:`geometry_mre`.

    Returns
    -------
    mre : pandas.DataFrame
        Columns ``model``, ``sensors``, then :func:`geometry_mre`'s keys; one
        row per classifier, in order.
    decisions : dict of (str, str) to ndarray of bool
        Each classifier's decisions, as ``decide`` returned them.

    Raises
    ------
    ValueError
        If a decision does not hold one value per node.

    Examples
    --------
    >>> import pandas as pd
    >>> nodes = pd.DataFrame({"label": ["crack", "crack", "no_crack"],
    ...                       "rel_err_length": [0.1, 0.3, np.nan],
    ...                       "rel_err_orientation": [0.2, 0.2, np.nan],
    ...                       "rel_err_orientation_of_90": [0.1, 0.1, np.nan],
    ...                       "orientation_err_deg": [9.0, 9.0, np.nan],
    ...                       "true_crack_branches": np.nan, "paper_true_branches": np.nan})
    >>> mre, decisions = mre_by_classifier(
    ...     nodes, lambda model, sensors: [True, sensors == "P", False],
    ...     [("RF", "P"), ("RF", "D1,2,3")])
    >>> mre[["sensors", "confirmed", "length"]].values.tolist()
    [['P', 2, 20.0], ['D1,2,3', 1, 10.0]]
    """
    import pandas as pd

    rows, decisions = [], {}
    for model, sensors in classifiers:
        is_crack = decide(model, sensors)
        decisions[(model, sensors)] = is_crack
        rows.append({"model": model, "sensors": sensors,
                     **geometry_mre(nodes, is_crack, true_branches=true_branches)})  # fmt: skip
    return pd.DataFrame(rows), decisions


# ---------------------------------------------------------------------------
# Two-sample test of feature tables
# ---------------------------------------------------------------------------
def _forest_cv_proba(X, y, folds, seed, n_estimators, n_jobs):
    from sklearn.ensemble import RandomForestClassifier

    out = np.empty(len(y))
    for train, test in folds:
        clf = RandomForestClassifier(n_estimators=n_estimators, random_state=seed, n_jobs=n_jobs)
        clf.fit(X[train], y[train])
        out[test] = clf.predict_proba(X[test])[:, 1]
    return out


def _feature_matrix(name, table):
    import pandas as pd

    if not isinstance(table, pd.DataFrame):
        raise TypeError(f"{name!r} must be a pandas DataFrame, got {type(table).__name__}.")
    return table.drop(columns=[c for c in ("label",) if c in table])


def two_sample_test(a, b, *, n_splits: int = 5, n_permutations: int = 0, n_estimators: int = 50,
                    seed=0, n_jobs=None) -> dict:  # fmt: skip
    """A classifier two-sample test: can a forest tell two feature tables apart.

    A random forest learns to tell the rows of
    ``a`` from those of ``b`` (stratified ``n_splits``-fold cross-validation);
    its out-of-fold ROC AUC is 0.5 when the two sets are drawn from one
    distribution and 1.0 when every row gives its set away. The p-value: the
    Mann-Whitney U test of the out-of-fold scores (one-sided, ``b`` higher),
    or, with ``n_permutations`` > 0, the share of label permutations whose
    cross-validated AUC reaches the observed one (counting it as one of
    them: exact, ~``n_permutations + 1`` times slower). Each feature's own AUC
    (its values ranked, no model) names what separates the sets.

    Parameters
    ----------
    a, b : pandas.DataFrame
        Feature tables with the same columns (e.g. real and emulated slides
        from :func:`cracklib.tactile.rf_features`); a ``label`` column is
        ignored. At least ``n_splits`` rows each.
    n_splits : int
        Folds of the cross-validation.
    n_permutations : int
        Label permutations of the null (0: the Mann-Whitney p-value, and
        ``null_mean`` / ``null_q95`` NaN).
    n_estimators : int
        Trees of the forest.
    seed : int
        Seed of the folds, the forest and the permutations.
    n_jobs : None or int
        Processes of the forest (scikit-learn's meaning).

    Returns
    -------
    dict
        ``auc`` (out-of-fold, ``b`` the positive set), ``p_value``,
        ``null_mean`` and ``null_q95`` (of the permuted AUCs), ``n_a``,
        ``n_b``, and ``features``: a DataFrame, one row per feature, sorted by
        how well it separates: ``feature``, ``median_a``, ``median_b``,
        ``auc`` (of the feature alone, folded to >= 0.5).

    Raises
    ------
    ValueError
        Tables without common columns or with differing ones, non-finite
        values, fewer than ``n_splits`` rows, or a bad option (named).

    Examples
    --------
    >>> import pandas as pd
    >>> rng = np.random.default_rng(0)
    >>> a = pd.DataFrame({"x": rng.normal(0, 1, 40), "y": rng.normal(0, 1, 40)})
    >>> b = pd.DataFrame({"x": rng.normal(3, 1, 40), "y": rng.normal(0, 1, 40)})
    >>> r = two_sample_test(a, b, n_permutations=9)
    >>> r["auc"] > 0.9, r["p_value"], r["features"]["feature"].iloc[0]
    (True, 0.1, 'x')
    >>> bool(two_sample_test(a.iloc[:20], a.iloc[20:])["p_value"] > 0.05)  # one distribution
    True
    """
    from scipy.stats import mannwhitneyu
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import StratifiedKFold

    from cracklib.check import check_int

    fa, fb = _feature_matrix("a", a), _feature_matrix("b", b)
    if list(fa.columns) != list(fb.columns) or not len(fa.columns):
        raise ValueError(
            "'a' and 'b' must have the same feature columns, got "
            f"{list(fa.columns)} and {list(fb.columns)}."
        )
    n_splits = check_int("n_splits", n_splits, low=2)
    n_permutations = check_int("n_permutations", n_permutations, low=0)
    n_estimators = check_int("n_estimators", n_estimators, low=1)
    seed = check_int("seed", seed, low=0)
    for name, f in (("a", fa), ("b", fb)):
        if len(f) < n_splits:
            raise ValueError(f"{name!r} has {len(f)} rows, fewer than n_splits={n_splits}.")
    X = np.vstack([fa.to_numpy(float), fb.to_numpy(float)])
    if not np.all(np.isfinite(X)):
        raise ValueError("the feature tables hold NaN or inf.")
    y = np.r_[np.zeros(len(fa), int), np.ones(len(fb), int)]
    folds = list(StratifiedKFold(n_splits, shuffle=True, random_state=seed).split(X, y))
    scores = _forest_cv_proba(X, y, folds, seed, n_estimators, n_jobs)
    auc = float(roc_auc_score(y, scores))
    rng = np.random.default_rng(seed)
    null = []
    for _ in range(n_permutations):
        yp = rng.permutation(y)
        fp = list(StratifiedKFold(n_splits, shuffle=True, random_state=seed).split(X, yp))
        null.append(roc_auc_score(yp, _forest_cv_proba(X, yp, fp, seed, n_estimators, n_jobs)))
    null = np.asarray(null, float)
    rows = []
    for k, col in enumerate(fa.columns):
        single = float(roc_auc_score(y, X[:, k])) if np.ptp(X[:, k]) > 0 else 0.5
        rows.append({"feature": col, "median_a": float(np.median(X[y == 0, k])),
                     "median_b": float(np.median(X[y == 1, k])),
                     "auc": max(single, 1.0 - single)})  # fmt: skip
    import pandas as pd

    features = pd.DataFrame(rows).sort_values("auc", ascending=False, kind="stable")
    return {
        "auc": auc,
        "p_value": (
            float((1 + np.sum(null >= auc)) / (1 + len(null)))
            if len(null)
            else float(mannwhitneyu(scores[y == 1], scores[y == 0], alternative="greater").pvalue)
        ),
        "null_mean": float(null.mean()) if len(null) else np.nan,
        "null_q95": float(np.quantile(null, 0.95)) if len(null) else np.nan,
        "n_a": int(len(fa)),
        "n_b": int(len(fb)),
        "features": features.reset_index(drop=True),
    }
