"""Benchmark of the emulator end to end: scans, data sets, camera.

Run ``python benchmarks/bench_emulator.py [--full]``. Prints the real-time
factor of a node scan (robot kinematics and the 400 Hz finger stream
together; goal >= 30x on one core), the emulated time of the paper's raster
scan of a tile, the camera's render time, and the wall time to generate the
data sets (``--full``: the default 150 acquisitions per class per setup;
otherwise 20, scaled). Never asserts on time.
"""

from __future__ import annotations

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from cracklib.planning.raster import raster_plan  # noqa: E402
from emulator import acquire  # noqa: E402
from emulator.finger import FingerSensor, load_params  # noqa: E402
from emulator.tiles import build_tile  # noqa: E402
from emulator.world import World  # noqa: E402


def main(full: bool) -> None:
    params, setups = load_params()
    surface = build_tile("crack-y-1")
    t0 = time.perf_counter()
    world = World(surface)
    print(f"world build (125 mm tile, 0.25 mm maps, robot): {time.perf_counter() - t0:.2f} s")
    sensor = FingerSensor(params, setups["panda"], rng=0)
    centre = world.tile_pose.tile_to_world([[0.0625, 0.0625]])[0]
    start, end = centre - [0.015, 0, 0], centre + [0.015, 0, 0]
    acquire.record_scan(world, sensor, start_m=start, end_m=end, rng=0)  # warm-up
    times, sim = [], []
    for k in range(5):
        c0 = world.clock_s
        t0 = time.perf_counter()
        acquire.record_scan(world, sensor, start_m=start, end_m=end, rng=k)
        times.append(time.perf_counter() - t0)
        sim.append(world.clock_s - c0)
    wall = float(np.median(times))
    rtf = sim[0] / wall
    print(f"node scan: {sim[0]:.1f} s simulated in {wall * 1000:.0f} ms -> {rtf:.0f}x real time")

    corner = world.tile_pose.tile_to_world([[0.0, 0.125]])[0]
    raster = raster_plan(0.125, origin_m=(corner[0], corner[1] - 0.125, corner[2]))
    t0 = time.perf_counter()
    run = acquire.run_raster(world, sensor, raster, rng=0)
    wall = time.perf_counter() - t0
    print(f"raster scan (10 lines): {run.robot_time_s / 60:.1f} min simulated in {wall:.1f} s "
          f"-> {run.robot_time_s / wall:.0f}x real time")  # fmt: skip

    world.render()
    t0 = time.perf_counter()
    for _ in range(3):
        world.render()
    render_ms = (time.perf_counter() - t0) / 3 * 1000
    print(f"camera render (640 x 480, tiny renderer): {render_ms:.0f} ms")
    world.close()

    n = 150 if full else 20
    for setup in ("panda", "rig2020"):
        t0 = time.perf_counter()
        recs = acquire.make_dataset(setup, n_per_class=n, seed=0)
        wall = time.perf_counter() - t0
        scale = "" if full else f" (x{150 / n:.1f} for the default 150: ~{wall * 150 / n:.0f} s)"
        print(f"data set {setup}: {len(recs)} acquisitions in {wall:.1f} s{scale}")


if __name__ == "__main__":
    main("--full" in sys.argv)
