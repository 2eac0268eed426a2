"""Benchmark of cracklib.vision: time per image on one core, and skeleton F1.

Run ``python benchmarks/bench_vision.py``. Prints, for both front ends, the
median milliseconds of ``vision.analyse`` (segmentation, skeleton, pruning,
graph) on a 100 x 200 crop (the paper's crop size) and on a full 480 x 320
photograph, then the skeleton precision / recall / F1 (5 px) on the 12
development photographs. The issue's target for 'robust': F1 >= 0.80 at
<= 50 ms per 480 x 320 image on one core. Never asserts on time.
"""

from __future__ import annotations

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import time  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from cracklib import evaluate, io, vision  # noqa: E402

cv2.setNumThreads(1)
N_REPEATS = 5


def median_ms(fn, repeats=N_REPEATS) -> float:
    fn()  # warm-up (imports, caches)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1000.0 * float(np.median(times))


def main() -> None:
    images = {i: io.load_real_crack(i) for i in io.real_crack_ids()}
    print(f"vision.analyse, median of {N_REPEATS} runs, one core (ms per image)")
    print(f"{'method':<8s} {'100x200 crop':>14s} {'480x320 image':>14s}")
    for method in vision.METHODS:
        crop_ms, full_ms = [], []
        for image, _ in images.values():
            crop = image[110:210, 140:340]
            crop_ms.append(median_ms(lambda c=crop, m=method: vision.analyse(c, method=m)))
            full_ms.append(median_ms(lambda im=image, m=method: vision.analyse(im, method=m)))
        print(f"{method:<8s} {np.median(crop_ms):14.1f} {np.median(full_ms):14.1f}")

    print("\nskeleton precision / recall / F1 within 5 px, 12 development photographs")
    rows = evaluate.score_vision(images, n_repeats=1)
    print(f"{'method':<8s} {'precision':>10s} {'recall':>8s} {'F1':>6s}  per-image F1")
    for method in vision.METHODS:
        sel = [r for r in rows if r["method"] == method]
        p, r, f = (np.mean([x[k] for x in sel]) for k in ("precision", "recall", "f1"))
        per = " ".join(f"{x['f1']:.2f}" for x in sel)
        print(f"{method:<8s} {p:10.3f} {r:8.3f} {f:6.3f}  {per}")


if __name__ == "__main__":
    main()
