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
