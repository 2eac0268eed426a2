"""Benchmark of cracklib.tactile.models: CNN training steps and the Random Forest on CPU.

Run ``python benchmarks/bench_models.py [n_threads] [batch_size]`` (defaults 2
and 16). For 2 input channels (P) and 8 (D1,2,3+P), 150 x 150 images, it
prints milliseconds per sample per training step (forward, backward and
Adam step, median of interleaved rounds) and the effective GFLOP/s
(:func:`cracklib.tactile.train_flops`: 6 x the convolutions' forward MACs,
divided by the whole step's time) of

- ``before``: torch's ``nn.Dropout(0.5)``, contiguous (NCHW) tensors;
- ``bits``: :func:`cracklib.tactile.bit_dropout`, NCHW;
- ``channels_last``: ``nn.Dropout``, channels-last tensors;
- ``after``: both, through the library's own training loop;

each also as samples per second and as a share of this machine's measured
fp32 matrix-multiply peak (:func:`matmul_peak`: the best of square GEMMs on
the same threads; the convolutions cannot beat it), then the estimated
seconds per table row (one training of 50 epochs on 180
samples, scoring 60 validation samples after each epoch), and the Random
Forest's fit + predict time on 300 samples of 24 features. Never asserts on
time.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

from cracklib.tactile.models import _new_net, _run_epoch, fit_rf, train_flops

N_ROUNDS = 5
N_BATCHES = 3


def make_step(n_channels, batch_size, *, dropout, channels_last):
    """A closure running N_BATCHES training steps of one configuration."""
    net = _new_net(n_channels, 0, (150, 150), (0, 1), torch.device("cpu"), dropout=dropout)
    fmt = torch.channels_last if channels_last else torch.contiguous_format
    net = net.to(memory_format=fmt)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, eps=1e-7)
    rng = np.random.default_rng(0)
    n = batch_size * N_BATCHES
    x = torch.from_numpy(rng.random((n, n_channels, 150, 150), dtype=np.float32))
    x = x.contiguous(memory_format=fmt)
    y = torch.from_numpy(rng.integers(0, 2, n))

    def steps():
        net.train()
        for lo in range(0, n, batch_size):
            loss = F.cross_entropy(net(x[lo : lo + batch_size]), y[lo : lo + batch_size])
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()

    return steps, n


def make_library_step(n_channels, batch_size):
    """The library's own loop (bit dropout, channels-last)."""
    dev = torch.device("cpu")
    net = _new_net(n_channels, 0, (150, 150), (0, 1), dev)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, eps=1e-7)
    rng = np.random.default_rng(0)
    n = batch_size * N_BATCHES
    x = torch.from_numpy(rng.random((n, n_channels, 150, 150), dtype=np.float32))
    x = x.contiguous(memory_format=torch.channels_last)
    y = torch.from_numpy(rng.integers(0, 2, n))
    order = torch.arange(n)
    return (lambda: _run_epoch(net, opt, x, None, y, order, batch_size, dev)), n, net


def time_eval(net, n_channels, n=64):
    """Inference seconds per sample (evaluation mode, batches of 64)."""
    x = torch.rand(n, n_channels, 150, 150).contiguous(memory_format=torch.channels_last)
    net.eval()
    with torch.inference_mode():
        net(x)
        t0 = time.perf_counter()
        net(x)
        return (time.perf_counter() - t0) / n


def matmul_peak(n: int = 1024, repeats: int = 5) -> float:
    """fp32 GEMM GFLOP/s on torch's current threads: the best of ``repeats`` n x n products."""
    a = torch.rand(n, n)
    b = torch.rand(n, n)
    torch.mm(a, b)  # warm-up
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        torch.mm(a, b)
        best = min(best, time.perf_counter() - t0)
    return 2 * n**3 / best / 1e9


def bench_cnn(n_channels, batch_size, peak_gflops):
    variants = {
        "before": make_step(n_channels, batch_size, dropout="stock", channels_last=False),
        "bits": make_step(n_channels, batch_size, dropout="bits", channels_last=False),
        "channels_last": make_step(n_channels, batch_size, dropout="stock", channels_last=True),
    }
    lib_step, n_lib, lib_net = make_library_step(n_channels, batch_size)
    variants["after"] = (lib_step, n_lib)
    for fn, _ in variants.values():
        fn()  # warm-up: oneDNN primitives, allocator
    times = {k: [] for k in variants}
    for _ in range(N_ROUNDS):
        for name, (fn, n) in variants.items():
            t0 = time.perf_counter()
            fn()
            times[name].append((time.perf_counter() - t0) / n)
    flops = train_flops(n_channels)
    print(
        f"\n{n_channels} input channels, batch {batch_size}: {flops / 1e9:.3f} GFLOP/sample/step"
    )
    out = {}
    for name, ts in times.items():
        med = float(np.median(ts))
        out[name] = med
        gflops = flops / med / 1e9
        print(
            f"  {name:14s} {1e3 * med:7.2f} ms/sample/step (min {1e3 * min(ts):6.2f})"
            f"  {1 / med:6.1f} samples/s  {gflops:6.1f} GFLOP/s"
            f"  {100 * gflops / peak_gflops:5.1f} % of the matmul peak"
        )
    print(f"  speed-up after/before: {out['before'] / out['after']:.2f}x")
    t_eval = time_eval(lib_net, n_channels)
    for name in ("before", "after"):
        row_s = 50 * (180 * out[name] + 60 * t_eval)
        print(f"  one table row ({name}): ~{row_s:.0f} s (50 epochs x 180 samples + 60 val)")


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
    n_threads = int(argv[1]) if len(argv) > 1 else 2
    batch_size = int(argv[2]) if len(argv) > 2 else 16
    torch.set_num_threads(n_threads)
    print(
        f"torch {torch.__version__}, {torch.get_num_threads()} threads, "
        f"mkldnn {torch.backends.mkldnn.is_available()}, CPU capability "
        f"{torch.backends.cpu.get_cpu_capability()}"
    )
    peak = matmul_peak()
    print(f"fp32 matmul peak (1024^3 GEMM, best of 5): {peak:.1f} GFLOP/s")
    for n_channels in (2, 8):
        bench_cnn(n_channels, batch_size, peak)
    bench_rf()


if __name__ == "__main__":
    main(sys.argv)
