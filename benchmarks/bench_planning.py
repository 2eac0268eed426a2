"""Benchmark of cracklib.planning: exact, brute-force and heuristic path solvers.

Run ``python benchmarks/bench_planning.py``. Prints a table of wall-clock times
(median of a few repeats) and, for the heuristic, the ratio of the path cost to
the minimum-spanning-tree lower bound. Never asserts on time.
"""

from __future__ import annotations

import time

import numpy as np

from cracklib.planning.exploration import plan_exploration
from cracklib.planning.nodes import ScanNode
from cracklib.planning.raster import raster_plan
from cracklib.planning.route import mst_length, plan_path
from cracklib.planning.timing import TimeModel


def _time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def main(seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    rows = []
    for n in (8, 9, 10, 12):
        pts = rng.random((n, 2))
        methods = ("exact", "brute_force") if n <= 9 else ("exact",)
        for method in methods:
            dt, plan = _time(lambda p=pts, m=method: plan_path(p, method=m), repeats=5)
            rows.append((n, method, dt, plan.cost / mst_length(pts)))
    for n in (50, 200, 1000):
        pts = rng.random((n, 2))
        dt, plan = _time(lambda p=pts: plan_path(p, method="heuristic", rng=seed), repeats=3)
        rows.append((n, "heuristic", dt, plan.cost / mst_length(pts)))

    print(f"{'n':>5}  {'method':<12} {'time_s':>9}  {'cost/MST':>8}")
    for n, method, dt, ratio in rows:
        print(f"{n:>5}  {method:<12} {dt:>9.4f}  {ratio:>8.3f}")

    tm = TimeModel()
    print()
    print("Time model:", tm)
    print(f"one branch, 30 mm scan     : {tm.scan_duration_s(0.03):7.1f} s")
    for pattern in ("meander", "scans"):
        r = raster_plan(0.125, n_lines=10, pattern=pattern, time_model=tm)
        print(f"raster 125 mm, 10 lines, {pattern:<7}: {r.duration_s:7.1f} s")

    # An exploration of 6 random nodes on a 125 mm tile (1 px = 0.25 mm).
    mids = rng.random((6, 2)) * 500
    angles = rng.uniform(0, np.pi, 6)
    nodes = []
    for i, (m, a) in enumerate(zip(mids, angles, strict=True)):
        nrm = np.array([np.cos(a), np.sin(a)])
        nodes.append(ScanNode(i, m, m - 60 * nrm, m + 60 * nrm, nrm, 60.0))

    def to_world(px):
        return np.column_stack([px * 2.5e-4, np.zeros(len(px))])

    for choose in (False, True):
        p = plan_exploration(nodes, to_world=to_world, choose_direction=choose)
        print(
            f"6 nodes, choose_direction={choose!s:<5}: travel {p.travel_m * 1e3:6.1f} mm, "
            f"saving {p.direction_saving_m * 1e3:5.1f} mm, duration {p.duration_s:6.1f} s"
        )


if __name__ == "__main__":
    main()
