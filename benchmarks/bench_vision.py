"""Benchmark of cracklib.vision: skeleton F1 on held-out photographs, and ms per image.

Run ``python benchmarks/bench_vision.py`` (or ``make bench``). Prints

1. skeleton precision / recall / F1 of the three front ends on the
   photographs the learned segmenter's weights never saw (its held-out split,
   by source photograph): CrackForest 480 x 320 photographs at 5 px, the
   DeepCrack and CRACK500 crops at 3 px (the tolerances of the issue's goal:
   F1 >= 0.85 and >= 0.65);
   then (1b) each data set scored whole by the leave-one-data-set-out weights trained
   without it (``make segmenter-lodo``): what a collaborator's camera is;
   (1c) the same weights on the photographs they trained on, beside the held-out figure
   (equal figures: a task the network does not fit, not a generalisation gap); (1d) the
   held-out images' scores by their true crack's width (a fixed tolerance in pixels is a
   small share of a wide crack), and scored at half that width; (1e) cross-validation by
   photograph: every photograph scored by the fold's weights that never trained on it (the
   shipped file and ``make segmenter-folds``' three), where those files are there;
2. the scale check: the held-out images resampled by 2x and 0.5x, scored with
   ``scale`` left at 1 and with ``scale`` set to 1 / factor (the tolerance
   scales with the image);
3. the median milliseconds of ``vision.analyse`` per 480 x 320 photograph and
   per 100 x 200 crop on one core (target for 'learned': <= 50 ms);
4. each front end's branch count on notebook 10's procedural tiles (three kinds, four
   seeds) beside the true count: what the emulated tiles ask of a front end;
5. the segmenter's training step on one core (a batch of ``TrainConfig``'s patches):
   milliseconds of the network's forward and backward with BCE + Dice, and of the clDice
   term's soft skeletons (what ``make segmenter``'s time is made of).

``python benchmarks/bench_vision.py train`` prints section 5 alone.

The DeepCrack / CRACK500 crops are read from ``cracklib.pipeline.paths.REAL_CRACKS_TRAIN``
(``$CRACKLIB_REAL_CRACKS_TRAIN``); without them only CrackForest is scored.
Never asserts.
"""

from __future__ import annotations

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from cracklib import vision  # noqa: E402
from cracklib.pipeline import evaluate, paths, training  # noqa: E402
from cracklib.vision import segmenter  # noqa: E402

cv2.setNumThreads(1)
torch.set_num_threads(1)
N_REPEATS = 5
#: Matching tolerance per source, px (the issue's goal: 5 px on 480 x 320 photographs, 3 on crops).
TOL_PX = {"CrackForest": 5.0}


def median_ms(fn, repeats=N_REPEATS) -> float:
    fn()  # warm-up (imports, caches)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1000.0 * float(np.median(times))


def score(rows, tol, *, methods=vision.METHODS, factor=1.0, scale=1.0):
    images = {}
    for r in rows:
        g, m = r["grey"], r["mask"]
        if factor != 1.0:
            size = (
                max(int(round(g.shape[1] * factor)), 8),
                max(int(round(g.shape[0] * factor)), 8),
            )
            g = cv2.resize(
                g, size, interpolation=cv2.INTER_AREA if factor < 1 else cv2.INTER_LINEAR
            )
            m = cv2.resize(m.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST) > 0
        images[r["name"]] = (g, m)
    res = evaluate.score_vision(images, methods=methods, tol_px=tol * factor, scale=scale)
    out = {}
    for method in methods:
        sel = [x for x in res if x["method"] == method]
        out[method] = tuple(
            float(np.mean([x[k] for x in sel])) for k in ("precision", "recall", "f1")
        )
    return out


def main() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_suite import machine

    print(f"machine: {machine()}; torch threads {torch.get_num_threads()}")
    meta = segmenter.read_meta()
    cfg = meta["config"]
    print(f"learned segmenter: {segmenter.weights_path().name}, trained on photographs "
          f"{meta['train_photos']} ({cfg['steps']} steps, seed {cfg['seed']})")  # fmt: skip
    # every image once: the held-out rows are its subsets, so sections 1, 1b-1e share arrays
    everything = {s: training.load_folder(f, source=s) for f, s in training.development_sets()}
    held = {
        source: (segmenter.held_out(rows), TOL_PX.get(source, 3.0))
        for source, rows in everything.items()
    }
    if len(held) == 1:
        print(
            f"  (no DeepCrack / CRACK500 crops under {paths.REAL_CRACKS_TRAIN}: CrackForest only)"
        )

    held_rows = {source: rows for source, (rows, _) in held.items()}

    print("\n1. held-out photographs (never trained on): skeleton precision / recall / F1")
    print(
        f"{'source':<12s} {'images':>6s} {'photos':>6s} {'tol':>4s}  "
        + "  ".join(f"{m:>17s}" for m in vision.METHODS)
    )
    graphs = {}  # the held-out graphs, analysed once: scored again in 1d and 1e (fold 0)
    scores = evaluate.score_held_out(
        held_rows, methods=vision.METHODS, tol_px=TOL_PX, graphs=graphs
    )
    for source, (rows, tol) in held.items():
        s = scores["per_source"][source]
        cells = "  ".join(
            f"{s[m]['precision']:.2f}/{s[m]['recall']:.2f}/{s[m]['f1']:.3f}"
            for m in vision.METHODS
        )
        n_photos = scores["counts"][source]["photos"]
        print(f"{source:<12s} {len(rows):6d} {n_photos:6d} {tol:4.0f}  {cells}")
    pooled = scores["crops_pooled"]
    if pooled:
        n = sum(c["images"] for src, c in scores["counts"].items() if src != "CrackForest")
        print(f"{'crops pooled':<12s} {n:6d} {'':6s} {'3':>4s}  "
              + "  ".join(f"{'F1 ' + format(pooled[m]['f1'], '.3f'):>17s}" for m in vision.METHODS)
              + "   (mean over the crops of both data sets; goal >= 0.65)")  # fmt: skip

    print("\n1b. left out whole: each data set scored by weights trained without it "
          "(make segmenter-lodo), learned precision / recall / F1")  # fmt: skip
    lodo = evaluate.score_leave_one_out(everything, tol_px=TOL_PX)
    for source, r in lodo["per_source"].items():
        split = scores["per_source"][source]["learned"]["f1"]
        print(f"{source:<12s} {r['images']:6d} {r['photos']:6d} {TOL_PX.get(source, 3.0):4.0f}  "
              f"{r['precision']:.2f}/{r['recall']:.2f}/{r['f1']:.3f}   (split by photograph: "
              f"{split:.3f})")  # fmt: skip
    if lodo["per_source"]:
        print(f"{'crops':<12s} mean F1, left-out crop sets' images: {lodo['crops_mean']:.3f}")
    if lodo["missing"]:
        print(f"  (no leave-one-out weights for {lodo['missing']}: make segmenter-lodo)")

    print("\n1c. fit against generalisation: learned F1 on the photographs the weights trained "
          "on beside the held-out ones")  # fmt: skip
    for source, rows in everything.items():
        seen = segmenter.trained_on(rows)
        if not seen:
            continue
        fit = evaluate.score_held_out({source: seen}, methods=["learned"], tol_px=TOL_PX)
        f = fit["per_source"][source]["learned"]
        print(f"{source:<12s} trained on {len(seen):4d} images: {f['precision']:.2f}/"
              f"{f['recall']:.2f}/{f['f1']:.3f}   held out: "
              f"{scores['per_source'][source]['learned']['f1']:.3f}")  # fmt: skip

    print("\n1d. held-out images by their true crack's width (metrics.mask_width_px), "
          "learned precision / recall / F1")  # fmt: skip
    by_width = evaluate.f1_by_width(scores, held_rows, method="learned")
    for r in by_width:
        print(
            f"{r['source']:<12s} {r['band']:>9s} {r['images']:4d} images, median "
            f"{r['width_px']:5.1f} px: {r['precision']:.2f}/{r['recall']:.2f}/{r['f1']:.3f}"
        )
    half = evaluate.score_held_out(
        held_rows, methods=["learned"], tol_px=TOL_PX, tol_width_fraction=0.5, graphs=graphs
    )
    print("scored at half the true width (at least the tolerance; tol_width_fraction=0.5): "
          + ", ".join(f"{source} {v['learned']['f1']:.3f}"
                      for source, v in half["per_source"].items()))  # fmt: skip

    print(
        "\n1e. cross-validation by photograph: each photograph scored by the fold that held it"
        " out (the shipped weights and make segmenter-folds), learned precision / recall / F1"
    )
    folds = [segmenter.DEFAULT_WEIGHTS, *sorted(paths.SEGMENTER_FOLDS.glob("fold-*.pt"))]
    if len(folds) == 1:
        print(f"  (no fold weights in {paths.SEGMENTER_FOLDS}: make segmenter-folds)")
    else:
        cv = evaluate.score_folds(everything, folds, tol_px=TOL_PX, graphs=graphs)
        for source, r in cv["per_source"].items():
            per_fold = " / ".join(f"{f[source]:.3f}" for f in cv["per_fold"] if source in f)
            tol = TOL_PX.get(source, 3.0)
            print(
                f"{source:<12s} {r['images']:6d} {r['photos']:6d} {tol:4.0f}  "
                f"{r['precision']:.2f}/{r['recall']:.2f}/{r['f1']:.3f}   (folds: {per_fold})"
            )
        print(f"{'crops':<12s} mean F1 over the crop sets' images: {cv['crops_mean']:.3f}")
        if cv["unscored"]:
            left = ", ".join(f"{s} {len(p)}" for s, p in cv["unscored"].items())
            print(f"  (photographs no fold held out: {left})")

    print(
        "\n2. scale: held-out images resampled by a factor; learned F1, scale=1 -> scale=1/factor"
    )
    for source, (rows, tol) in held.items():
        line = []
        for factor in (0.5, 2.0):
            plain = score(rows, tol, methods=("learned",), factor=factor)["learned"][2]
            told = score(rows, tol, methods=("learned",), factor=factor, scale=1 / factor)[
                "learned"
            ][2]
            line.append(f"x{factor:g}: {plain:.3f} -> {told:.3f}")
        print(f"{source:<12s} " + "   ".join(line))

    print(f"\n3. vision.analyse, median of {N_REPEATS} runs, one core (ms per image)")
    print(f"{'method':<8s} {'100x200 crop':>14s} {'480x320 image':>14s}")
    images = [r["grey"] for r in training.load_folder(paths.REAL_CRACKS, source="CrackForest")]
    for method in vision.METHODS:
        crop_ms, full_ms = [], []
        for image in images:
            crop = image[110:210, 140:340]
            crop_ms.append(median_ms(lambda c=crop, m=method: vision.analyse(c, method=m)))
            full_ms.append(median_ms(lambda im=image, m=method: vision.analyse(im, method=m)))
        print(f"{method:<8s} {np.median(crop_ms):14.1f} {np.median(full_ms):14.1f}")

    tile_branch_counts()
    train_step_ms()


def train_step_ms(repeats: int = 10) -> None:
    """Section 5: ms per training step of the segmenter (one core), by part of the loss."""
    from dataclasses import replace

    cfg = segmenter.TrainConfig()
    g = torch.Generator().manual_seed(0)
    x = torch.randn(cfg.batch, 1, cfg.patch_px, cfg.patch_px, generator=g)
    y = (torch.rand(x.shape, generator=g) > 0.9).float()
    net = segmenter.make_net(tuple(cfg.widths))
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr)

    def step(config):
        loss = segmenter._loss(net(x), y, config)  # the training's own loss
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    def skeleton_only():
        p = torch.sigmoid(x).requires_grad_()
        segmenter._soft_skeleton(p).sum().backward()

    print(f"\n5. segmenter training step, one core, batch {cfg.batch} of {cfg.patch_px} x "
          f"{cfg.patch_px} patches, median of {repeats} (ms)")  # fmt: skip
    net_ms = median_ms(lambda: step(replace(cfg, skeleton_weight=0.0)), repeats)
    full_ms = median_ms(lambda: step(cfg), repeats)
    print(f"network, BCE + Dice (fwd + bwd + AdamW)    {net_ms:8.1f}")
    print(f"+ clDice (skeleton_weight {cfg.skeleton_weight:g}, the default)   {full_ms:8.1f}")
    print(f"soft skeleton of the prediction alone      {median_ms(skeleton_only, repeats):8.1f}")
    print(f"{cfg.steps} steps: ~{full_ms * cfg.steps / 60e3:.0f} min of steps, plus augmentation")


def tile_branch_counts(seeds=range(4)) -> None:
    """Section 4: branch counts on notebook 10's procedural tiles, per front end."""
    from emulator.surfaces import procedural_crack, render_albedo

    print("\n4. branch counts on procedural tiles (notebook 10's), true and per front end")
    print(f"{'tile':<12s} {'true':>5s} " + " ".join(f"{m:>8s}" for m in vision.METHODS))
    hits = dict.fromkeys(vision.METHODS, 0)
    n = 0
    for kind in ("simple", "y", "complex"):
        for seed in seeds:
            rng = np.random.default_rng(seed)
            branches = procedural_crack(kind, rng=rng)
            tile = (render_albedo(branches, rng=rng) * 255).astype(np.uint8)
            counts = {m: vision.analyse(tile, method=m).n_branches for m in vision.METHODS}
            n += 1
            for m, c in counts.items():
                hits[m] += c == len(branches)
            cells = " ".join(f"{counts[m]:>8d}" for m in vision.METHODS)
            print(f"{kind + f' {seed}':<12s} {len(branches):>5d} {cells}")
    print("equal to the truth: " + ", ".join(f"{m} {hits[m]} of {n}" for m in vision.METHODS))


if __name__ == "__main__":
    if sys.argv[1:] == ["train"]:
        train_step_ms()
    else:
        main()
