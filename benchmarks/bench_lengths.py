"""Branch lengths of the vision's graph against the true extents, tile by tile, no robot.

Run:  .venv/bin/python benchmarks/bench_lengths.py [n_yaws]   (default 3)

Each crack tile of the Panda set is rendered by the emulated camera, plain and at ``n_yaws``
yaws (:class:`emulator.world.World`, no robot, the default light), cropped around its
grooves, and turned into a graph by :func:`cracklib.vision.analyse` (the paper's method,
as the online loop runs it). Each branch is mapped back to the tile frame and matched
one-to-one to the true graph (:func:`cracklib.metrics.match_branches`, 3 mm); its length
(the simplified polyline plus the end caps, ``Branch.length_px`` through the camera's
scale) is compared with the true edge's extent (:meth:`emulator.truth.TruthGraph.extent_m`:
the centre line plus the rounded end at each free tip). Printed: the length MRE per tile,
the worst branches with the true edge's widths and ends, and how far each skeleton junction
lies from the nearest true junction (the medial axis of wide grooves moves it). No
classifier and no scan: this isolates the vision's share of notebook 70's length error.
Nothing passes or fails.

What comes out (measured 2026-12-22 on AMD EPYC, AVX2, 2 cores, 3 yaws, 17 s; 0.21): 69
one-to-one branches, MRE 18.0 %, bias -3.8 %. The simple tiles and crack-complex-1 read within
3 % (+2.5 %: the end caps), the Y tiles 5.4-9.4 %; crack-complex-2 (58 %) and -3 (23.5 %)
carry the rest. crack-complex-2: the skeleton's junction lies 16 mm from the true one, so
two 23.5 mm branches read 4.5-5.2 and 40.4-41.0 mm (length moves from one to the other).
crack-complex-3: its 11.0 mm spur (5.6 mm wide) reads 5.2-5.4 mm (-51 %): the skeleton's
junction sits 3.8 mm (median) from the true one, inside the spur, and a tip branch shorter
than 6 half-widths gets no end cap. Skeleton junctions of the Y tiles sit 2.5-5.1 mm from
the true ones (the medial axis of grooves 1.7-6.5 mm wide). A junction re-placed where the
arms' centre lines meet (fitted over each arm 2-6 half-widths out) took a prototype of this
benchmark from 17.7 to 11.9 % (closing note of 2026-12-22).
"""

from __future__ import annotations

import sys
import time

import numpy as np


def main(n_yaws: int = 3) -> None:
    from cracklib import vision
    from cracklib.metrics import match_branches
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile, tile_definition, tile_ids
    from emulator.world import World

    t0 = time.perf_counter()
    rows, junction_offsets = [], []
    crack_tiles = [t for t in tile_ids("panda") if tile_definition(t)["kind"] == "crack"]
    for tile in crack_tiles:
        surface = build_tile(tile)
        truth = surface.truth
        true_junctions = truth.vertices_m[truth.degree >= 3]
        for yaw in np.linspace(0.3, 0.3 + np.pi, n_yaws, endpoint=False):
            pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=float(yaw), top_z_m=surface.thickness_m,
                            size_m=surface.size_m)  # fmt: skip
            with World(surface, tile_pose=pose, with_robot=False) as world:
                image = world.render()
                grooves = np.vstack([b.points_m for b in surface.cracks])
                px = world.camera.world_to_pixel(pose.tile_to_world(grooves))
                (x0, y0), (x1, y1) = np.floor(px.min(0) - 12), np.ceil(px.max(0) + 12)
                x0, y0, x1, y1 = (max(int(v), 0) for v in (x0, y0, x1, y1))
                graph = vision.analyse(image[y0:y1, x0:x1], method="paper")
                offset = np.array([x0, y0], float)
                px_per_m = float(world.camera.px_per_m)

                def to_tile(p, world=world, pose=pose, offset=offset):
                    xyz = world.camera.pixel_to_world(np.atleast_2d(p) + offset, z_m=pose.top_z_m)
                    return pose.world_to_tile(xyz)

                measured = [to_tile(vision.branch_polyline(b)) for b in graph.branches]
                nodes = to_tile(graph.nodes_px) if len(graph.nodes_px) else np.zeros((0, 2))
            for v in np.flatnonzero(graph.node_degree >= 3):
                if len(true_junctions):
                    d = np.hypot(*(true_junctions - nodes[v]).T).min()
                    junction_offsets.append((tile, 1e3 * float(d)))
            if not measured or not truth.edges:
                continue
            match = match_branches(measured, [e.points_m for e in truth.edges], tol_m=3e-3)
            for i, j in match.pairs:
                true_m = truth.extent_m(j)
                got_m = graph.branches[i].length_px / px_per_m
                e = truth.edges[j]
                tips = int(np.sum(truth.degree[[e.start_vertex, e.end_vertex]] == 1))
                rows.append({"tile": tile, "yaw": float(yaw), "true mm": 1e3 * true_m,
                             "measured mm": 1e3 * got_m, "rel err": (got_m - true_m) / true_m,
                             "width mm": 1e3 * float(np.max(e.widths_m)),
                             "free tips": tips})  # fmt: skip
    import pandas as pd

    frame = pd.DataFrame(rows)
    frame["abs"] = frame["rel err"].abs()
    print(f"{len(crack_tiles)} tiles x {n_yaws} yaws, {len(frame)} one-to-one branches "
          f"({time.perf_counter() - t0:.0f} s)\n")  # fmt: skip
    per_tile = frame.groupby("tile", sort=False).agg(
        branches=("abs", "size"), mre_pct=("abs", "mean"), bias_pct=("rel err", "mean")
    )
    per_tile[["mre_pct", "bias_pct"]] *= 100
    print(per_tile.round(1).to_string())
    mre, bias = 100 * frame["abs"].mean(), 100 * frame["rel err"].mean()
    print(f"\nall: MRE {mre:.1f} %, bias {bias:+.1f} %")
    print("\nworst branches:")
    worst = frame.sort_values("abs", ascending=False).head(8)
    print(worst.drop(columns="abs").round(3).to_string(index=False))
    if junction_offsets:
        off = pd.DataFrame(junction_offsets, columns=["tile", "mm"])
        print("\nskeleton junction to the nearest true junction, mm (median, max per tile):")
        print(off.groupby("tile", sort=False)["mm"].agg(["median", "max"]).round(2).to_string())


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:2]))
