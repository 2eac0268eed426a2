"""The emulated 2020 rig against the authors' real recordings: physical statistics.

Prints, per surface kind (flat, crack, bump, wavy), each statistic of
:data:`emulator.audit.STATISTICS` for the real slides (repetitions 1-3 in
``data/samples/palermo2020``) and for the emulated rig run on the same
protocol, the difference and whether it meets its tolerance (P fractions
within 0.10, levels within 10 %, D ranges, noise and the stick-slip ratio
within a factor 1.5), then the physical audit of the emulated slides and
the time to emulate them. Quality figures, printed; nothing passes or fails.

Run:  .venv/bin/python benchmarks/bench_rig2020.py
"""

from __future__ import annotations

import time

import pandas as pd

from cracklib.pipeline.io import read_palermo2020
from emulator import audit
from emulator.acquire import emulate_palermo2020


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--statistics-only",
        action="store_true",
        help="the summary statistics and the audit only (no two-sample test)",
    )
    args = ap.parse_args()
    pd.set_option("display.width", 200)
    pd.set_option("display.max_rows", 100)
    pd.set_option("display.max_colwidth", 200)
    real = read_palermo2020()
    t0 = time.perf_counter()
    emulated = emulate_palermo2020(n_repetitions=3, n_slides=12, seed=args.seed)
    seconds = time.perf_counter() - t0
    table = audit.compare_statistics(audit.signal_statistics(real),
                                     audit.signal_statistics(emulated))  # fmt: skip
    cols = ["surface_kind", "statistic", "real", "real_lo", "real_hi", "emulated",
            "difference", "rule", "within"]  # fmt: skip
    print(table[cols].round(3).to_string(index=False))
    print(f"\n{int(table['within'].sum())} of {len(table)} statistics within tolerance")
    print("not within:", ", ".join(f"{r.surface_kind} {r.statistic}"
                                   for r in table[~table["within"]].itertuples()))  # fmt: skip
    print("\nphysical audit of the emulated slides:")
    print(audit.audit_recordings(emulated).round(3).to_string(index=False))
    print(f"\n{len(emulated)} emulated slides in {seconds:.1f} s "
          f"({1000 * seconds / len(emulated):.0f} ms per 7 s slide)")  # fmt: skip
    if args.statistics_only:
        return
    t0 = time.perf_counter()
    two = audit.real_vs_emulated(real, emulated, n_jobs=-1, seed=args.seed)
    print(f"\ntwo-sample test, RF features, real vs emulated ({time.perf_counter() - t0:.0f} s):")
    print(two.drop(columns=["separating", "null_q95"]).round(3).to_string(index=False))
    print(
        f"mean AUC {two['auc'].mean():.3f}; control mean {two['auc_control'].mean():.3f}, "
        f"worst {two['auc_control_max'].max():.3f}"
    )
    print(two[["kind", "sensors", "separating"]].to_string(index=False))
    track = pd.concat(
        [
            audit.track_statistics(real).assign(source="real"),
            audit.track_statistics(emulated).assign(source="emulated"),
        ]
    )
    print("\nlocked to the track (5-20 Hz) and the out/back shift, means over recordings:")
    print(
        track.groupby(["kind", "source"], sort=False)[
            ["P_locked", "D1_locked", "D2_locked", "D3_locked", "pass_shift_mm"]
        ]
        .mean()
        .round(2)
    )
    diff = audit.spectra_difference(audit.spectra(real), audit.spectra(emulated))
    print("\nspectra, emulated - real (dB):")
    print(
        diff.pivot_table(
            index=["kind", "channel"], columns="band", values="difference_db", sort=False
        )
        .round(1)
        .to_string()
    )
    print("\nelectronic noise fitted on the real flat slides (above 40 Hz, MA(1)):")
    print(audit.fit_noise(real).round(3).to_string(index=False))


if __name__ == "__main__":
    main()
