"""Intervals over data and model seeds, bootstraps over units, and three-way verdicts."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cracklib.pipeline import experiments, intervals, report
from cracklib.pipeline.intervals import NOT_REPRODUCED, REPRODUCED, UNDECIDED

SUBSETS = ("P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P")


def nested_runs(rng, *, mean=70.0, sd_data=8.0, sd_model=3.0, n_data=5, n_model=10, value="f1"):
    """Runs of a nested model: a data realisation's offset plus a model seed's."""
    rows = []
    for d in range(n_data):
        offset = rng.normal(0, sd_data)
        for s in range(n_model):
            rows.append({"data_seed": 1000 * d, "seed": s,
                         value: mean + offset + rng.normal(0, sd_model)})  # fmt: skip
    return pd.DataFrame(rows)


def test_data_seeds():
    assert intervals.data_seeds(0, 1) == [0]  # one realisation: the base seed, as before
    assert intervals.data_seeds(7, 3) == [7, 1007, 2007]
    assert not set(intervals.data_seeds(0, 5)) & set(intervals.data_seeds(1, 5))
    with pytest.raises(ValueError, match="'seed' must be below 1000"):
        intervals.data_seeds(1000, 2)
    with pytest.raises(ValueError, match="'n'"):
        intervals.data_seeds(0, 0)


def test_nested_interval_covers_the_true_mean():
    rng = np.random.default_rng(0)
    hits, widths = [], []
    for _ in range(300):
        iv = intervals.nested_interval(nested_runs(rng), "f1")
        hits.append(iv["low"] <= 70.0 <= iv["high"])
        widths.append(iv["high"] - iv["low"])
    assert 0.90 <= np.mean(hits) <= 0.99
    # Model seeds alone (the data's spread left out) would cover far less often.
    naive = []
    for _ in range(300):
        runs = nested_runs(rng)
        one = runs[runs["data_seed"] == 0]
        iv = intervals.nested_interval(one, "f1")
        naive.append(iv["low"] <= 70.0 <= iv["high"])
    assert np.mean(naive) < 0.6


def test_nested_interval_splits_the_spread():
    rng = np.random.default_rng(1)
    iv = intervals.nested_interval(nested_runs(rng, n_data=40, n_model=10), "f1")
    assert iv["n_data_seeds"] == 40 and iv["n_model_seeds"] == 10 and iv["n_runs"] == 400
    assert iv["std_between_data"] == pytest.approx(8.0, rel=0.3)
    assert iv["std_between_model"] == pytest.approx(3.0, rel=0.15)
    assert iv["method"].startswith("t over 40 data seeds")


def test_nested_interval_designs_it_cannot_split():
    # One model seed per data seed (the networks: seed k on realisation k): no split.
    runs = pd.DataFrame(
        {"data_seed": [0, 1000, 2000], "seed": [0, 1, 2], "f1": [50.0, 60.0, 70.0]}
    )
    iv = intervals.nested_interval(runs, "f1")
    assert iv["std_between_data"] is None and iv["std_between_model"] is None
    assert iv["low"] < 60 < iv["high"] and iv["std"] == pytest.approx(10.0)
    # One data realisation: t over the model seeds, and it says what it leaves out.
    one = runs.assign(data_seed=0)
    assert "one data realisation" in intervals.nested_interval(one, "f1")["method"]
    # One run: a mean without an interval; NaN runs are dropped.
    single = intervals.nested_interval(runs.iloc[:1], "f1")
    assert single["mean"] == 50.0 and single["low"] is None and single["method"].startswith("one")
    nan = runs.assign(f1=[np.nan, 60.0, 70.0])
    assert intervals.nested_interval(nan, "f1")["n_runs"] == 2
    with pytest.raises(ValueError, match="no column 'recall'"):
        intervals.nested_interval(runs, "recall")


def test_paired_difference_removes_the_shared_data_draw():
    """Two rows scored on the same realisations: their difference is much better known."""
    rng = np.random.default_rng(2)
    a, b = [], []
    for d in range(5):
        shared = rng.normal(0, 10)  # the realisation moves both rows
        for s in range(10):
            a.append({"data_seed": d, "seed": s, "f1": 80 + shared + rng.normal(0, 1)})
            b.append({"data_seed": d, "seed": s, "f1": 75 + shared + rng.normal(0, 1)})
    a, b = pd.DataFrame(a), pd.DataFrame(b)
    d = intervals.difference_interval(a, b, "f1")
    ia, ib = intervals.nested_interval(a, "f1"), intervals.nested_interval(b, "f1")
    assert d["low"] > 0 and d["method"] == "paired t over 5 data seeds"
    assert d["high"] - d["low"] < 0.2 * (ia["high"] - ia["low"])
    # Apart, the two intervals overlap: unpaired, the comparison could not be decided.
    assert ia["low"] < ib["high"]
    off = intervals.difference_interval(a, b, "f1", offset=10.0)
    assert off["mean"] == pytest.approx(d["mean"] - 10.0) and off["high"] < 0


def test_difference_on_one_realisation():
    a = pd.DataFrame({"seed": range(4), "f1": [80.0, 82, 81, 83]})
    b = pd.DataFrame({"seed": range(4), "f1": [70.0, 72, 71, 74]})
    d = intervals.difference_interval(a, b, "f1")
    assert d["method"].startswith("paired t over 4 model seeds") and d["low"] > 0
    # No shared seeds: Welch over the runs.
    c = b.assign(seed=b["seed"] + 10)
    w = intervals.difference_interval(a, c, "f1")
    assert w["method"].startswith("Welch") and w["mean"] == pytest.approx(
        a.f1.mean() - c.f1.mean()
    )
    one = intervals.difference_interval(a.iloc[:1], c.iloc[:1], "f1")
    assert one["low"] is None and one["method"].startswith("one run")


def test_ratio_interval():
    r = intervals.ratio_interval(1.0, 30, 4.0, 30)
    assert r["low"] < 0.25 < r["high"] < 1.0
    assert intervals.ratio_interval(1.0, 30, 1.0, 1)["low"] is None
    assert intervals.ratio_interval(0.0, 10, 0.0, 10)["mean"] == 1.0


@pytest.mark.parametrize(
    ("interval", "op", "threshold", "verdict"),
    [
        ({"mean": 5.0, "low": 1.0, "high": 9.0}, ">=", 0.0, REPRODUCED),
        ({"mean": 5.0, "low": 0.0, "high": 9.0}, ">=", 0.0, REPRODUCED),
        ({"mean": 5.0, "low": 0.0, "high": 9.0}, ">", 0.0, UNDECIDED),
        ({"mean": -5.0, "low": -9.0, "high": -1.0}, ">=", 0.0, NOT_REPRODUCED),
        ({"mean": 5.0, "low": -1.0, "high": 9.0}, "<=", 0.0, UNDECIDED),
        ({"mean": 5.0, "low": None, "high": None, "method": "one run"}, ">=", 0.0, UNDECIDED),
        ({"mean": 5.0, "low": None, "high": None, "method": "point"}, ">=", 0.0, REPRODUCED),
        ({"mean": float("nan"), "low": None, "high": None}, ">=", 0.0, UNDECIDED),
        (None, ">=", 0.0, None),
    ],
)
def test_compare(interval, op, threshold, verdict):
    assert intervals.compare(interval, op, threshold) == verdict


def test_all_of_and_as_bool():
    assert intervals.all_of([REPRODUCED] * 3) == REPRODUCED
    assert intervals.all_of([REPRODUCED, UNDECIDED]) == UNDECIDED
    assert intervals.all_of([UNDECIDED, NOT_REPRODUCED, REPRODUCED]) == NOT_REPRODUCED
    assert intervals.all_of([]) is None and intervals.all_of([REPRODUCED, None]) is None
    assert [intervals.as_bool(v) for v in (*intervals.VERDICTS, None)] == [True, False, None, None]
    with pytest.raises(ValueError, match="'op'"):
        intervals.compare({"mean": 1.0}, "=", 0)


def test_bootstrap_resamples_units_not_their_members():
    """Nodes of one exploration move together: resampling explorations gives the honest width."""
    rng = np.random.default_rng(3)
    # 20 explorations of 15 nodes; each exploration's hit rate is its own (0.5-1.0).
    units = [rng.random(15) < rng.uniform(0.5, 1.0) for _ in range(20)]
    by_unit = intervals.bootstrap_interval(units, lambda u: 100 * np.mean(np.concatenate(u)),
                                           seed=0, what="explorations")  # fmt: skip
    nodes = [np.array([v]) for u in units for v in u]
    by_node = intervals.bootstrap_interval(nodes, lambda u: 100 * np.mean(np.concatenate(u)),
                                           seed=0)  # fmt: skip
    assert by_unit["mean"] == pytest.approx(by_node["mean"])
    assert (by_unit["high"] - by_unit["low"]) > 1.3 * (by_node["high"] - by_node["low"])
    assert by_unit["method"] == "bootstrap over 20 explorations (1000 resamples)"
    # The same seed, the same interval.
    again = intervals.bootstrap_interval(units, lambda u: 100 * np.mean(np.concatenate(u)),
                                         seed=0, what="explorations")  # fmt: skip
    assert again == by_unit
    one = intervals.bootstrap_interval(units[:1], lambda u: 1.0, what="explorations")
    assert one["low"] is None and one["method"] == "1 exploration: no interval"


# ---------------------------------------------------------------------------
# The findings on their intervals
# ---------------------------------------------------------------------------
def runs_table(rng, *, rf=86.0, rf_d=40.0, cnn=70.0, cnn_d=20.0, time=60.0, sd_data=2.0,
               sd_model=1.0, sd_net=10.0, n_data=5):  # fmt: skip
    """Per-run cross-setup F1: forests 10 seeds per realisation, networks seed k on k.

    The networks scatter more over their seeds (``sd_net``) than the forests (``sd_model``).
    """
    rows = []
    for d in range(n_data):
        shared = rng.normal(0, sd_data)
        for model, base, d_only, seeds in (
            ("RF", rf, rf_d, range(10)),
            ("RF-time", time, time - 20, range(10)),
            ("CNN", cnn, cnn_d, [d]),
            ("M-CNN", cnn, cnn_d, [d]),
        ):
            for s in seeds:
                for sub in SUBSETS:
                    if model == "RF-time" and sub == "D1,2,3":
                        continue
                    sd = sd_net if model in ("CNN", "M-CNN") else sd_model
                    f1 = (d_only if sub == "D1,2,3" else base) + shared + rng.normal(0, sd)
                    rows.append({"model": model, "sensors": sub, "data_seed": 1000 * d,
                                 "seed": s, "f1": f1})  # fmt: skip
    return pd.DataFrame(rows)


def summary_of(runs):
    frame = runs.assign(evaluation="cross", operating="0.5", accuracy=runs["f1"],
                        precision=runs["f1"], recall=runs["f1"])  # fmt: skip
    return experiments.summarise(frame)


def verdicts(runs):
    got = report.offline_findings(summary_of(runs), runs=runs)
    return {f["id"]: f["verdict"] for f in got}


def test_offline_findings_on_intervals():
    rng = np.random.default_rng(4)
    runs = runs_table(rng)
    v = verdicts(runs)
    assert v == {"rf_most_balanced": REPRODUCED, "d_only_generalise_worst": REPRODUCED,
                 "p_fixes_d_only": REPRODUCED, "time_features_degrade": REPRODUCED}  # fmt: skip
    found = report.offline_findings(summary_of(runs), runs=runs)
    for f in found:
        assert f["reproduced"] is True and f["interval"]["low"] > 0
        assert all(c["verdict"] == REPRODUCED for c in f["components"])
    # The networks' D1,2,3 a little below their P rows, five runs each: undecided.
    wide = runs_table(np.random.default_rng(6), cnn=72.0, cnn_d=66.0, sd_net=4.0, sd_data=10.0)
    f = {x["id"]: x for x in report.offline_findings(summary_of(wide), runs=wide)}
    means_say = report.offline_findings(summary_of(wide))  # the means alone
    assert {x["id"]: x["verdict"] for x in means_say}["d_only_generalise_worst"] == REPRODUCED
    assert f["d_only_generalise_worst"]["verdict"] == UNDECIDED
    assert f["d_only_generalise_worst"]["reproduced"] is None  # a boolean only where decided
    assert f["d_only_generalise_worst"]["interval"]["what"].startswith("CNN") or f[
        "d_only_generalise_worst"
    ]["interval"]["what"].startswith("M-CNN")


def test_a_verdict_flips_through_undecided():
    """Moving one row continuously, the verdict never jumps from reproduced to not reproduced."""
    seen = []
    for rf_time in np.arange(60.0, 100.0, 1.0):
        runs = runs_table(np.random.default_rng(6), time=rf_time, sd_data=3.0, sd_model=2.0)
        seen.append(verdicts(runs)["time_features_degrade"])
    assert seen[0] == REPRODUCED and seen[-1] == NOT_REPRODUCED
    changes = [(a, b) for a, b in zip(seen, seen[1:], strict=False) if a != b]
    assert (REPRODUCED, NOT_REPRODUCED) not in changes and UNDECIDED in seen


def test_summary_counts_three_verdicts():
    rng = np.random.default_rng(7)
    runs = runs_table(rng)
    results = {"50_model_training": {"cross_setup": summary_of(runs).to_dict("records"),
                                     "cross_runs": runs.to_dict("records")}}  # fmt: skip
    s = report.summary({"results": results, "suite": {}}, profile="quick", seed=0)
    assert s["n_reproduced"] + s["n_not_reproduced"] + s["n_undecided"] + s["n_not_run"] == 18
    assert s["n_reproduced"] == 4
    assert {f["verdict"] for f in s["findings"]} <= {*intervals.VERDICTS, None}
    frame = report.findings_frame(s["findings"])
    assert "NaN" not in frame.to_string() and "None" not in frame["interval"].to_string()


def test_summarise_over_data_seeds():
    rng = np.random.default_rng(8)
    runs = runs_table(rng, sd_data=5.0)
    table = summary_of(runs).set_index(["model", "sensors"])
    rf = table.loc[("RF", "P")]
    assert (rf["n_seeds"], rf["n_data_seeds"], rf["n_runs"]) == (10, 5, 50)
    assert rf["f1_low"] < rf["f1_mean"] < rf["f1_high"] <= 100
    assert rf["f1_std_between_data"] > rf["f1_std_between_model"]
    cnn = table.loc[("CNN", "P")]
    assert (cnn["n_seeds"], cnn["n_data_seeds"]) == (5, 5) and np.isnan(cnn["f1_std_between_data"])


def test_offline_experiments_needs_a_realisation_per_network_seed():
    with pytest.raises(ValueError, match="'seeds_cnn' \\(3 seeds\\) needs as many data"):
        experiments.offline_experiments([(0, None, None)], seeds_cnn=range(3))
    with pytest.raises(ValueError, match="'realisations' is empty"):
        experiments.offline_experiments([])


def test_online_intervals_pool_nodes_of_resampled_explorations():
    from cracklib.metrics import classification_metrics

    rng = np.random.default_rng(9)
    rows = []
    for e in range(12):
        for n in range(10):
            crack = bool(n % 2)
            rows.append({"exploration": f"m1-{e}", "modality": "1 single", "crack": crack,
                         "RF D1,2+P": crack if rng.random() > 0.1 else not crack,
                         "M-CNN D1,2,3+P": crack or rng.random() < 0.3})  # fmt: skip
    table = pd.DataFrame(rows)
    out = {r["statistic"]: r for r in report.online_intervals(table, n_boot=300)}
    f1 = classification_metrics(table["crack"].to_numpy(int), table["RF D1,2+P"].to_numpy(float))
    assert out["RF D1,2+P F1"]["mean"] == pytest.approx(f1["f1"])
    assert out["M-CNN D1,2,3+P recall"]["mean"] == 100.0
    assert out["RF D1,2+P F1"]["low"] < f1["f1"] < out["RF D1,2+P F1"]["high"]
    assert out["RF D1,2+P F1"]["n_units"] == 12


def test_geometry_intervals_count_a_redrawn_crack_twice():
    from cracklib.metrics import geometry_mre

    rng = np.random.default_rng(10)
    rows = []
    for c in range(8):
        for _ in range(4):
            rows.append({"detection": f"e{c}-d0", "label": "crack",
                         "rel_err_length": rng.uniform(0, 0.4),
                         "rel_err_orientation": 0.1, "rel_err_orientation_of_90": 0.1,
                         "orientation_err_deg": 5.0, "true_crack_branches": 2.0,
                         "paper_true_branches": np.nan, "truth": "t"})  # fmt: skip
    nodes = pd.DataFrame(rows)
    decided = np.ones(len(nodes), bool)
    out = {r["quantity"]: r for r in report.geometry_intervals(nodes, decided, n_boot=200)}
    want = geometry_mre(nodes, decided)
    assert out["length"]["mean"] == pytest.approx(want["length"])
    assert out["length"]["low"] < want["length"] < out["length"]["high"]
    assert out["length"]["n_units"] == 8
    assert out["width (paper)"]["low"] is None  # nothing measured it: no interval
    with pytest.raises(ValueError, match="one decision per node"):
        report.geometry_intervals(nodes, decided[:-1])
