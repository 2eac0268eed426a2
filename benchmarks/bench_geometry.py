"""The online model's geometry MREs on a profile's explorations, without the CNN trainings.

Run:  .venv/bin/python benchmarks/bench_geometry.py [profile] [seed] [noise draws] [models]
      (default: paper 0 0 and the profile's online model)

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

``noise draws`` > 0 explores the same scenes again (same detector, placements and forest)
with that many other noise roots (``run_explorations``' ``rng``; not cached, each costs
about what the first exploration did) and prints every draw's MREs: how much of each
figure the sensor's noise alone moves, the spread a verdict on one seed has to beat.

``models`` (comma-separated, e.g. ``RF,RF-level``) scores every draw with each of those
models on the online sensors (notebook 50's model seed 0 on the same training data): the
explorations are shared, so the models are compared on the same scans.
"""

from __future__ import annotations

import copy
import json
import sys
import time

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from cracklib import metrics, tactile  # noqa: E402
from cracklib.pipeline import experiments, paths, report  # noqa: E402
from cracklib.pipeline.datasets import run_explorations  # noqa: E402
from cracklib.pipeline.suite import load_profiles  # noqa: E402
from emulator.rig import modality_runs  # noqa: E402

#: Notebook 60's cells that lead to the explorations, in order.
CELLS = ("dd5b6477", "32ee4615", "e387c75f", "820f49f5", "calibration-60", "e83b3293")
#: Mixed into the other noise draws' seeds (never the suite's own root).
NOISE_DRAW_SALT = 2026


def main(profile: str = "paper", seed: str | int = 0, noise_draws: str | int = 0,
         models: str = "") -> None:  # fmt: skip
    nb = json.loads((paths.ROOT / "notebooks" / "60_online_experiment.ipynb").read_text())
    cells = {c.get("id"): "".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"}
    prof = load_profiles()[profile]
    overrides = {**prof.get("all", {}), **prof.get("60_online_experiment", {})}
    ns: dict = {}
    t0 = time.perf_counter()
    for cid in CELLS:
        if cid == CELLS[-1]:  # the scenes' draws start here: kept for the other noise draws
            before = copy.deepcopy(ns["rng"])
        exec(compile(cells[cid], f"60:{cid}", "exec"), ns)  # noqa: S102 - the notebook's own code
        if cid == "dd5b6477":  # the parameters cell: the profile's values, as papermill injects
            ns.update(overrides)
            ns["seed"] = int(seed)
            ns["rng"] = np.random.default_rng(ns["seed"])
    print(f"notebook 60 to its explorations: {time.perf_counter() - t0:.0f} s")
    ls = tactile.calibrate_line_spread(ns["calibration"])
    c = ls.as_dict()
    print(f"line-spread: scale {1e3 * c['scale_m']:.2f} mm, shape {c['shape']:.2f}, offset "
          f"{1e3 * c['offset_m']:+.2f} mm, scatter {1e3 * c['noise_m']:.2f} mm, resolution "
          f"{1e3 * c['resolution_m']:.2f} mm ({c['n_scans']} scans)")  # fmt: skip
    print(ls.table().round(2).to_string(index=False))
    sensors = ns["online_sensors"]
    nets = {m: experiments.trained_model(m, sensors, 0, ns["train"], epochs=ns["epochs"])[0]
            for m in (models.split(",") if models else [ns["online_model"]])}  # fmt: skip

    def score(online, ex, draw, verbose):
        return [{"draw": draw, "model": m, **_score(ns, online, ex, ls, profile, m, net,
                                                    verbose=verbose)}
                for m, net in nets.items()]  # fmt: skip

    rows = score(ns["online"], ns["explorations"], 0, True)
    for k in range(1, int(noise_draws) + 1):
        t1 = time.perf_counter()
        rng = copy.deepcopy(before)
        counts = {n: ns[n] for n in ("n_orientations", "n_multi", "n_occluded", "n_painted")}
        runs = modality_runs(**counts, rng=rng)
        online, ex = run_explorations(
            runs, detector=ns["detector"], classify=ns["classify"], progress=False,
            rng=np.random.default_rng([ns["seed"], NOISE_DRAW_SALT, k]),
            noise_scale=ns["emulator_noise"],
        )  # fmt: skip
        rows += score(online, ex, k, False)
        print(f"noise draw {k}: {time.perf_counter() - t1:.0f} s")
    if len(rows) > 1:
        table = pd.DataFrame(rows).set_index(["model", "draw"]).sort_index()
        print(f"\nthe same scenes, {int(noise_draws) + 1} noise draws (MRE %; draw 0 is the "
              f"suite's):")  # fmt: skip
        print(table.round(2).to_string())
        print("mean, sd over draws (beside the branches' sd over draws, the bootstrap's sd over")
        print("cracks of one draw, from its 95 % interval):")
        print(table.groupby(level="model").agg(["mean", "std"]).T.round(2).to_string())
    print(f"\n{time.perf_counter() - t0:.0f} s in all")


def _score(ns, online, ex, ls, profile, model, net, *, verbose) -> dict:
    """A model's MREs on one exploration set; with ``verbose`` every breakdown."""
    online = [r for r in online if not r.meta["modality"].startswith("3")]
    ex = ex[~ex.modality.str.startswith("3")]
    true_branches = dict(zip(ex["exploration"], ex["true branches"], strict=True))
    nodes = tactile.characterise_nodes(online, line_spread=ls)
    data = experiments.prepare_setup("online", online, with_images=False)
    sensors = ns["online_sensors"]
    decided = experiments.predict(model, net, sensors, data) >= 0.5
    counted = metrics.branch_count_per_crack(nodes, decided)
    oracle = metrics.branch_count_per_crack(nodes, (nodes.label == "crack").to_numpy())
    both = counted.merge(oracle[["detection", "counted", "rel_err"]], on="detection",
                         suffixes=("", " (true labels)"))  # fmt: skip
    cr = nodes[(nodes.label == "crack") & decided]
    iv = pd.DataFrame(report.geometry_intervals(nodes, decided, true_branches=true_branches,
                                                seed=ns["seed"]))  # fmt: skip
    out = dict(zip(iv["quantity"], iv["mean"], strict=True))
    row = iv.set_index("quantity").loc["branches"]
    out["branches: bootstrap sd"] = (row["high"] - row["low"]) / 3.92  # its 95 % interval's
    out["branches (true labels)"] = 100 * both["rel_err (true labels)"].mean()
    crack = (nodes.label == "crack").to_numpy()
    width_mm = 1e3 * nodes.true_width_m.to_numpy()
    for name, lo, hi in (("<= 2 mm", 0, 2), ("2-3 mm", 2, 3), ("> 3 mm", 3, np.inf)):
        out[f"recall {name}"] = 100 * decided[crack & (width_mm > lo) & (width_mm <= hi)].mean()
    if not verbose:
        return out
    mre = metrics.geometry_mre(nodes, decided, true_branches=true_branches)
    n_crack = int((nodes.label == "crack").sum())
    print(f"\n{model} {sensors}, {mre['confirmed']} nodes confirmed of {len(nodes)} "
          f"({n_crack} across a crack), profile {profile}")  # fmt: skip
    print(iv[["quantity", "mean", "low", "high", "n_units"]].round(1).to_string(index=False))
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
    units = both.rel_err.sum()
    print(
        f"\nbranch count per detection: {100 * both.rel_err.mean():.1f} % over {len(both)} "
        f"detections ({units:.2f} units of relative error); with every node's true label "
        f"{out['branches (true labels)']:.1f} %; the detections off by the most:"
    )
    print(both.sort_values("rel_err", ascending=False).head(8).round(2).to_string(index=False))
    return out


if __name__ == "__main__":
    main(*sys.argv[1:5])
