"""The sensitivity sweep: RF-only verdicts, the physics overrides' data path, the summary."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest

from cracklib.pipeline import batch, datasets, io, paths, report, sensitivity
from emulator import acquire

SUBSETS = ("P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P")
COL = "50_model_training.rf_verdicts."


# ---------------------------------------------------------------------------
# rf_verdicts
# ---------------------------------------------------------------------------
def cross_table(rf=86.0, rf_d=40.0, time=60.0, cnn=70.0, cnn_d=75.0, **rf_rows):
    """A cross-setup summary: RF (every subset), RF-time (with P), CNN and M-CNN."""
    rows = []
    for s in SUBSETS:
        f1 = rf_rows.get(s.replace(",", "").replace("+", "_"), rf_d if s == "D1,2,3" else rf)
        rows.append({"model": "RF", "sensors": s, "f1_mean": f1, "f1_std": 1.0})
        for m in ("CNN", "M-CNN"):
            rows.append({"model": m, "sensors": s, "f1_mean": cnn_d if s == "D1,2,3" else cnn,
                         "f1_std": 4.0})  # fmt: skip
        if s != "D1,2,3" and time is not None:
            rows.append({"model": "RF-time", "sensors": s, "f1_mean": time, "f1_std": 2.0})
    return rows


def real_rows(balanced, model="RF", train="panda"):
    """Notebook 50's transfer-matrix rows (one) on the real recordings."""
    return [{"train": train, "model": model, "sensors": "D2,3+P", "balanced_accuracy": balanced,
             "f1": 70.0, "f1_paper_balance": 80.0, "recall": 99.0, "precision": 70.0,
             "accuracy": 80.0}]  # fmt: skip


def test_rf_verdicts_hold_on_rf_rows_alone():
    cross = cross_table()
    v = sensitivity.rf_verdicts(cross, real_rows(90.0))
    assert v == {"d_only_generalise_worst": "reproduced", "p_fixes_d_only": "reproduced",
                 "time_features_degrade": "reproduced", "sim_to_real": "reproduced"}  # fmt: skip
    # The CNN rows (whose D1,2,3 beats their D+P) fail the all-model findings, not RF's.
    full = {f["id"]: f["verdict"] for f in report.offline_findings(cross)}
    assert (
        full["d_only_generalise_worst"] == "not reproduced"
        and full["p_fixes_d_only"] == "not reproduced"
    )
    # Without the CNN rows the same RF verdicts.
    rf_only = [r for r in cross if r["model"] in ("RF", "RF-time")]
    assert sensitivity.rf_verdicts(rf_only, real_rows(90.0)) == v
    assert list(v) == list(sensitivity.VERDICTS)


@pytest.mark.parametrize(
    ("change", "finding"),
    [
        ({"rf_d": 90.0}, "d_only_generalise_worst"),  # D1,2,3 above the lowest with P
        ({"P": 85.0, "rf_d": 85.5}, "d_only_generalise_worst"),  # just above the P row
        ({"D12_P": 49.0}, "p_fixes_d_only"),  # a D+P subset within 10 of D1,2,3
        ({"D123_P": 50.0}, "p_fixes_d_only"),  # exactly +10 is not more than 10
        ({"time": 81.5}, "time_features_degrade"),  # within 5 of RF
    ],
)
def test_rf_verdicts_flip(change, finding):
    before = sensitivity.rf_verdicts(cross_table())
    after = sensitivity.rf_verdicts(cross_table(**change))
    assert before[finding] == "reproduced" and after[finding] == "not reproduced"
    others = {k for k in sensitivity.VERDICTS if k != finding} - {"sim_to_real"}
    if finding != "d_only_generalise_worst":  # a D1,2,3 row that high also fails P's fix
        assert all(after[k] == "reproduced" for k in others)


def test_rf_verdicts_boundaries_and_missing_rows():
    # D1,2,3 equal to the lowest with P still "generalises worst" (<=).
    verdicts = sensitivity.rf_verdicts(cross_table(P=60.0, rf_d=60.0))
    assert verdicts["d_only_generalise_worst"] == "reproduced"
    assert sensitivity.rf_verdicts(cross_table(time=None))["time_features_degrade"] is None
    assert sensitivity.rf_verdicts(cross_table())["sim_to_real"] is None
    # The paper's row implies balanced accuracy 87.21 (transfer.paper_balance).
    assert (
        sensitivity.rf_verdicts(cross_table(), real_rows(80.0))["sim_to_real"] == "not reproduced"
    )
    assert sensitivity.rf_verdicts(cross_table(), real_rows(87.3))["sim_to_real"] == "reproduced"
    assert (
        sensitivity.rf_verdicts(cross_table(), real_rows(87.1))["sim_to_real"] == "not reproduced"
    )
    # Only a CNN row on the real data: RF's sim_to_real cannot be judged.
    assert sensitivity.rf_verdicts(cross_table(), real_rows(99.0, "CNN"))["sim_to_real"] is None
    # A forest trained on anything but the Panda does not decide it.
    assert (
        sensitivity.rf_verdicts(cross_table(), real_rows(99.0, train="real"))["sim_to_real"]
        is None
    )
    assert set(sensitivity.rf_verdicts([]).values()) == {None}
    assert sensitivity.rf_verdicts(pd.DataFrame(cross_table())) == sensitivity.rf_verdicts(
        cross_table()
    )


def test_offline_findings_models_argument():
    rows = [r for r in cross_table() if r["model"] in ("RF", "RF-time")]
    assert [f["reproduced"] for f in report.offline_findings(rows)] == [None] * 4
    got = report.offline_findings(rows, models=("RF",))
    assert [f["reproduced"] for f in got] == [None, True, True, True]
    assert [f["verdict"] for f in got] == [None] + ["reproduced"] * 3
    assert "CNN" not in got[1]["measured"]
    with pytest.raises(ValueError, match="'models' must be among RF, CNN, M-CNN, got 'SVM'"):
        report.offline_findings(rows, models=("RF", "SVM"))


# ---------------------------------------------------------------------------
# The physics overrides through the data-set path
# ---------------------------------------------------------------------------
def test_physics_overrides_change_the_data():
    kw = {"n_per_class": 2, "seed": 0, "px_per_m": 2000}
    base = acquire.make_dataset("rig2020", **kw)
    heavy = acquire.make_dataset("rig2020", physics="rig2020.weight_n=3.0", **kw)
    radius = acquire.make_dataset("rig2020", physics={"finger.tip_radius_m": 5e-3}, **kw)
    none = acquire.make_dataset("rig2020", physics="", **kw)
    for other in (heavy, radius):
        assert [r.name for r in other] == [r.name for r in base]
        assert any(not np.array_equal(a.channels["P"], b.channels["P"])
                   for a, b in zip(base, other, strict=True))  # fmt: skip
    for a, b in zip(base, none, strict=True):
        assert np.array_equal(a.channels["P"], b.channels["P"])
    # The weight reaches the contact: the audit's median normal force is the override.
    assert heavy[0].meta["physics"]["normal_force_median_n"] == pytest.approx(3.0)


def test_overrides_before_the_noise_scale():
    _, setups = acquire._setups(2.0, "panda.noise_sd_counts=[1, 1, 1, 3]")
    assert setups["panda"].noise_sd_counts == (2.0, 2.0, 2.0, 6.0)
    assert setups["rig2020"].noise_sd_counts == tuple(
        2 * x for x in acquire._setups()[1]["rig2020"].noise_sd_counts
    )


@pytest.fixture
def written(tmp_path, monkeypatch):
    """load_or_make_dataset without making anything: the folders and keys it writes."""
    monkeypatch.setattr(paths, "RAW", tmp_path)
    out = []
    monkeypatch.setattr(acquire, "make_dataset", lambda *a, **kw: ["recording"])
    monkeypatch.setattr(io, "write_dataset", lambda folder, recs, params: out.append(
        (folder, params)))  # fmt: skip
    return out


def test_cache_key_with_and_without_physics(written):
    def load(**kw):
        datasets.load_or_make_dataset("rig2020", n_per_class=2, seed=0, **kw)
        return written[-1]

    folder, params = load()
    # The documented sensor keeps the key it had before physics existed.
    old = {
        "setup": "rig2020", "n_per_class": 2, "seed": 0, "px_per_m": 4000.0,
        "finger_yaml": (paths.ROOT / "emulator" / "finger.yaml").read_text(),
        "tiles_yaml": (paths.SAMPLES / "tiles.yaml").read_text(), "version": 3,
    }  # fmt: skip
    assert params == old and folder == datasets.dataset_folder("rig2020", old)
    assert load(physics="")[0] == folder and load(physics={})[0] == folder
    heavy, p_heavy = load(physics="rig2020.weight_n=3")
    assert heavy != folder and p_heavy["physics"] == {"rig2020.weight_n": 3.0}
    assert load(physics={"rig2020.weight_n": 3.0})[0] == heavy  # same value, same key
    assert load(physics="rig2020.weight_n=3.5")[0] != heavy
    both = load(physics="rig2020.weight_n=3; finger.tip_radius_m=5e-3")
    assert both[0] == load(physics="finger.tip_radius_m=5e-3, rig2020.weight_n=3.0")[0]
    assert list(both[1]["physics"]) == ["finger.tip_radius_m", "rig2020.weight_n"]
    noisy = load(noise_scale=2.0, physics="rig2020.weight_n=3")
    assert noisy[0] not in (folder, heavy) and noisy[1]["noise_scale"] == 2.0


def test_bad_physics_keys_are_named():
    with pytest.raises(ValueError, match="unknown key 'rig2020.wieght_n'"):
        acquire.make_dataset("rig2020", n_per_class=1, physics="rig2020.wieght_n=3")
    with pytest.raises(ValueError, match="unknown key 'lab.weight_n'"):
        acquire.make_dataset("panda", n_per_class=1, physics={"lab.weight_n": 3.0})
    with pytest.raises(ValueError, match="'rig2020.weight_n' needs a number"):
        acquire.make_dataset("rig2020", n_per_class=1, physics="rig2020.weight_n=heavy")
    with pytest.raises(TypeError, match="'physics' must be a mapping"):
        acquire.make_dataset("rig2020", n_per_class=1, physics=3.0)


def test_bad_physics_key_fails_before_the_cache(written):
    with pytest.raises(ValueError, match="unknown key 'finger.radius_m'"):
        datasets.load_or_make_dataset("rig2020", n_per_class=1, physics="finger.radius_m=1")
    assert written == []  # it failed before any data set was made or written


# ---------------------------------------------------------------------------
# The grid
# ---------------------------------------------------------------------------
def test_the_sensitivity_grid():
    from emulator.finger import apply_overrides, load_params

    spec = batch.load_grid(sensitivity.GRID)
    assert spec["name"] == "sensitivity" and spec["notebook"] == sensitivity.NOTEBOOK
    assert spec["profile"] == "quick"
    assert spec["parameters"] == {"n_seeds_cnn": 0, "n_seeds_rf": 3, "n_data_seeds": 3,
                                  "n_per_class": 60,
                                  "real_2020_source": ""}  # fmt: skip
    assert sensitivity.FOLDER.name == f"batch-{spec['name']}"
    points = sensitivity.sweep_points()
    assert [p["parameter"] for p in points].count(None) == 1 and points[0]["parameter"] is None
    from emulator.acquire import _physics, _setups
    from emulator.tiles import split_tile_overrides

    params, setups = load_params()
    swept = {}
    for p in points[1:]:
        _setups(1.0, p["emulator_physics"])  # every key exists (the finger's and the tiles')
        swept.setdefault(p["parameter"], []).append(float(p["value"]))
    # The instrument physics of the mounting and of P's optics are all swept...
    assert {
        "panda.rest_gap_sd_m",
        "panda.proximity_standoff_sd_m",
        "finger.proximity_numerical_aperture",
        "panda.proximity_ambient_counts",
    } <= set(swept)
    # ...and no point repeats the nominal constants (it would cost a run and say nothing).
    for p in points[1:]:
        tiles, finger = split_tile_overrides(_physics(p["emulator_physics"]))
        moved = apply_overrides(params, setups, finger)
        assert moved != (params, setups) or any(v != 1.0 for v in tiles.values()), p
    # The Panda's assumed negatives are swept too (their domes' height and slope).
    assert {"tiles.bumpy_height_scale", "tiles.bumpy_sigma_scale"} <= set(swept)
    # Each value says where its range comes from.
    for line in sensitivity.GRID.read_text().splitlines():
        if line.strip().startswith("- "):
            assert re.search(r"#\s*\S", line), f"no comment on {line.strip()!r}"


def test_sweep_points_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="grid file not found"):
        sensitivity.sweep_points(tmp_path / "none.yaml")
    with pytest.raises(ValueError, match="must have the list 'emulator_physics'"):
        sensitivity.sweep_points({"grid": {"seed": [0]}})
    with pytest.raises(ValueError, match="also varies seed"):
        sensitivity.sweep_points({"grid": {"emulator_physics": [""], "seed": [0, 1]}})
    with pytest.raises(ValueError, match="moves one constant per point, got 2"):
        sensitivity.sweep_points({"grid": {"emulator_physics": ["a.b=1; c.d=2"]}})


# ---------------------------------------------------------------------------
# summarise_sweep on a batch folder in run_batch's layout
# ---------------------------------------------------------------------------
POINTS = [
    # emulator_physics, status, verdicts (d_only, p_fixes, time, sim_to_real)
    ("", "ok", (True, True, False, None)),
    ("panda.rest_gap_sd_m=0", "ok", (True, True, False, None)),
    ("panda.rest_gap_sd_m=1.5e-3", "ok", (True, False, False, None)),
    ("finger.tip_radius_m=3e-3", "ok", (True, True, True, None)),
    ("finger.tip_radius_m=5e-3", "skipped", (True, False, False, None)),
    ("panda.proximity_ambient_counts=100", "failed", None),
]


def write_batch(folder, points=POINTS):
    """Results files per point, then the tables exactly as run_batch writes them."""
    spec = {"name": "sensitivity", "notebook": sensitivity.NOTEBOOK, "profile": "quick",
            "parameters": {"n_seeds_cnn": 0},
            "grid": {"emulator_physics": [p[0] for p in points]}}  # fmt: skip
    records = []
    for k, (physics, status, verdicts) in enumerate(points):
        params = {"emulator_physics": physics}
        pid = batch._point_id(k, params)
        if verdicts is not None:
            io.write_results(folder / pid, sensitivity.NOTEBOOK, {
                "parameters": {"n_seeds_cnn": 0, **params},
                "rf_verdicts": dict(zip(sensitivity.VERDICTS, verdicts, strict=True)),
                "cross_setup": [{"model": "RF", "sensors": "P", "f1_mean": 80.0}],
            })  # fmt: skip
        records.append({"id": pid, "parameters": params, "status": status, "seconds": 1.0,
                        "error": "boom" if status == "failed" else None})  # fmt: skip
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "batch.json").write_text(json.dumps({"grid": spec, "points": records}))
    batch._write_tables(folder, spec, records)
    return folder


def test_batch_table_exposes_the_verdicts(tmp_path):
    folder = write_batch(tmp_path / "batch-sensitivity")
    table = pd.read_csv(folder / "table.csv")
    assert {COL + v for v in sensitivity.VERDICTS} <= set(table.columns)
    assert (folder / "tables" / "50_model_training.cross_setup.csv").is_file()


def test_summarise_sweep(tmp_path):
    folder = write_batch(tmp_path / "batch-sensitivity")
    s = sensitivity.summarise_sweep(folder)
    assert list(s.columns) == ["finding", "parameter", "nominal", "verdicts", "flips_at",
                               "over_range"]  # fmt: skip
    assert list(s["finding"].unique()) == list(sensitivity.VERDICTS)
    by = {(r["finding"], r["parameter"]): r for r in s.to_dict("records")}
    params = ["panda.rest_gap_sd_m", "finger.tip_radius_m", "panda.proximity_ambient_counts"]
    assert list(s[s["finding"] == "p_fixes_d_only"]["parameter"]) == params
    # d_only: the same verdict everywhere it was measured; one point failed.
    d = by[("d_only_generalise_worst", "panda.rest_gap_sd_m")]
    assert d["nominal"] == "reproduced" and d["flips_at"] == ""
    assert d["verdicts"] == "0: reproduced; 1.5e-3: reproduced"
    assert d["over_range"] == (
        "holds where measured (not measured: panda.proximity_ambient_counts 100)"
    )
    assert by[("d_only_generalise_worst", "panda.proximity_ambient_counts")]["verdicts"] == (
        "100: not run"
    )
    # p_fixes: flipped by two parameters; the skipped (already done) point counts.
    p = by[("p_fixes_d_only", "finger.tip_radius_m")]
    assert (
        p["flips_at"] == "5e-3"
        and by[("p_fixes_d_only", "panda.rest_gap_sd_m")]["flips_at"] == "1.5e-3"
    )
    assert p["over_range"] == (
        "depends on panda.rest_gap_sd_m (flips at 1.5e-3), finger.tip_radius_m (flips at 5e-3) "
        "(not measured: panda.proximity_ambient_counts 100)"
    )
    t = by[("time_features_degrade", "finger.tip_radius_m")]
    assert t["nominal"] == "not reproduced" and t["over_range"].startswith(
        "depends on finger.tip_radius_m (flips at 3e-3)"
    )
    assert by[("sim_to_real", "panda.rest_gap_sd_m")]["over_range"] == (
        "not judged: no nominal verdict"
    )
    # The same from the table itself, and from load_sweep.
    pd.testing.assert_frame_equal(s, sensitivity.summarise_sweep(folder / "table.csv"))
    pd.testing.assert_frame_equal(s, sensitivity.load_sweep(folder))


def test_summarise_sweep_holds_when_nothing_flips(tmp_path):
    pts = [("", "ok", (True, True, True, True)),
           ("panda.rest_gap_sd_m=0", "ok", (True, True, True, True)),
           ("finger.tip_radius_m=5e-3", "ok", (True, True, True, True))]  # fmt: skip
    s = sensitivity.summarise_sweep(write_batch(tmp_path / "b", pts))
    assert set(s["over_range"]) == {sensitivity.HOLDS}
    assert sensitivity.HOLDS == "holds over the emulator's plausible range"
    # A nominal point that failed: nothing to compare with.
    pts[0] = ("", "failed", None)
    s = sensitivity.summarise_sweep(write_batch(tmp_path / "c", pts))
    assert set(s["over_range"]) == {"not judged: the nominal point did not run"}


def test_summarise_sweep_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="no batch table"):
        sensitivity.summarise_sweep(tmp_path)
    table = pd.DataFrame({"emulator_physics": ["", "finger.tip_radius_m=5e-3"],
                          "status": ["ok", "ok"],
                          COL + "p_fixes_d_only": [True, False]})  # fmt: skip
    with pytest.raises(ValueError, match="no column 'emulator_physics'"):
        sensitivity.summarise_sweep(table.drop(columns="emulator_physics"))
    with pytest.raises(ValueError, match="re-run the sweep with --force"):
        sensitivity.summarise_sweep(table.drop(columns=COL + "p_fixes_d_only"))
    with pytest.raises(ValueError, match="no nominal point"):
        sensitivity.summarise_sweep(table.iloc[1:])
    with pytest.raises(ValueError, match="appears twice"):
        sensitivity.summarise_sweep(pd.concat([table, table.iloc[1:]]))
    bad = table.assign(emulator_physics=["", "finger.tip_radius_m=5e-3; panda.weight_n=1"])
    with pytest.raises(ValueError, match="one constant per point"):
        sensitivity.summarise_sweep(bad)


def test_load_sweep_absent_or_unusable(tmp_path):
    assert sensitivity.load_sweep(tmp_path / "nothing") is None
    assert sensitivity.load_sweep(tmp_path) is None
    pd.DataFrame({"point": ["p000"], "status": ["ok"]}).to_csv(tmp_path / "table.csv")
    with pytest.warns(UserWarning, match="sensitivity sweep not shown"):
        assert sensitivity.load_sweep(tmp_path) is None


# ---------------------------------------------------------------------------
# The report
# ---------------------------------------------------------------------------
def test_findings_over_range(tmp_path):
    assert all(f["over_range"] is None for f in report.findings({}))
    sweep = sensitivity.summarise_sweep(write_batch(tmp_path / "batch-sensitivity"))
    rows = report.findings({}, sweep=sweep)
    assert tuple(f["id"] for f in rows) == report.FINDING_IDS
    got = {f["id"]: f["over_range"] for f in rows}
    assert got["p_fixes_d_only"].startswith("depends on panda.rest_gap_sd_m (flips at 1.5e-3)")
    assert got["sim_to_real"] == "not judged: no nominal verdict"
    assert got["rf_most_balanced"] is None and got["planning_speed"] is None
    frame = report.findings_frame(rows)
    assert "over_range" in frame and frame.columns.get_loc("over_range") == 6
    s = report.summary({"results": {}, "suite": {}}, profile="quick", seed=0, sweep=sweep)
    assert s["sensitivity"][0]["finding"] == "d_only_generalise_worst"
    assert (
        report.summary({"results": {}, "suite": {}}, profile="quick", seed=0)["sensitivity"]
        is None
    )
    with pytest.raises(ValueError, match="needs the columns finding and over_range"):
        report.findings({}, sweep=pd.DataFrame({"finding": ["p_fixes_d_only"]}))


# What each swept constant acts on, physically: the channels it leaves alone must come out
# bit-identical (the same noise, drift and mounting draws), and the scan geometry every point.
_P_ONLY = ("proximity_ambient_counts", "proximity_numerical_aperture", "proximity_standoff_sd_m",
           "proximity_specular_gain")  # fmt: skip
_D_ONLY = ("rest_gap_sd_m",)


@pytest.fixture(scope="module")
def nominal_panda():
    return acquire.make_dataset("panda", n_per_class=1, seed=3)


@pytest.mark.parametrize(
    "point", [p for p in sensitivity.sweep_points() if p["parameter"] is not None],
    ids=lambda p: p["emulator_physics"],
)  # fmt: skip
def test_sweep_points_share_every_other_draw(point, nominal_panda):
    """Common random numbers: a point that changes one constant changes nothing else drawn."""
    moved = acquire.make_dataset("panda", n_per_class=1, seed=3, physics=point["emulator_physics"])
    assert [r.name for r in moved] == [r.name for r in nominal_panda]
    for a, b in zip(nominal_panda, moved, strict=True):
        for key in ("tile_id", "tile_pose", "scan_start_m", "scan_end_m", "truth", "session"):
            assert a.meta[key] == b.meta[key], (point, key)
        np.testing.assert_array_equal(a.t_s, b.t_s)  # the clock's jitter: drawn, shared
    name = point["parameter"].rsplit(".", 1)[-1]
    same = ("D1", "D2", "D3") if name in _P_ONLY else ("P",) if name in _D_ONLY else ()
    for a, b in zip(nominal_panda, moved, strict=True):
        for ch in same:
            np.testing.assert_array_equal(a.channels[ch], b.channels[ch], err_msg=f"{point} {ch}")
    if (
        name == "proximity_ambient_counts"
    ):  # P differs by the lamps' term alone: the noise is shared
        from emulator.finger import AMBIENT_FLICKER, load_params

        level = abs(load_params()[1]["panda"].proximity_ambient_counts - float(point["value"]))
        for a, b in zip(nominal_panda, moved, strict=True):
            diff = a.channels["P"].astype(float) - b.channels["P"]
            assert np.all(np.abs(diff) <= level * (1 + AMBIENT_FLICKER) + 1.0)
            assert np.all(np.abs(diff) >= level * (1 - AMBIENT_FLICKER) - 1.0)
