"""Benchmark of cracklib.vision.detector: training time and AP50 on held-out renders.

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

``python benchmarks/bench_detect.py roi [--threads N] [--rounds R]`` times the
detector's separable RoI Align (``detect._separable_roi_align``) against
``torchvision.ops.roi_align(..., aligned=True)`` (the values it reproduces) on
the default detector's real shapes, read off a training step (4 images, the
box head's 128 sampled proposals each) and an inference (one image, the
RPN's <= 100 proposals): the op alone (forward + backward in training,
forward in inference) and a whole training step (forward, backward, AdamW)
and inference of the untrained network with either op swapped in. The two
alternate over R rounds (the order flips each round); it prints the median
seconds and the speed-up (median of the rounds' ratios).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cracklib.vision import detector as detect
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


def _torchvision_roi_align(stride: int, output_size: int, sampling_ratio: int):
    """torchvision's RoI Align with the separable one's values, as the model's RoI pool."""
    from torch import nn
    from torchvision.ops import roi_align

    class TorchvisionRoIAlign(nn.Module):
        def forward(self, features, proposals, image_shapes):
            feat = next(iter(features.values()))
            return roi_align(feat, proposals, output_size, 1.0 / stride, sampling_ratio, True)

    return TorchvisionRoIAlign()


def _interleaved(fns: dict, rounds: int, block_s: float = 0.5) -> tuple[dict, float]:
    """Median seconds per call of each of two functions, and the median ratio (2nd / 1st).

    The two alternate (ABBA...) over ``rounds`` rounds, each a block of calls
    of about ``block_s`` seconds (counted from one call of each first), so
    that the machine's drifts hit both alike; the ratio is the median of the
    rounds' ratios.
    """
    names = list(fns)
    per = {n: [] for n in names}
    first = []
    for n in names:
        t0 = time.perf_counter()
        fns[n]()
        first.append(time.perf_counter() - t0)
    reps = max(1, min(100, round(block_s / max(first))))
    for r in range(rounds):
        for n in names if r % 2 == 0 else names[::-1]:
            t0 = time.perf_counter()
            for _ in range(reps):
                fns[n]()
            per[n].append((time.perf_counter() - t0) / reps)
    ratios = np.array(per[names[1]]) / np.array(per[names[0]])
    return {n: float(np.median(v)) for n, v in per.items()}, float(np.median(ratios))


def roi_align_speedup(n_threads, rounds: int) -> None:
    """Print the separable RoI Align's speed-up over torchvision's on the detector's shapes."""
    import torch

    from cracklib._torch import flush_denormals

    if n_threads is not None:
        torch.set_num_threads(n_threads)
    config = detect.DetectorConfig()
    scenes = scene_dataset(5, rng=TRAIN_SEED)
    inputs, targets = [], []
    for s in scenes[:4]:
        x, scale = detect._prepare(s.image, config.image_size_px)
        h, w = x.shape[:2]
        t = np.clip((s.boxes_px + 0.5) * scale, 0.0, [w, h, w, h])  # as detect._train_loop
        t[:, 2:] = np.maximum(t[:, 2:], t[:, :2] + 1.0)
        inputs.append(detect._to_tensor(x))
        boxes = torch.as_tensor(t, dtype=torch.float32).reshape(-1, 4)
        targets.append({"boxes": boxes, "labels": torch.ones(len(boxes), dtype=torch.int64)})
    image = scenes[4].image
    with flush_denormals():
        torch.manual_seed(0)
        model = detect._build_model(config)
        separable = model.roi_heads.box_roi_pool
        pools = {
            "separable": separable,
            "torchvision": _torchvision_roi_align(
                separable.stride, separable.output_size, separable.sampling_ratio
            ),
        }
        opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
        seen = {}

        def record(module, args, out):
            seen[model.training] = [
                args[0]["0"].detach().clone(),
                [p.detach().clone() for p in args[1]],
                args[2],
            ]

        for pool in pools.values():
            pool.register_forward_hook(record)

        def use(name):
            model.roi_heads.box_roi_pool = pools[name]

        def train_step(name):
            use(name)
            model.train()
            loss = sum(model(inputs, targets).values())
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()

        def infer(name):
            use(name)
            model.eval()
            with torch.inference_mode():
                detect.CrackDetector(model, config)._detect(image, 0.0)

        for name in pools:  # warm-up, and the shapes the pool sees
            train_step(name)
            infer(name)
        feat, props, shapes = seen[True]
        n_train = sum(len(p) for p in props)
        n_infer = sum(len(p) for p in seen[False][1])
        print(f"RoI Align inputs: features {tuple(feat.shape)}; {n_train} boxes per training "
              f"step ({len(props)} images), {n_infer} per inference (1 image)")  # fmt: skip
        feat.requires_grad_(True)

        def op_train(name):
            out = pools[name]({"0": feat}, props, shapes)
            out.backward(torch.ones_like(out))

        inf_feat, inf_props, inf_shapes = seen[False]

        def op_infer(name):
            with torch.inference_mode():
                pools[name]({"0": inf_feat}, inf_props, inf_shapes)

        cases = [
            ("op, training (forward + backward)", op_train),
            ("op, inference (forward)", op_infer),
            ("detector training step (batch 4)", train_step),
            ("detector inference (640 x 480 image)", infer),
        ]
        for label, fn in cases:
            med, ratio = _interleaved({n: (lambda n=n, fn=fn: fn(n)) for n in pools}, rounds)
            print(f"{label}: separable {1e3 * med['separable']:.2f} ms, torchvision "
                  f"{1e3 * med['torchvision']:.2f} ms (medians of {rounds} rounds): "
                  f"speed-up {ratio:.2f}x", flush=True)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "profile", nargs="?", default="both", choices=["quick", "paper", "both", "roi"]
    )
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--rounds", type=int, default=7, help="A/B rounds of 'roi'")
    args = parser.parse_args()
    import torch

    if args.profile == "roi":
        print(f"torch {torch.__version__}, {torch.get_num_threads()} threads by default; "
              f"threads: {args.threads or 'default'}")  # fmt: skip
        roi_align_speedup(args.threads, args.rounds)
        return

    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads by default; "
          f"training threads: {args.threads or 'default'}")  # fmt: skip
    t0 = time.perf_counter()
    test_scenes = scene_dataset(N_TEST, rng=TEST_SEED)
    print(f"{N_TEST} held-out scenes in {time.perf_counter() - t0:.1f} s", flush=True)
    for profile in ("quick", "paper") if args.profile == "both" else (args.profile,):
        run(profile, args.threads, test_scenes)


if __name__ == "__main__":
    main()
