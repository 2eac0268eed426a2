"""Why the emulator-trained forest calls real bumps cracks: what its negatives look like.

Trains the Random Forest (FFT + DWT, 100 trees) on emulated Panda data and tests it on
the authors' real 2020 recordings, three times: with the Panda finger and tiles as
documented (P diffuse only: no real recording of that finger exists to fit a gloss term;
bumpy tiles of 0.3-0.8 mm domes); with the 2020 finger's fitted specular term
(``proximity_specular_*``) given to the Panda finger too; and with that gloss and bumpy
tiles as steep as the 2020 rig's bump (domes 1-2 mm high, sigma 2-4 mm). Prints F1,
precision, recall and the share of real slides called "crack" per surface kind. A
diagnostic of the sim-to-real rows of notebook 50, printed; nothing passes or fails.
Takes a few minutes (three Panda data sets of 150 scans per class).

Run:  .venv/bin/python benchmarks/bench_sim_to_real.py [--n-per-class 150]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from cracklib import tactile
from cracklib.metrics import classification_metrics
from cracklib.pipeline import experiments
from cracklib.pipeline.io import read_palermo2020
from emulator import acquire, finger, tiles

SPECULAR = (
    "proximity_specular_gain",
    "proximity_specular_tilt_deg",
    "proximity_specular_width_deg",
)


def _with_panda_gloss(load):
    def load_params(path=None):
        params, setups = load(path)
        gloss = {k: v for k, v in setups["rig2020"].finger_overrides if k in SPECULAR}
        panda = dataclasses.replace(setups["panda"], finger_overrides=tuple(sorted(gloss.items())))
        return params, {**setups, "panda": panda}

    return load_params


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-per-class", type=int, default=150)
    args = parser.parse_args()
    real = read_palermo2020()
    test = experiments.prepare_setup("real2020", real, with_images=False)
    kinds = np.array([r.meta["surface_kind"] for r in real])
    original = finger.load_params
    bumps = (tiles.BUMPY_HEIGHT_M, tiles.BUMPY_SIGMA_M)
    steep = ((1e-3, 2e-3), (2e-3, 4e-3))
    variants = (
        ("as documented (diffuse P, gentle bumpy tiles)", original, bumps),
        ("with the 2020 finger's gloss", _with_panda_gloss(original), bumps),
        ("with the gloss and bumpy tiles as steep as the 2020 bump", _with_panda_gloss(original),
         steep),
    )  # fmt: skip
    for name, loader, (heights, sigmas) in variants:
        finger.load_params = loader
        tiles.BUMPY_HEIGHT_M, tiles.BUMPY_SIGMA_M = heights, sigmas
        tiles._build.cache_clear()
        try:
            panda = acquire.make_dataset("panda", n_per_class=args.n_per_class, seed=0)
        finally:
            finger.load_params = original
            tiles.BUMPY_HEIGHT_M, tiles.BUMPY_SIGMA_M = bumps
            tiles._build.cache_clear()
        train = experiments.prepare_setup("panda", panda, with_images=False)
        print(f"== trained on the Panda data {name}")
        for sensors in ("P", "D1,2,3", "D2,3+P", "D1,2,3+P"):
            rf = tactile.fit_rf(
                experiments._xy(train.table, sensors, slice(None)), train.y, seed=0
            )
            p = np.asarray(rf.predict_proba(experiments._xy(test.table, sensors, slice(None))))
            p = p[:, 1] if p.ndim == 2 else p
            m = classification_metrics(test.y, p, threshold=0.5)
            called = ", ".join(f"{k} {100 * np.mean(p[kinds == k] >= 0.5):.0f} %"
                               for k in ("flat", "crack", "bump", "wavy"))  # fmt: skip
            print(
                f"  RF {sensors:9s} F1 {m['f1']:5.1f}  precision {m['precision']:5.1f}  "
                f"recall {m['recall']:5.1f}  | called crack: {called}"
            )
            if sensors == "P":
                # The feature the forest leans on most: its median per class, both data sets.
                x_train = experiments._xy(train.table, sensors, slice(None))
                x_test = experiments._xy(test.table, sensors, slice(None))
                j = int(np.argmax(rf.model.feature_importances_))
                tk = np.array([r.meta["truth"]["kind"] for r in panda])
                med = [f"emulated {k} {np.median(x_train[tk == k, j]):.1f}"
                       for k in ("flat", "bumpy", "crack")]  # fmt: skip
                med += [f"real {k} {np.median(x_test[kinds == k, j]):.1f}"
                        for k in ("flat", "crack", "bump", "wavy")]  # fmt: skip
                print(f"    most important P feature (column {j}), medians: " + ", ".join(med))


if __name__ == "__main__":
    main()
