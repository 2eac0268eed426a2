"""Image transforms shared by vision and the metrics."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

__all__ = ["edt", "hysteresis"]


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


def hysteresis(score: np.ndarray, low: float, high: float, *, min_length_px: float = 0.0):
    """Regions above ``low`` that hold a pixel above ``high`` (8-neighbours), as a bool mask.

    A region shorter than ``min_length_px`` (its bounding box's diagonal) is dropped too.
    The robust front end's ridge scores and the learned one's P(crack) both use it.

    >>> p = np.array([[0.9, 0.45, 0.45, 0.1, 0.45]])
    >>> hysteresis(p, 0.4, 0.5).astype(int).tolist()
    [[1, 1, 1, 0, 0]]
    """
    import cv2

    if not low <= high:
        raise ValueError(f"'low' must not exceed 'high', got {low} and {high}.")
    n, labels, stats, _ = cv2.connectedComponentsWithStats(
        (score > low).view(np.uint8), connectivity=8
    )
    keep = np.bincount(labels[score > high], minlength=n) > 0
    if min_length_px > 0:
        diag = np.hypot(stats[:, cv2.CC_STAT_WIDTH], stats[:, cv2.CC_STAT_HEIGHT])
        keep &= diag >= min_length_px
    keep[0] = False
    return keep[labels]
