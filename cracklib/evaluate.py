"""Scores: skeleton precision / recall / F1 for the vision stage.

Later stages add classification metrics and mean relative errors here.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping

import numpy as np

from cracklib._skeleton_metrics import skeleton_prf
from cracklib._validation import check_option, check_positive

__all__ = ["skeleton_prf", "score_vision"]


def score_vision(
    images: Mapping[str, tuple[np.ndarray, np.ndarray]],
    *,
    methods: Iterable[str] = ("paper", "robust"),
    n_repeats: int = 1,
    tol_px: float = 5.0,
    progress: bool = False,
) -> list[dict]:
    """Skeleton F1 and time per image of each vision front end.

    Parameters
    ----------
    images : mapping of str to (image, true_mask)
        Image id -> ((M, N, 3) or (M, N) image, (M, N) bool ground-truth mask).
    methods : iterable of {'paper', 'robust'}
        Front ends to score.
    n_repeats : int
        Timing repeats per image; the median is reported.
    tol_px : float
        Matching tolerance of :func:`skeleton_prf`, pixels.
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
    if isinstance(n_repeats, bool) or not isinstance(n_repeats, int) or n_repeats < 1:
        raise ValueError(f"'n_repeats' must be an int >= 1, got {n_repeats!r}.")
    tol_px = check_positive("tol_px", tol_px, allow_zero=True)
    from tqdm import tqdm

    rows = []
    jobs = [(i, m) for i in images for m in methods]
    for image_id, method in tqdm(jobs, desc="vision", disable=not progress):
        image, truth = images[image_id]
        times = []
        for _ in range(n_repeats):
            t0 = time.perf_counter()
            graph = analyse(image, method=method)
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
