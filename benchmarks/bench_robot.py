"""Benchmark of the emulator's scene, robot kinematics and camera, on one core.

Run ``python benchmarks/bench_robot.py``. Prints the world build time, the
median camera render time (640 x 480, tiny renderer), IK solves per second
(cold from the home pose, and warm-started 1 mm steps as along a path), and
the wall time of the robot part of one 30 s node scan (IK joint log plus the
400 Hz commanded tip stream) with its real-time factor. The emulator's goal is
>= 30x real time for the whole 30 s scan, so this part should stay well under
0.5 s. Never asserts on time.
"""

from __future__ import annotations

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import time  # noqa: E402

import numpy as np  # noqa: E402

from emulator.surfaces import crack_surface, procedural_crack  # noqa: E402
from emulator.world import World  # noqa: E402

N_REPEATS = 5


def median_s(fn, repeats=N_REPEATS) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    surface = crack_surface(procedural_crack("y", rng=0), surface_id="bench", rng=0)
    t0 = time.perf_counter()
    world = World(surface)
    build_s = time.perf_counter() - t0
    panda = world.panda
    print(f"surface maps {surface.shape}, heightfield step {world.scene.heightfield_step_m} m")
    print(f"world build (scene, heightfield, texture, Panda): {build_s * 1000:.0f} ms")

    render_s = median_s(world.render)
    print(f"camera render 640 x 480 (tiny renderer): {render_s * 1000:.1f} ms per image")

    home = panda.joints
    targets = world.tile_pose.tile_to_world(
        np.random.default_rng(0).uniform(0.01, 0.115, (100, 2)), 0.01
    )
    t0 = time.perf_counter()
    for xyz in targets:
        panda.ik(xyz, yaw_rad=0.5, initial_joints=home)
    cold = len(targets) / (time.perf_counter() - t0)
    q = panda.ik(targets[0], yaw_rad=0.5)
    path = targets[0] + np.outer(np.arange(1, 201) * 1e-3, [0.0, 1.0, 0.0]) * 0.5
    t0 = time.perf_counter()
    for xyz in path:
        q = panda.ik(xyz, yaw_rad=0.5, initial_joints=q)
    warm = len(path) / (time.perf_counter() - t0)
    print(f"IK solves per second: {cold:.0f} cold (from home), {warm:.0f} warm (0.5 mm steps)")

    # One node scan of 30 s: 25 mm approach at 10 mm/s (x2), 1 s dwell, 30 mm at 2.5 mm/s (x2).
    start = world.tile_pose.tile_to_world([[0.05, 0.06]])[0]
    end = world.tile_pose.tile_to_world([[0.08, 0.06]])[0]
    kwargs = dict(scan_speed_m_s=0.0025, vertical_speed_m_s=0.01, dwell_s=1.0)
    n0 = panda.n_ik_solves
    times = []
    for _ in range(N_REPEATS):
        t0 = time.perf_counter()
        traj = panda.scan(0.025, start, end, **kwargs)
        times.append(time.perf_counter() - t0)
    scan_s = float(np.median(times))
    solves = (panda.n_ik_solves - n0) / N_REPEATS
    print(
        f"30 s node scan, robot part: {scan_s * 1000:.0f} ms wall for {traj.duration_s:.2f} s "
        f"simulated ({traj.n_samples} tip samples, {len(traj.joints)} joint-log entries, "
        f"{solves:.0f} IK solves) -> {traj.duration_s / scan_s:.0f}x real time"
    )
    world.close()


if __name__ == "__main__":
    main()
