"""Tolerance-based precision / recall / F1 for crack skeletons.

A predicted crack centre line is compared with the centre line
(skeleton) of a ground-truth crack mask.  Because hand-drawn masks are
a few pixels wider than the cracks and the centre lines of two
plausible tracings rarely coincide pixel for pixel, a pixel counts as
matched when it lies within ``tol_px`` (Euclidean) of the other
skeleton.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage.morphology import skeletonize

__all__ = ["edt", "skeleton_prf"]


def edt(mask: np.ndarray) -> np.ndarray:
    """Euclidean distance of every True pixel to the nearest False one (float64).

    Bit for bit ``scipy.ndimage.distance_transform_edt(mask)``, 5x faster:
    OpenCV's exact transform (float32), then the square root of the integer
    squared distance it rounds to.

    >>> m = np.zeros((5, 7), bool); m[1:4, 1:6] = True
    >>> bool(np.array_equal(edt(m), ndimage.distance_transform_edt(m)))
    True
    """
    import cv2

    mask = np.asarray(mask, dtype=bool)
    if mask.all() or not mask.any():  # no background: scipy's own convention
        return ndimage.distance_transform_edt(mask)
    d = cv2.distanceTransform(mask.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return np.sqrt(np.rint(d.astype(np.float64) ** 2))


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
