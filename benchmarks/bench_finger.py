"""Benchmark of emulator.finger: FingerSensor.measure on a 30 s, 400 Hz scan.

Run ``python benchmarks/bench_finger.py``. A full 125 mm tile at 4000 px/m
(0.25 mm per pixel) with a procedural Y crack; a start -> end -> start scan of
75 mm each way at the Panda's 5 mm/s (30 s, 12,001 samples), plus the same
duration on the 2020 rig and on a textile-covered tile. Prints the median wall
time of a few repeats and the real-time factor. Never asserts on time.
"""

from __future__ import annotations

import time

import numpy as np

from emulator.finger import FingerSensor, line_trajectory, load_params
from emulator.surfaces import crack_surface, procedural_crack


def _time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def main(seed: int = 0, repeats: int = 5) -> None:
    params, setups = load_params()
    branches = procedural_crack("y", rng=seed)
    tiles = {
        kind: crack_surface(branches, surface_id=f"bench-{kind}", kind=kind, rng=seed)
        for kind in ("crack", "occluded_textile")
    }
    print(f"tile {tiles['crack'].shape} px at {tiles['crack'].px_per_m:.0f} px/m")
    header = ("setup", "tile", "samples", "scan_s", "wall_s", "x real time")
    print("{:<8} {:<17} {:>7} {:>6} {:>7} {:>11}".format(*header))
    cases = (("panda", "crack"), ("rig2020", "crack"), ("panda", "occluded_textile"))
    for name, kind in cases:
        setup = setups[name]
        length_m = 15.0 * setup.scan_speed_m_s  # 15 s out, 15 s back
        start = np.array([0.025, 0.0625])
        t, uv, z = line_trajectory(
            start,
            start + [length_m, 0.0],
            speed_m_s=setup.scan_speed_m_s,
            tip_z_m=setup.scan_tip_z_m,
            sample_rate_hz=params.sample_rate_hz,
            return_pass=True,
        )
        sensor = FingerSensor(params, setup, rng=seed)
        sensor.measure(tiles[kind], t_s=t, tip_uv_m=uv, tip_z_m=z, rng=seed)  # warm imports
        wall, _ = _time(
            lambda s=sensor, k=kind, t=t, uv=uv, z=z: s.measure(
                tiles[k], t_s=t, tip_uv_m=uv, tip_z_m=z, rng=seed
            ),
            repeats,
        )
        duration = float(t[-1] - t[0])
        print(
            f"{name:<8} {kind:<17} {len(t):>7} {duration:>6.1f} {wall:>7.3f} "
            f"{duration / wall:>11.0f}"
        )


if __name__ == "__main__":
    main()
