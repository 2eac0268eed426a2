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
    pd.set_option("display.width", 160)
    pd.set_option("display.max_rows", 100)
    real = read_palermo2020()
    t0 = time.perf_counter()
    emulated = emulate_palermo2020(n_repetitions=3, n_slides=12, seed=0)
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


if __name__ == "__main__":
    main()
