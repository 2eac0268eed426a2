"""Benchmark of cracklib.tactile.signals and cracklib.tactile.features on one core.

Run ``python benchmarks/bench_features.py [n_acquisitions] [--sweep]``. Synthetic
4-channel, 5 s acquisitions at 400 Hz with timing jitter (lengths vary by a
few samples, as real scans do). Prints acquisitions per second for

- the RF features: preprocess + FFT + DWT (db11) + peak statistics;
- the CNN images: preprocess + CWT (cgau1, 150 scales) + spectrogram + resize;

and a breakdown, including PyWavelets' own ``pywt.cwt`` at 800 Hz (what
cracklib's CWT reproduces) and at 200 Hz for reference. With ``--sweep``,
also the wall-clock time of the discrete and continuous wavelet sweeps over
300 acquisitions of 5-12 s (every wavelet of every family). Never asserts
on time.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from cracklib.tactile.features import feature_table  # noqa: E402
from cracklib.tactile.images import cnn_images_many  # noqa: E402
from cracklib.tactile.signals import preprocess_many  # noqa: E402
from cracklib.tactile.transforms import _cwt_apply, _cwt_bank  # noqa: E402
from cracklib.types import CHANNELS, Recording  # noqa: E402


def make_recordings(
    n: int, *, duration_s: float | tuple[float, float] = 5.0, seed: int = 0
) -> list[Recording]:
    """Flat-with-noise and dip (crack-like) scans, 400 Hz with jitter."""
    rng = np.random.default_rng(seed)
    lo, hi = (duration_s, duration_s) if np.isscalar(duration_s) else duration_s
    out = []
    for i in range(n):
        m = int(rng.uniform(lo, hi) * 400) + int(rng.integers(-4, 5))
        t = np.arange(m) / 400.0 + rng.normal(0, 2e-5, m)
        t.sort()
        crack = i % 2
        dip = crack * np.exp(-(((t - t[-1] / 2) / 0.08) ** 2))
        chans = {c: 500 + rng.normal(0, 2, m) - 40 * dip for c in CHANNELS}
        meta = {"acquisition_id": f"a{i:04d}", "label": "crack" if crack else "no_crack"}
        out.append(Recording(t, chans, meta))
    return out


def _best(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(n: int = 100) -> None:
    recs = make_recordings(n)
    feature_table(recs[:2])  # imports and first-call costs out of the way
    cnn_images_many(recs[:2])

    t_pre = _best(lambda: preprocess_many(recs))
    processed = preprocess_many(recs)
    t_rf = _best(lambda: feature_table(recs))
    t_rf_only = _best(lambda: feature_table(processed))
    t_cnn = _best(lambda: cnn_images_many(recs))
    t_cnn_only = _best(lambda: cnn_images_many(processed))

    import pywt

    x800 = np.stack([processed[0].derivative[c] for c in CHANNELS])
    x200 = x800[:, ::4]
    freqs = np.geomspace(30.0, 1.0, 150)
    bank = _cwt_bank("cgau1", freqs, 800.0)
    s800 = pywt.frequency2scale("cgau1", freqs / 800.0)
    s200 = pywt.frequency2scale("cgau1", freqs / 200.0)
    t_pywt800 = _best(lambda: pywt.cwt(x800, s800, "cgau1", method="fft", axis=-1), 2)
    t_pywt200 = _best(lambda: pywt.cwt(x200, s200, "cgau1", method="fft", axis=-1), 3)
    t_ours = _best(lambda: [_cwt_apply(bank, x800, 4) for _ in range(10)]) / 10
    t_ours32 = _best(lambda: [_cwt_apply(bank, x800, 4, np.complex64) for _ in range(10)]) / 10
    t_ours_full = _best(lambda: _cwt_apply(bank, x800, 1), 2)

    print(f"{n} synthetic 4-channel acquisitions of 5 s at 400 Hz, one core")
    print(f"{'stage':<52} {'ms/acq':>8} {'acq/s':>8}")
    rows = [
        ("preprocess (400->800 Hz, Butterworth, derivative)", t_pre / n),
        ("RF features: preprocess + FFT + DWT + peak stats", t_rf / n),
        ("  FFT + DWT + peak stats only (preprocessed)", t_rf_only / n),
        ("CNN images: preprocess + CWT + spectrogram + resize", t_cnn / n),
        ("  CWT + spectrogram + resize only (preprocessed)", t_cnn_only / n),
        ("  CWT 150 scales, 800 Hz kernels, 200 Hz cols, c128", t_ours),
        ("  CWT 150 scales, 800 Hz kernels, 200 Hz cols, c64", t_ours32),
        ("  CWT 150 scales, 800 Hz kernels, 800 Hz columns", t_ours_full),
        ("  pywt.cwt 150 scales at 800 Hz, method='fft'", t_pywt800),
        ("  pywt.cwt 150 scales at 200 Hz, method='fft'", t_pywt200),
    ]
    for name, dt in rows:
        print(f"{name:<52} {dt * 1e3:>8.2f} {1.0 / dt:>8.1f}")


def sweep(n: int = 300) -> None:
    from cracklib.tactile.selection import wavelet_list, wavelet_sweep

    recs = preprocess_many(make_recordings(n, duration_s=(5.0, 12.0), seed=1))
    for kind in ("discrete", "continuous"):
        names = wavelet_list(kind)
        t0 = time.perf_counter()
        table = wavelet_sweep(recs, kind=kind, rng=0, progress=False)
        dt = time.perf_counter() - t0
        print(
            f"{kind} sweep: {len(names)} wavelets x {n} acquisitions (5-12 s), "
            f"5-fold RF: {dt:.1f} s ({dt / len(names):.2f} s per wavelet); "
            f"best {table.wavelet[0]} F1 {table.f1_mean[0]:.3f}"
        )


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 100)
    if "--sweep" in sys.argv:
        sweep()
