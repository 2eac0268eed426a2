"""Benchmark of cracklib.tactile.models: the CNN's training step against the machine's peaks.

Run ``python benchmarks/bench_models.py [batch_size] [n_rounds]`` (defaults 16 and 7).

Prints, for this machine (its model line and vector flags):

1. **Peaks**, measured on one thread and on every core: fp32 matrix multiply (the best of
   square 1024 x 1024 products), fp32 convolution (oneDNN, 3 x 3, 64 -> 64 channels on a
   56 x 56 map, batch 16, forward: the best case of the network's own operator) and, where
   the CPU has ``avx512_bf16`` or ``amx_bf16``, the bf16 matrix multiply.
2. **The work**: the FLOPs of one training step per image, per convolution, from the layer
   shapes (:func:`cracklib.tactile.layer_flops`: forward, input gradient except the first
   layer's, weight gradient).
3. **The training step**, for 2 input channels (P) and 8 (D1,2,3+P), 150 x 150 images,
   median of interleaved rounds: milliseconds per image (forward, backward, Adam step),
   GFLOP/s (the convolutions' FLOPs over the whole step's time) and its share of the fp32
   matmul peak *read beside it*: each round times the matmul on the same threads (for
   N trainings at once: N one-thread products at once, in the same processes) just before
   the step, and the share is the median over rounds, with its range. A peak read once,
   minutes away from the step, moved by 20 % between runs on an idle 2-core machine and
   took the share with it. Variants:

   - ``layers, 2 threads``: cracklib 0.19's step (torch's ReLU, batch norm, bit dropout and
     max pool layers, channels-last) on two threads, one training at a time;
   - ``fused, 2 threads``: the fused blocks, one training on two threads;
   - ``fused, 1 thread``: the fused blocks on one thread (a training's own speed);
   - ``fused, N x 1 thread``: N one-thread trainings at once in N processes (N = the
     cores, at most 8), the images per second of all of them: how the pipeline trains
     (:data:`cracklib.tactile.TRAIN_THREADS`, :func:`cracklib.pipeline.experiments.pretrain`).

4. **Where the time goes** (torch's profiler, one thread, both steps): convolutions
   forward and backward, batch norm, dropout, pooling, ReLU, the fused blocks, the
   optimiser, the rest.
5. The estimated seconds per table row (one training: 50 epochs of 180 images, 60
   validation images scored after each) and the Random Forest's fit + predict time.

Never asserts on time.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import platform
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

from cracklib._torch import keep_freed_memory
from cracklib.tactile.models import _new_net, _run_epoch, fit_rf, layer_flops, train_flops

N_BATCHES = 3
SHAPE = (150, 150)
#: products per peak reading beside the step (the best of them counts)
PEAK_REPEATS = 3


def cpu_line() -> tuple[str, list[str]]:
    """The CPU's model name and the flags this benchmark cares about."""
    name, flags = platform.processor() or "unknown CPU", set()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name") and name in ("unknown CPU", ""):
                    name = line.split(":", 1)[1].strip()
                elif line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
    except OSError:
        pass
    want = ("avx2", "fma", "avx512f", "avx512_bf16", "amx_bf16", "amx_tile")
    return name, [f for f in want if f in flags]


def n_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def matmul_peak(dtype=torch.float32, n: int = 1024, repeats: int = 7) -> float:
    """GFLOP/s of the best of ``repeats`` n x n products on torch's current threads."""
    a = torch.rand(n, n).to(dtype)
    b = torch.rand(n, n).to(dtype)
    torch.mm(a, b)  # warm-up
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        torch.mm(a, b)
        best = min(best, time.perf_counter() - t0)
    return 2 * n**3 / best / 1e9


def conv_peak(repeats: int = 7) -> float:
    """GFLOP/s of oneDNN's 3 x 3 convolution, 64 -> 64 channels, 56 x 56, batch 16, forward."""
    x = torch.rand(16, 64, 56, 56).contiguous(memory_format=torch.channels_last)
    w = torch.rand(64, 64, 3, 3).contiguous(memory_format=torch.channels_last)
    with torch.inference_mode():
        F.conv2d(x, w, padding=1)
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            F.conv2d(x, w, padding=1)
            best = min(best, time.perf_counter() - t0)
    return 2 * 16 * 56 * 56 * 64 * 64 * 9 / best / 1e9


def peaks(flags) -> dict:
    out = {}
    threads = torch.get_num_threads()
    for label, n in (("1 thread", 1), (f"{threads} threads", threads)):
        torch.set_num_threads(n)
        out[label] = {"matmul": matmul_peak(), "conv": conv_peak()}
        if {"avx512_bf16", "amx_bf16"} & set(flags):
            out[label]["bf16 matmul"] = matmul_peak(torch.bfloat16)
    torch.set_num_threads(threads)
    return out


def make_step(n_channels, batch_size, *, fused, seed=0):
    """A closure running N_BATCHES training steps; returns (closure, n images, net)."""
    dev = torch.device("cpu")
    net = _new_net(n_channels, 0, SHAPE, (seed, seed + 1), dev, fused=fused)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, eps=1e-7)
    rng = np.random.default_rng(seed)
    n = batch_size * N_BATCHES
    x = torch.from_numpy(rng.random((n, n_channels, *SHAPE), dtype=np.float32))
    x = x.contiguous(memory_format=torch.channels_last)
    y = torch.from_numpy(rng.integers(0, 2, n))
    order = torch.arange(n)
    return (lambda: _run_epoch(net, opt, x, None, y, order, batch_size, dev)), n, net


def time_rounds(fn, n, n_rounds, *, warm_up=True):
    """Seconds per image of each of ``n_rounds`` calls of ``fn`` (``n`` images each)."""
    if warm_up:
        fn()  # oneDNN primitives, numba kernels, allocator
    ts = []
    for _ in range(n_rounds):
        t0 = time.perf_counter()
        fn()
        ts.append((time.perf_counter() - t0) / n)
    return ts


def time_beside_peak(steps, n_rounds):
    """Interleaved rounds of ``steps`` (name -> (fn, n, net)), each after a matmul peak reading.

    Returns name -> seconds per image per round, and the (n_rounds,) peaks (GFLOP/s, torch's
    current threads).
    """
    for fn, _, _ in steps.values():
        fn()  # warm-up: oneDNN primitives, numba kernels, allocator
    times, pk = {k: [] for k in steps}, []
    for _ in range(n_rounds):
        pk.append(matmul_peak(repeats=PEAK_REPEATS))
        for name, (fn, n, _) in steps.items():
            times[name] += time_rounds(fn, n, 1, warm_up=False)
    return times, np.asarray(pk)


def _worker(args):
    """One process of the N x 1-thread measurement: per round, its seconds per image and the
    GFLOP/s of a one-thread matmul timed just before, while every other process does the same.
    """
    n_channels, batch_size, n_rounds, start = args
    torch.set_num_threads(1)
    keep_freed_memory()
    fn, n, _ = make_step(n_channels, batch_size, fused=True)
    fn()
    matmul_peak(repeats=2)
    steps, peaks_ = [], []
    for _ in range(n_rounds):
        start.wait()  # every process multiplies at once ...
        peaks_.append(matmul_peak(repeats=PEAK_REPEATS))
        start.wait()  # ... then trains at once
        steps += time_rounds(fn, n, 1, warm_up=False)
    return steps, peaks_


def parallel_rate(n_channels, batch_size, n_rounds, n_proc):
    """``n_proc`` one-thread trainings at once (spawned processes), round by round.

    Returns the images per second of all of them (the sum of each one's median) and, per
    round, the step's images per second and the matmul peak of the ``n_proc`` one-thread
    products run at once just before it (GFLOP/s, summed over the processes): a peak
    measured beside the step, under the same conditions, instead of minutes away from it.
    """
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager:
        start = manager.Barrier(n_proc)
        with ctx.Pool(n_proc) as pool:
            per = pool.map(_worker, [(n_channels, batch_size, n_rounds, start)] * n_proc)
    rate = sum(1 / float(np.median(steps)) for steps, _ in per)
    round_rates = np.sum([1 / np.asarray(steps) for steps, _ in per], axis=0)
    round_peaks = np.sum([np.asarray(pk) for _, pk in per], axis=0)
    return rate, round_rates, round_peaks


_CATEGORIES = (
    ("optimiser", ("Optimizer.",)),
    ("fused blocks", ("FusedBlockFn",)),
    ("dropout", ("BitDropoutFn",)),
    ("convolution", ("aten::convolution_backward", "aten::mkldnn_convolution")),
    ("batch norm", ("aten::native_batch_norm",)),
    ("pooling", ("aten::max_pool2d",)),
    ("ReLU", ("aten::relu", "aten::clamp_min", "aten::threshold_backward")),
)


def _category(evt) -> str:
    """An event's category: its own or its nearest categorised ancestor's."""
    e = evt
    while e is not None:
        for name, prefixes in _CATEGORIES:
            if e.name.startswith(prefixes):
                return name
        e = e.cpu_parent
    return "other"


def time_split(fn) -> dict:
    """Self CPU time per category over one call of ``fn`` (torch.profiler)."""
    from torch.profiler import ProfilerActivity, profile

    with profile(activities=[ProfilerActivity.CPU]) as prof:
        fn()
    totals: dict = {}
    for evt in prof.events():
        cat = _category(evt)
        totals[cat] = totals.get(cat, 0.0) + evt.self_cpu_time_total
    whole = sum(totals.values()) or 1.0
    return {k: 100 * v / whole for k, v in sorted(totals.items(), key=lambda kv: -kv[1])}


def time_eval(net, n_channels, n=64):
    """Inference seconds per image (evaluation mode, batches of 64)."""
    x = torch.rand(n, n_channels, *SHAPE).contiguous(memory_format=torch.channels_last)
    net.eval()
    with torch.inference_mode():
        net(x)
        t0 = time.perf_counter()
        net(x)
        return (time.perf_counter() - t0) / n


def print_flops(n_channels):
    print(f"\nFLOPs per image and training step, {n_channels} input channels (layer shapes):")
    print("  block  in -> out   map       forward  input grad  weight grad   (MFLOP)")
    for k, r in enumerate(layer_flops(n_channels), 1):
        print(f"  {k}      {r['c_in']:2d} -> {r['c_out']:2d}   {r['height']:3d} x {r['width']:3d}"
              f"   {r['forward'] / 1e6:7.1f}  {r['input_grad'] / 1e6:10.1f}"
              f"  {r['weight_grad'] / 1e6:11.1f}")  # fmt: skip
    print(f"  total {train_flops(n_channels) / 1e6:.1f} MFLOP (the images need no gradient)")


def bench_cnn(n_channels, batch_size, n_rounds, threads, n_proc):
    """The step's variants, each round beside a matmul peak read on the same threads."""
    flops = train_flops(n_channels)
    print_flops(n_channels)
    variants, shares = {}, {}
    torch.set_num_threads(threads)
    steps = {
        f"layers, {threads} threads": make_step(n_channels, batch_size, fused=False),
        f"fused, {threads} threads": make_step(n_channels, batch_size, fused=True),
    }
    times, pk = time_beside_peak(steps, n_rounds)
    torch.set_num_threads(1)
    fn1, n1, net1 = make_step(n_channels, batch_size, fused=True)
    one, pk1 = time_beside_peak({"fused, 1 thread": (fn1, n1, net1)}, n_rounds)
    for ts, peaks_ in ((times, pk), (one, pk1)):
        for name, t in ts.items():
            variants[name] = 1 / float(np.median(t))
            shares[name] = flops / np.asarray(t) / 1e9 / peaks_
    if n_proc > 1:
        name = f"fused, {n_proc} x 1 thread"
        variants[name], round_rates, round_peaks = parallel_rate(
            n_channels, batch_size, n_rounds, n_proc
        )
        shares[name] = flops * round_rates / 1e9 / round_peaks
    print(f"\nTraining step, {n_channels} input channels, batch {batch_size}, median of "
          f"{n_rounds} rounds; share: the step's GFLOP/s over the fp32 matmul peak read on "
          f"the same threads just before it, per round (median [range]):")  # fmt: skip
    for name, rate in variants.items():
        gflops = flops * rate / 1e9
        sh = 100 * shares[name]
        print(
            f"  {name:22s} {1e3 / rate:6.2f} ms/image  {rate:6.1f} images/s"
            f"  {gflops:6.1f} GFLOP/s  {np.median(sh):5.1f} % [{sh.min():4.1f}, {sh.max():4.1f}]"
            f" of the peak beside it"
        )
    base = variants[f"layers, {threads} threads"]
    best_name = max(variants, key=variants.get)
    print(f"  speed-up of '{best_name}' over '{f'layers, {threads} threads'}': "
          f"{variants[best_name] / base:.2f}x")  # fmt: skip
    print("\n  where one thread's time goes (% of the step, torch.profiler):")
    for fused in (False, True):
        fn, _, _ = make_step(n_channels, batch_size, fused=fused)
        fn()
        split = time_split(fn)
        label = "fused " if fused else "layers"
        print(f"    {label}: " + ", ".join(f"{k} {v:.0f}" for k, v in split.items() if v >= 0.5))
    t_eval = time_eval(net1, n_channels)
    print("\n  one table row (50 epochs x 180 images + 60 validation images per epoch):")
    for name, rate in variants.items():
        per_proc = rate / n_proc if name.endswith(f"{n_proc} x 1 thread") else rate
        row_s = 50 * (180 / per_proc + 60 * t_eval)
        extra = f", {n_proc} at once" if per_proc != rate else ""
        print(f"    {name:22s} ~{row_s:4.0f} s each{extra}")


def bench_rf():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, 24))
    y = (X[:, 0] + 0.5 * rng.normal(size=300) > 0).astype(int)
    ts = []
    for seed in range(3):
        t0 = time.perf_counter()
        fit_rf(X, y, seed=seed).predict_proba(X)
        ts.append(time.perf_counter() - t0)
    print(f"\nRandom Forest, 100 trees, 300 x 24: fit + predict {1e3 * np.median(ts):.0f} ms")


def main(argv):
    batch_size = int(argv[1]) if len(argv) > 1 else 16
    n_rounds = int(argv[2]) if len(argv) > 2 else 7
    keep_freed_memory()
    cores = n_cores()
    threads = min(2, cores)
    n_proc = min(cores, 8)
    torch.set_num_threads(threads)
    name, flags = cpu_line()
    print(f"{name}; {cores} cores; flags: {' '.join(flags) or '-'}")
    print(f"torch {torch.__version__}, CPU capability {torch.backends.cpu.get_cpu_capability()}")
    pk = peaks(flags)
    print("\nPeaks (GFLOP/s):")
    for label, vals in pk.items():
        parts = [f"{k} {v:6.1f}" if "bf16" in k else f"fp32 {k} {v:6.1f}" for k, v in vals.items()]
        print(f"  {label:10s} " + ", ".join(parts))
    if not {"avx512_bf16", "amx_bf16"} & set(flags):
        print("  (no avx512_bf16 / amx_bf16 on this CPU: no bf16 peak)")
    for n_channels in (2, 8):
        bench_cnn(n_channels, batch_size, n_rounds, threads, n_proc)
    bench_rf()


if __name__ == "__main__":
    main(sys.argv)
