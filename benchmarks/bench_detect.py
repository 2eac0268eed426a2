"""Benchmark of cracklib.detect: training time and AP50 on held-out renders.

Run ``python benchmarks/bench_detect.py [quick|paper|both] [--threads N]``. For
each profile of ``detect.PROFILE_SETTINGS`` it renders the training scenes and
150 held-out scenes (other seeds) with ``emulator.scenes.scene_dataset``,
prints the seconds per scene, the seconds per training step (median and
fastest), the training time, AP50 / precision / recall (score >= 0.5) on the
held-out scenes, and inference milliseconds per 640 x 480 image. Targets of
the issue: AP50 >= 0.9 with training <= 5 min (paper) and <= 1 min (quick)
on 2 CPU cores. Never asserts on time; nothing is cached.

``--threads`` sets torch's threads for training (default: torch's own); on a
CPU shared with other jobs 1 thread can be faster than 2.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cracklib import detect
from emulator.scenes import scene_dataset

N_TEST = 150
TRAIN_SEED = 0
TEST_SEED = 1


def step_seconds(scenes, n_threads) -> tuple[float, float]:
    """Median and fastest seconds of one training step (batch 4) over 12 steps."""
    times = []
    last = [time.perf_counter()]

    def tick(epoch, n_epochs, loss):
        now = time.perf_counter()
        times.append(now - last[0])
        last[0] = now

    # One scene per "epoch" of batch 4: each epoch is one step.
    batch = scenes[:4]
    last[0] = time.perf_counter()
    detect.train_detector(batch, epochs=14, batch_size=4, n_threads=n_threads, progress=tick)
    times = times[2:]  # warm-up
    return float(np.median(times)), float(np.min(times))


def run(profile: str, n_threads, test_scenes) -> None:
    cfg = detect.PROFILE_SETTINGS[profile]
    t0 = time.perf_counter()
    train = scene_dataset(cfg["n_scenes"], rng=TRAIN_SEED)
    gen_s = time.perf_counter() - t0
    print(f"[{profile}] {len(train)} training scenes in {gen_s:.1f} s "
          f"({gen_s / len(train):.3f} s per scene)", flush=True)  # fmt: skip
    median, fastest = step_seconds(train, n_threads)
    print(f"[{profile}] s per training step (batch 4, 320 px): median {median:.3f}, "
          f"fastest {fastest:.3f}", flush=True)  # fmt: skip
    det = detect.train_detector(
        train,
        epochs=cfg["epochs"],
        seed=0,
        learning_rate=cfg["learning_rate"],
        n_threads=n_threads,
    )
    m = det.meta
    print(f"[{profile}] training: {m['train_s']:.1f} s, {m['n_steps']} steps "
          f"({m['train_s'] / m['n_steps']:.3f} s per step), last loss {m['losses'][-1]:.3f}",
          flush=True)  # fmt: skip
    r = detect.evaluate_ap50(det, test_scenes)
    print(f"[{profile}] held-out ({r['n_images']} images, {r['n_gt']} cracks): "
          f"AP50 {r['ap50']:.3f}, precision {r['precision']:.3f}, recall {r['recall']:.3f} "
          f"at score >= 0.5; inference {r['ms_per_image']:.1f} ms per image",
          flush=True)  # fmt: skip
    for threshold in (0.7, 0.9):
        q = detect.evaluate_ap50(det, test_scenes, score_threshold=threshold)
        print(f"[{profile}]   at score >= {threshold}: precision {q['precision']:.3f}, "
              f"recall {q['recall']:.3f}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("profile", nargs="?", default="both", choices=["quick", "paper", "both"])
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()
    import torch

    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads by default; "
          f"training threads: {args.threads or 'default'}")  # fmt: skip
    t0 = time.perf_counter()
    test_scenes = scene_dataset(N_TEST, rng=TEST_SEED)
    print(f"{N_TEST} held-out scenes in {time.perf_counter() - t0:.1f} s", flush=True)
    for profile in ("quick", "paper") if args.profile == "both" else (args.profile,):
        run(profile, args.threads, test_scenes)


if __name__ == "__main__":
    main()
