"""Evaluate cracklib.vision._robust.robust_mask on the 12 CrackForest photographs.

Prints per-image skeleton precision / recall / F1 (tolerance 5 px), the mean
and pooled (micro) F1, the median time per image on one core, and an
over-fitting check: the tuned constants are re-selected from a small grid
on 11 images (leave-one-out) and on one half of the images (half/half split),
and scored on the held-out images.

Run:  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/_robust_eval.py [--no-split]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse  # noqa: E402
import itertools  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
from skimage.morphology import skeletonize  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import cracklib.vision._robust as robust  # noqa: E402
from cracklib.metrics import skeleton_prf  # noqa: E402

cv2.setNumThreads(1)
from cracklib.pipeline import paths  # noqa: E402

DATA = Path(os.environ.get("REAL_CRACKS", paths.REAL_CRACKS))
TOL_PX = 5.0
N_RUNS = 7

# Grid of the tuned constants for the over-fitting check (the shipped values
# are in the middle of each range).
GRID = {
    "LOW_Z": (3.0, 4.0, 5.0),
    "HIGH_Z": (8.0, 10.0, 12.0),
    "MIN_LENGTH_PX": (40, 60, 90),
    "LINE_LENGTH_SIGMA_PX": (8.0, 12.0, 16.0),
}


def load(grey_mode="luma"):
    images, truths, names = [], [], []
    for path in sorted((DATA / "image").glob("*.jpg")):
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if grey_mode == "luma":
            grey = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
        else:  # plain channel mean
            grey = np.round(bgr.mean(axis=2)).astype(np.uint8)
        truth = cv2.imread(str(DATA / "mask" / (path.stem + ".png")), cv2.IMREAD_GRAYSCALE) > 127
        images.append(grey)
        truths.append(truth)
        names.append(path.stem)
    return images, truths, names


def score(images, truths):
    """Per-image (p, r, f1, n_pred, n_true) rows."""
    rows = []
    for grey, truth in zip(images, truths, strict=True):
        skel = skeletonize(robust.robust_mask(grey))
        p, r, f = skeleton_prf(skel, truth, tol_px=TOL_PX)
        rows.append((p, r, f, int(skel.sum()), int(skeletonize(truth).sum())))
    return rows


def micro_f1(rows):
    tp_p = sum(p * n_p for p, _, _, n_p, _ in rows)
    tp_r = sum(r * n_t for _, r, _, _, n_t in rows)
    n_p = sum(row[3] for row in rows)
    n_t = sum(row[4] for row in rows)
    p, r = tp_p / max(n_p, 1), tp_r / max(n_t, 1)
    return 2 * p * r / (p + r) if p + r else 0.0


def timing_ms(images):
    per_image = []
    for grey in images:
        runs = []
        for _ in range(N_RUNS):
            t0 = time.perf_counter()
            skeletonize(robust.robust_mask(grey))
            runs.append(time.perf_counter() - t0)
        per_image.append(np.median(runs) * 1e3)
    return float(np.median(per_image)), float(np.max(per_image))


def set_constants(values):
    for key, value in values.items():
        setattr(robust, key, value)
    robust.N_ORIENTATIONS = math.ceil(math.pi * robust.LINE_LENGTH_SIGMA_PX / robust.LINE_SIGMA_PX)
    robust._line_spectra.cache_clear()


def split_checks(images, truths):
    shipped = {k: getattr(robust, k) for k in GRID}
    combos = [dict(zip(GRID, vals, strict=True)) for vals in itertools.product(*GRID.values())]
    table = np.zeros((len(combos), len(images)))
    for i, combo in enumerate(combos):
        set_constants(combo)
        table[i] = [row[2] for row in score(images, truths)]
    set_constants(shipped)
    n = len(images)

    def pick(train):
        return int(np.argmax(table[:, train].mean(axis=1)))

    loo = []
    for k in range(n):
        best = pick([j for j in range(n) if j != k])
        loo.append(table[best, k])
    print(f"\nGrid of {len(combos)} settings of {', '.join(GRID)}")
    best_all = pick(list(range(n)))
    print(f"  best on all 12: {combos[best_all]}  mean F1 {table[best_all].mean():.3f}")
    ship = combos.index(shipped)
    print(f"  shipped       : {shipped}  mean F1 {table[ship].mean():.3f}")
    print(
        f"  leave-one-out : held-out mean F1 {np.mean(loo):.3f}  "
        f"({' '.join(f'{f:.2f}' for f in loo)})"
    )
    halves = (list(range(0, n, 2)), list(range(1, n, 2)))  # odd/even file numbers
    halves2 = (list(range(n // 2)), list(range(n // 2, n)))  # first/second half
    for label, (a, b) in (("even/odd", halves), ("first/second", halves2)):
        for train, test in ((a, b), (b, a)):
            best = pick(train)
            print(
                f"  split {label}: tune on {len(train)} -> train F1 "
                f"{table[best, train].mean():.3f}, held-out F1 {table[best, test].mean():.3f}  "
                f"(shipped on held-out {table[ship, test].mean():.3f})"
            )
    # how flat is the optimum: share of settings within 0.05 of the best mean
    means = table.mean(axis=1)
    print(
        f"  settings within 0.05 of the best mean F1: "
        f"{int((means >= means.max() - 0.05).sum())} of {len(combos)}"
    )


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--no-split", action="store_true", help="skip the grid checks")
    args = parser.parse_args()

    images, truths, names = load()
    rows = score(images, truths)
    print(f"robust_mask on {len(images)} CrackForest images, skeleton tolerance {TOL_PX} px")
    print(f"{'image':>6} {'precision':>9} {'recall':>7} {'F1':>6}")
    for name, (p, r, f, _, _) in zip(names, rows, strict=True):
        print(f"{name:>6} {p:9.3f} {r:7.3f} {f:6.3f}")
    mean_f1 = np.mean([row[2] for row in rows])
    print(f"mean F1  {mean_f1:.3f}")
    print(f"micro F1 {micro_f1(rows):.3f}")
    alt = score(*load("mean")[:2])
    print(
        f"mean F1 with channel-mean greyscale instead of luma: "
        f"{np.mean([row[2] for row in alt]):.3f}"
    )
    med, worst = timing_ms(images)
    print(
        f"time (mask + skeletonize, 1 thread, median of {N_RUNS} runs): "
        f"median {med:.1f} ms/image, slowest image {worst:.1f} ms"
    )
    if not args.no_split:
        split_checks(images, truths)


if __name__ == "__main__":
    main()
