"""Benchmark of training the offline experiment's models in worker processes.

Run ``python benchmarks/bench_pool.py [n_workers] [epochs]`` (defaults 2 and 3).
On a synthetic training setup of 150 acquisitions (90 train, 30 validation,
features and the images of all four channels), it times
:func:`cracklib.pipeline.experiments.offline_experiment` with every model
trained in this process (``n_workers=1``) and trained by
:func:`cracklib.pipeline.experiments.pretrain`'s workers, in interleaved rounds
with empty model caches, for notebook 50's 120 forests (RF and RF-time, six
sensor subsets, ten seeds) and for six CNN trainings (P and D1,2,3+P, seeds
0-2; one torch thread per training, :data:`cracklib.tactile.TRAIN_THREADS`), and prints
the seconds, the speed-up and whether the result tables are identical (they
must be). The workers' start (a fresh interpreter importing torch) is inside
the time. Never asserts on time.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from cracklib.pipeline import experiments, paths
from cracklib.types import Recording

N_ROUNDS = 2


def synthetic_setup(name, n, seed):
    """Noise with a dip in the middle for every other acquisition (the crack class)."""
    rng = np.random.default_rng(seed)
    t = np.arange(1600) / 400.0
    recs = []
    for k in range(n):
        event = np.exp(-(((t - 2.0) / 0.08) ** 2)) if k % 2 else 0.0
        chans = {c: 500 + rng.normal(0, 1, t.size) - 30 * event for c in ("D1", "D2", "D3", "P")}
        recs.append(Recording(t, chans, {"acquisition_id": f"{name}{k:03d}", "setup": name,
                                         "label": "crack" if k % 2 else "no_crack"}))  # fmt: skip
    return experiments.prepare_setup(name, recs)


def run(name, train, test, n_workers, kw):
    """Interleaved rounds of one job set, in this process and in workers."""
    times = {1: [], n_workers: []}
    tables = {}
    for _ in range(N_ROUNDS):
        for w in (1, n_workers):
            with tempfile.TemporaryDirectory() as d:
                paths.PROCESSED = Path(d)
                t0 = time.perf_counter()
                tables[w] = experiments.offline_experiment(train, test, n_workers=w, **kw)
                times[w].append(time.perf_counter() - t0)
    one, many = np.median(times[1]), np.median(times[n_workers])
    print(f"{name}, torch threads {torch.get_num_threads()}, {N_ROUNDS} interleaved rounds:")
    for label, w in (("in this process", 1), (f"{n_workers} worker processes", n_workers)):
        rounds = ", ".join(f"{t:.1f}" for t in times[w])
        print(f"  {label:<20s} {np.median(times[w]):6.1f} s  (rounds: {rounds})")
    same = tables[1].equals(tables[n_workers])
    print(f"  speed-up {one / many:.2f}x; result tables identical: {same}")


def main(argv):
    n_workers = int(argv[1]) if len(argv) > 1 else 2
    epochs = int(argv[2]) if len(argv) > 2 else 3
    torch.set_num_threads(2)
    train, test = synthetic_setup("panda", 150, 0), synthetic_setup("rig2020", 40, 1)
    forests = dict(models=("RF", "RF-time"), seeds_rf=range(10))
    run("120 forests (RF and RF-time, 6 sensor subsets, 10 seeds)", train, test, n_workers,
        forests)  # fmt: skip
    nets = dict(models=("CNN",), subsets=["P", "D1,2,3+P"], seeds_cnn=range(3), epochs=epochs)
    run(f"6 CNN trainings ({epochs} epochs, 90 samples)", train, test, n_workers, nets)


if __name__ == "__main__":
    main(sys.argv)
