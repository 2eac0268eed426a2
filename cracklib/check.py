"""One set of validators for every public function of cracklib.

Each check raises ``ValueError`` or ``TypeError`` whose message names the
parameter, what is allowed and what was received (the MNE-Python habit).
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable

import numpy as np

__all__ = [
    "NotAnIntegerError",
    "check_int",
    "check_option",
    "check_image",
    "check_mask",
    "check_n_jobs",
    "check_points",
    "check_positive",
    "check_rng",
]


def check_option(name: str, value, allowed: Iterable) -> object:
    """Return ``value`` if it is one of ``allowed``, else raise ``ValueError``.

    Examples
    --------
    >>> check_option("method", "paper", ("paper", "robust"))
    'paper'
    >>> check_option("method", "fast", ("paper", "robust"))
    Traceback (most recent call last):
    ...
    ValueError: Invalid value for the 'method' parameter. Allowed values are 'paper', ...
    """
    allowed = tuple(allowed)
    if value not in allowed:
        options = ", ".join(repr(a) for a in allowed)
        raise ValueError(
            f"Invalid value for the {name!r} parameter. Allowed values are "
            f"{options}, but got {value!r} instead."
        )
    return value


class NotAnIntegerError(TypeError, ValueError):
    """:func:`check_int`'s error for a value that is not an integer.

    A ``TypeError``, and a ``ValueError`` too: the local checks it replaced raised
    ``ValueError`` for a float or None, and callers catching that still catch it
    (scikit-learn's ``InvalidParameterError`` does the same).
    """


def check_int(name: str, value, *, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` as a python int if it is an integer in ``[low, high]``.

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    value : int or numpy integer
        The value to check; ``bool`` is refused (it is not a count).
    low, high : int, optional
        Inclusive bounds; ``None``: unbounded on that side.

    Returns
    -------
    int
        ``int(value)``.

    Raises
    ------
    NotAnIntegerError
        A ``TypeError`` (and ``ValueError``) when ``value`` is not an integer.
    ValueError
        When it lies outside ``[low, high]``.

    Examples
    --------
    >>> check_int("n_scales", np.int64(8), low=1)
    8
    >>> check_int("n_scales", 0, low=1)
    Traceback (most recent call last):
    ...
    ValueError: 'n_scales' must be an integer >= 1, got 0.
    >>> check_int("order", 2.0, low=1, high=8)
    Traceback (most recent call last):
    ...
    cracklib.check.NotAnIntegerError: 'order' must be an integer in [1, 8], got 2.0.
    """
    if low is not None and high is not None:
        allowed = f" in [{low}, {high}]"
    elif low is not None:
        allowed = f" >= {low}"
    elif high is not None:
        allowed = f" <= {high}"
    else:
        allowed = ""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise NotAnIntegerError(f"{name!r} must be an integer{allowed}, got {value!r}.")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{name!r} must be an integer{allowed}, got {value!r}.")
    return int(value)


def check_n_jobs(name: str, value) -> int | None:
    """Return a joblib-style process count: None, -1 (every core) or a positive int.

    Examples
    --------
    >>> check_n_jobs("n_jobs", None), check_n_jobs("n_jobs", -1), check_n_jobs("n_jobs", 2)
    (None, -1, 2)
    >>> check_n_jobs("n_jobs", 0)
    Traceback (most recent call last):
    ...
    ValueError: 'n_jobs' must be None, -1 or a positive int, got 0.
    """
    if value is None:
        return None
    if check_int(name, value, low=-1) == 0:
        raise ValueError(f"{name!r} must be None, -1 or a positive int, got 0.")
    return int(value)


def check_positive(name: str, value, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float if it is a finite positive number.

    Examples
    --------
    >>> check_positive("speed_m_s", 0.01)
    0.01
    >>> check_positive("speed_m_s", -1)
    Traceback (most recent call last):
    ...
    ValueError: 'speed_m_s' must be a finite number > 0, got -1.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name!r} must be a real number, got {type(value).__name__}.")
    ok = np.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name!r} must be a finite number {bound}, got {value!r}.")
    return float(value)


def check_image(name: str, image, *, min_size: int = 2) -> np.ndarray:
    """Validate an image: (M, N) grey or (M, N, 3) RGB, numeric, finite.

    Returns the image as an ndarray (not a copy: callers must not modify it).

    Examples
    --------
    >>> check_image("image", np.zeros((4, 5), np.uint8)).shape
    (4, 5)
    >>> check_image("image", np.zeros((4, 5, 2)))
    Traceback (most recent call last):
    ...
    ValueError: 'image' must be a 2D grey (M, N) or 3D RGB (M, N, 3) image, got shape (4, 5, 2).
    """
    if not isinstance(image, np.ndarray):
        raise TypeError(f"{name!r} must be a numpy ndarray, got {type(image).__name__}.")
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] != 3):
        raise ValueError(
            f"{name!r} must be a 2D grey (M, N) or 3D RGB (M, N, 3) image, "
            f"got shape {image.shape}."
        )
    if image.size == 0:
        raise ValueError(f"{name!r} is empty (shape {image.shape}).")
    if min(image.shape[:2]) < min_size:
        raise ValueError(
            f"{name!r} must be at least {min_size} x {min_size} pixels, "
            f"got {image.shape[0]} x {image.shape[1]}."
        )
    if image.dtype == bool or not (
        np.issubdtype(image.dtype, np.integer) or np.issubdtype(image.dtype, np.floating)
    ):
        raise TypeError(
            f"{name!r} must have an integer or floating dtype (uint8 0-255 or float "
            f"0-1), got {image.dtype}."
        )
    if np.issubdtype(image.dtype, np.floating) and not np.all(np.isfinite(image)):
        raise ValueError(f"{name!r} contains NaN or infinite values.")
    _check_image_range(name, image)
    return image


#: Float images may overshoot 0-1 by this much (rounding in a resize or a blur).
_FLOAT_SLACK = 1e-3


def image_white(dtype) -> float:
    """The value of full white for an image of ``dtype``: 255, 65535 (uint16) or 1.0 (float).

    >>> image_white(np.uint8), image_white(np.uint16), image_white(np.float32)
    (255.0, 65535.0, 1.0)
    """
    dtype = np.dtype(dtype)
    if np.issubdtype(dtype, np.floating):
        return 1.0
    return 65535.0 if dtype == np.uint16 else 255.0


def as_uint8(image: np.ndarray) -> np.ndarray:
    """An image of any dtype convention (see :func:`image_white`) as uint8 0-255.

    uint8 comes back as is (not copied); float 0-1 and uint16 0-65535 are
    scaled by their white level and rounded to the nearest 8-bit level
    (``65535 / 255 = 257`` 16-bit levels per 8-bit one); other integers,
    0-255 by convention, are clipped to it.

    >>> as_uint8(np.array([0, 128, 129, 65535], np.uint16))
    array([  0,   0,   1, 255], dtype=uint8)
    >>> as_uint8(np.array([0.0, 0.5, 1.0]))
    array([  0, 128, 255], dtype=uint8)
    """
    if image.dtype == np.uint8:
        return image
    white = int(image_white(np.uint8))
    if np.issubdtype(image.dtype, np.floating):
        return (np.clip(image, 0.0, 1.0) * float(white) + 0.5).astype(np.uint8)
    if image.dtype == np.uint16:
        step = int(image_white(np.uint16)) // white  # 257
        return ((image.astype(np.uint32) + step // 2) // step).astype(np.uint8)
    return np.clip(image, 0, white).astype(np.uint8)


def _check_image_range(name: str, image: np.ndarray) -> None:
    """Refuse values outside the dtype's convention rather than clip them silently."""
    lo, hi = float(image.min()), float(image.max())
    conventions = "uint8 and other integers 0-255, uint16 0-65535, float 0-1"
    if np.issubdtype(image.dtype, np.floating):
        if lo < -_FLOAT_SLACK or hi > 1.0 + _FLOAT_SLACK:
            hint = " (0-255 values? divide by 255 or pass uint8)" if 1 < hi <= 255 else ""
            raise ValueError(
                f"{name!r} is a {image.dtype} image with values {lo:g} to {hi:g}; a float "
                f"image must be 0-1{hint}. Conventions: {conventions}."
            )
    elif image.dtype != np.uint16 and (lo < 0 or hi > 255):
        hint = " (a 16-bit image? pass it as uint16)" if 0 <= lo and hi <= 65535 else ""
        raise ValueError(
            f"{name!r} is a {image.dtype} image with values {lo:g} to {hi:g}; an integer "
            f"image must be 0-255{hint}. Conventions: {conventions}."
        )


def check_mask(name: str, mask, *, min_size: int = 1) -> np.ndarray:
    """Validate a 2D boolean mask and return it as ``bool``.

    Examples
    --------
    >>> int(check_mask("mask", np.eye(3, dtype=bool)).sum())
    3
    >>> check_mask("mask", np.eye(3))
    Traceback (most recent call last):
    ...
    TypeError: 'mask' must be a boolean array, got float64.
    """
    if not isinstance(mask, np.ndarray):
        raise TypeError(f"{name!r} must be a numpy ndarray, got {type(mask).__name__}.")
    if mask.ndim != 2:
        raise ValueError(f"{name!r} must be a 2D (M, N) array, got {mask.ndim}D.")
    if mask.size == 0 or min(mask.shape) < min_size:
        raise ValueError(f"{name!r} is empty or too small (shape {mask.shape}).")
    if mask.dtype != bool:
        raise TypeError(f"{name!r} must be a boolean array, got {mask.dtype}.")
    return mask


def check_points(name: str, points, *, dim: int = 2, allow_empty: bool = True) -> np.ndarray:
    """Validate an (N, dim) array of finite points; return it as float64.

    Examples
    --------
    >>> check_points("points", [[0, 0], [1, 2]]).shape
    (2, 2)
    >>> check_points("points", [[0, 0, 1]])
    Traceback (most recent call last):
    ...
    ValueError: 'points' must have shape (N, 2), got (1, 3).
    """
    try:
        raw = np.asarray(points)
    except ValueError:  # numpy refuses ragged nesting
        raise ValueError(
            f"{name!r} must be an (N, {dim}) array of numbers; its rows differ in length."
        ) from None
    if raw.size and raw.dtype.kind not in "iuf":
        raise TypeError(f"{name!r} must hold numbers (an (N, {dim}) array), got "
                        f"{'booleans' if raw.dtype.kind == 'b' else raw.dtype}.")  # fmt: skip
    arr = raw.astype(float)
    if arr.ndim == 1 and arr.size == 0:
        arr = arr.reshape(0, dim)
    if arr.ndim != 2 or arr.shape[1] != dim:
        raise ValueError(f"{name!r} must have shape (N, {dim}), got {arr.shape}.")
    if not allow_empty and len(arr) == 0:
        raise ValueError(f"{name!r} must hold at least one point, got none.")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name!r} contains NaN or infinite coordinates.")
    return arr


def check_rng(rng) -> np.random.Generator:
    """Turn ``None``, an int seed or a Generator into a ``np.random.Generator``.

    Examples
    --------
    >>> bool(check_rng(0).integers(10) == check_rng(0).integers(10))
    True
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (isinstance(rng, numbers.Integral) and not isinstance(rng, bool)):
        return np.random.default_rng(rng)
    raise TypeError(
        f"'rng' must be None, an int seed or a numpy Generator, got {type(rng).__name__}."
    )
