"""The online model's geometry MREs on a profile's explorations, without the CNN trainings.

Run:  .venv/bin/python benchmarks/bench_geometry.py [profile] [seed]   (default: paper 0)

Notebook 60's own cells up to its explorations (the detector, the online forest, the
calibration print's scans, the explorations: all cached, so a second run costs seconds),
then notebook 70's computations for the online model only (RF D1,2+P): the line-spread
fitted to the calibration scans, every node characterised, and the MREs of both
protocols with their bootstrap intervals over cracks. ``seed`` is notebook 60's (its
``-p seed=`` in a suite run: scenes, placements, the detector's and the forest's data).
The notebooks themselves also score the 12 CNN / M-CNN rows, which need notebook 50's
trainings (on two AVX2 cores about 40 minutes); the online model's figures do not depend
on them. Prints the calibration table, the MREs, the width results, where the length
errors lie (by topology and by true length) and the branch count per detection: the
forest's count beside the count with every node's true label as the decision (what
vision's graph alone gets wrong). Never asserts.
"""

from __future__ import annotations

import json
import sys
import time

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from cracklib import metrics, tactile  # noqa: E402
from cracklib.pipeline import experiments, paths, report  # noqa: E402
from cracklib.pipeline.suite import load_profiles  # noqa: E402

#: Notebook 60's cells that lead to the explorations, in order.
CELLS = ("dd5b6477", "32ee4615", "e387c75f", "820f49f5", "calibration-60", "e83b3293")


def main(profile: str = "paper", seed: str | int = 0) -> None:
    nb = json.loads((paths.ROOT / "notebooks" / "60_online_experiment.ipynb").read_text())
    cells = {c.get("id"): "".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"}
    prof = load_profiles()[profile]
    overrides = {**prof.get("all", {}), **prof.get("60_online_experiment", {})}
    ns: dict = {}
    t0 = time.perf_counter()
    for cid in CELLS:
        exec(compile(cells[cid], f"60:{cid}", "exec"), ns)  # noqa: S102 - the notebook's own code
        if cid == "dd5b6477":  # the parameters cell: the profile's values, as papermill injects
            ns.update(overrides)
            ns["seed"] = int(seed)
            ns["rng"] = np.random.default_rng(ns["seed"])
    print(f"notebook 60 to its explorations: {time.perf_counter() - t0:.0f} s")
    online = [r for r in ns["online"] if not r.meta["modality"].startswith("3")]
    ex = ns["explorations"]
    ex = ex[~ex.modality.str.startswith("3")]
    true_branches = dict(zip(ex["exploration"], ex["true branches"], strict=True))
    ls = tactile.calibrate_line_spread(ns["calibration"])
    c = ls.as_dict()
    print(f"line-spread: scale {1e3 * c['scale_m']:.2f} mm, shape {c['shape']:.2f}, offset "
          f"{1e3 * c['offset_m']:+.2f} mm, scatter {1e3 * c['noise_m']:.2f} mm, resolution "
          f"{1e3 * c['resolution_m']:.2f} mm ({c['n_scans']} scans)")  # fmt: skip
    print(ls.table().round(2).to_string(index=False))
    nodes = tactile.characterise_nodes(online, line_spread=ls)
    data = experiments.prepare_setup("online", online, with_images=False)
    model, sensors = ns["online_model"], ns["online_sensors"]
    decided = experiments.predict(model, ns["online_net"], sensors, data) >= 0.5
    mre = metrics.geometry_mre(nodes, decided, true_branches=true_branches)
    iv = pd.DataFrame(report.geometry_intervals(nodes, decided, true_branches=true_branches,
                                                seed=ns["seed"]))  # fmt: skip
    n_crack = int((nodes.label == "crack").sum())
    print(f"\n{model} {sensors}, {mre['confirmed']} nodes confirmed of {len(nodes)} "
          f"({n_crack} across a crack), profile {profile}")  # fmt: skip
    print(iv[["quantity", "mean", "low", "high", "n_units"]].round(1).to_string(index=False))
    cr = nodes[(nodes.label == "crack") & decided]
    print("\nwidths over the confirmed crack nodes (MRE %, no width %):")
    for m in ("paper", "half", "calibrated"):
        print(f"  {m:>10}: {100 * cr[f'rel_err_width_{m}'].mean():5.1f}  "
              f"{100 * cr[f'width_{m}_m'].isna().mean():5.1f}")  # fmt: skip
    print("  reasons:", cr["width_calibrated_reason"].str.split(":").str[0]
          .replace("", "width").value_counts().to_dict())  # fmt: skip
    print("\nlength: relative error by topology (%)")
    topo = cr.groupby(cr.topology.fillna("none"))
    print((100 * topo["rel_err_length"].agg(["mean", "median"])).round(1)
          .assign(nodes=topo.size()).to_string())  # fmt: skip
    one = cr[cr.topology == "one-to-one"]
    signed = one.length_m / one.true_length_m - 1
    bins = pd.cut(one.true_length_m * 1e3, [0, 12, 20, 40, 80, 200])
    print("one-to-one, signed error by true length (mm, %):")
    print((100 * signed.groupby(bins, observed=True).agg(["count", "mean", "median"])).round(1)
          .assign(count=signed.groupby(bins, observed=True).size()).to_string())  # fmt: skip
    big = cr[cr.rel_err_length > 0.3]
    tiles = pd.Series([r.meta.get("tile_id") for r in online], index=nodes.index)[big.index]
    share = 100 * big.rel_err_length.sum() / cr.rel_err_length.sum()
    print(f"{len(big)} nodes beyond 30 % carry {share:.0f} % of the length MRE's sum; by tile: "
          f"{tiles.value_counts().to_dict()}")  # fmt: skip
    counted = metrics.branch_count_per_crack(nodes, decided)
    oracle = metrics.branch_count_per_crack(nodes, (nodes.label == "crack").to_numpy())
    both = counted.merge(oracle[["detection", "counted", "rel_err"]], on="detection",
                         suffixes=("", " (true labels)"))  # fmt: skip
    units = both.rel_err.sum()
    print(
        f"\nbranch count per detection: {100 * both.rel_err.mean():.1f} % over {len(both)} "
        f"detections ({units:.2f} units of relative error); with every node's true label "
        f"{100 * both['rel_err (true labels)'].mean():.1f} %; the detections off by the most:"
    )
    print(both.sort_values("rel_err", ascending=False).head(8).round(2).to_string(index=False))
    print(f"\n{time.perf_counter() - t0:.0f} s in all")


if __name__ == "__main__":
    main(*sys.argv[1:3])
