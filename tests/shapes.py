"""Hand-built crack masks with known geometry, for the tests."""

from __future__ import annotations

import numpy as np


def bar_mask(shape, centre, length, width, angle_rad):
    """A filled rectangle (flat ends) of the given length and width."""
    import cv2

    c = np.asarray(centre, float)
    t = np.array([np.cos(angle_rad), np.sin(angle_rad)])
    n = np.array([-t[1], t[0]])
    corners = np.array(
        [c - t * length / 2 - n * width / 2, c + t * length / 2 - n * width / 2,
         c + t * length / 2 + n * width / 2, c - t * length / 2 + n * width / 2]
    )  # fmt: skip
    img = np.zeros(shape, np.uint8)
    cv2.fillPoly(img, [np.round(corners * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
    return img.astype(bool)


def arm_mask(shape, start, length, width, angle_rad):
    """A bar from ``start`` outwards (flat far end)."""
    t = np.array([np.cos(angle_rad), np.sin(angle_rad)])
    centre = np.asarray(start, float) + t * length / 2
    return bar_mask(shape, centre, length, width, angle_rad)


def capsule_mask(shape, start, end, width):
    """The pixels within ``width / 2`` of the segment ``start`` - ``end`` (rounded ends, as a
    groove's)."""
    a, b = np.asarray(start, float), np.asarray(end, float)
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    p = np.stack([xx, yy], axis=-1).astype(float) - a
    d = b - a
    t = np.clip((p @ d) / max(float(d @ d), 1e-12), 0.0, 1.0)
    return np.hypot(*np.moveaxis(p - t[..., None] * d, -1, 0)) <= width / 2
