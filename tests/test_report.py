"""The report's findings, summary and tables, from results files alone."""

from __future__ import annotations

import pytest

from cracklib.pipeline import io, report

SUBSETS = ("P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P")


def cross_rows(d_only=10.0, rf=86.0, cnn=75.0, mcnn=80.0, time=60.0, rf_std=1.0):
    rows = []
    for model, base in (("RF", rf), ("CNN", cnn), ("M-CNN", mcnn), ("RF-time", time)):
        for s in SUBSETS:
            rows.append({"model": model, "sensors": s,
                         "f1_mean": d_only if s == "D1,2,3" else base,
                         "f1_std": rf_std if model == "RF" else 4.0})  # fmt: skip
    return rows


def online_scores(m1_f1=95.0, mcnn_recall=99.0, occluded_recall=100.0, painted=(100.0, 20.0)):
    rows = []
    for model in ("RF", "CNN", "M-CNN"):
        for s in SUBSETS:
            rows.append(
                {
                    "modality": "1 single and multiple",
                    "model": model,
                    "sensors": s,
                    "f1": m1_f1,
                    "recall": mcnn_recall,
                    "accuracy": 90.0,
                    "n": 300,
                    "precision": 90.0,
                }
            )
            rows.append(
                {
                    "modality": "2 occluded",
                    "model": model,
                    "sensors": s,
                    "f1": 95.0,
                    "recall": occluded_recall,
                    "accuracy": 95.0,
                    "n": 40,
                    "precision": 90.0,
                }
            )
            acc = painted[0] if "P" not in s else painted[1]
            rows.append({"modality": "3 painted", "model": model, "sensors": s, "f1": 0.0,
                         "recall": 0.0, "accuracy": acc, "n": 20})  # fmt: skip
    return rows


def mre_rows(length=17.0, width=25.0, orientation=12.0, branches=8.0, physical=None):
    """Notebook 70's rows: the paper's protocol as given, the physical one as ``physical``."""
    phys = {"length": length, "width (paper)": width, "orientation": orientation,
            "branches": branches, **(physical or {})}  # fmt: skip
    return [{"model": m, "sensors": s, **phys, "length [paper protocol]": length,
             "width (paper) [paper protocol]": width, "orientation [paper protocol]": orientation,
             "branches [paper protocol]": branches}
            for m in ("RF", "CNN", "M-CNN") for s in SUBSETS]  # fmt: skip


def real_rows(rf=87.5):
    """Notebook 50's ``sim_to_real`` transfer matrix: the Panda rows and a real row."""
    rows = [{"train": "panda", "model": m, "sensors": s, "accuracy": 90.0, "precision": 80.0,
             "recall": 99.0, "balanced_accuracy": rf if m == "RF" else 70.0, "f1": 80.0,
             "f1_paper_balance": 85.0, "f1_std": 1.0, "n_seeds": 3}
            for m in ("RF", "CNN", "M-CNN") for s in SUBSETS]  # fmt: skip
    # A ceiling row trained on real data: it must not stand in for the Panda's.
    return rows + [{**rows[0], "train": "real", "sensors": "D2,3+P", "balanced_accuracy": 99.0}]


def full_results(**kw):
    return {
        "20_path_planning": {"summary": {"planned_s_per_branch_mean": 30.0, "planned_s_mean": 70,
                                         "raster_s": 290.5, "speedup_mean": 5.0}},
        "50_model_training": {"cross_setup": cross_rows(**kw.get("cross", {})),
                              "sim_to_real": real_rows(**kw.get("real", {}))},
        "60_online_experiment": {"scores": online_scores(**kw.get("online", {}))},
        "70_geometry_mre": {"mre_percent": mre_rows(**kw.get("mre", {}))},
    }  # fmt: skip


def verdicts(results):
    return {f["id"]: f["reproduced"] for f in report.findings(results)}


def test_every_finding_reproduced_when_the_numbers_match_the_paper():
    v = verdicts(full_results())
    assert list(v) == list(report.FINDING_IDS)
    assert all(v.values()), v


def test_nothing_ran_means_not_run_not_false():
    rows = report.findings({})
    assert all(f["reproduced"] is None and f["measured"] is None for f in rows)
    assert all(f["paper"] and f["criterion"] and f["claim"] for f in rows)


@pytest.mark.parametrize(
    ("kw", "finding"),
    [
        ({"cross": {"d_only": 90.0}}, "d_only_generalise_worst"),
        ({"cross": {"d_only": 80.0}}, "p_fixes_d_only"),
        ({"cross": {"rf_std": 9.0}}, "rf_most_balanced"),
        ({"cross": {"time": 86.0}}, "time_features_degrade"),
        ({"real": {"rf": 80.0}}, "sim_to_real"),
        ({"online": {"m1_f1": 80.0}}, "online_f1"),
        ({"online": {"mcnn_recall": 90.0}}, "online_recall"),
        ({"online": {"occluded_recall": 50.0}}, "occluded_found"),
        ({"online": {"painted": (70.0, 20.0)}}, "painted_fool_p"),
        ({"online": {"painted": (100.0, 95.0)}}, "painted_fool_p"),
        ({"mre": {"length": 30.0}}, "mre_length"),
        ({"mre": {"width": 36.0}}, "mre_width"),
        ({"mre": {"orientation": 21.0}}, "mre_orientation"),
        ({"mre": {"branches": 15.0}}, "mre_branches"),
        ({"mre": {"physical": {"length": 30.0}}}, "mre_length_physical"),
        ({"mre": {"physical": {"width (paper)": 36.0}}}, "mre_width_physical"),
        ({"mre": {"physical": {"orientation": 21.0}}}, "mre_orientation_physical"),
        ({"mre": {"physical": {"branches": 15.0}}}, "mre_branches_physical"),
    ],
)
def test_each_rule_can_fail(kw, finding):
    v = verdicts(full_results(**kw))
    assert v[finding] is False
    assert sum(x is False for x in v.values()) >= 1


def test_planning_speed_is_judged_over_the_tiles():
    """With its tiles the planning finding has an interval (t over tiles) and three verdicts."""

    def tiles(per_branch, speedup):
        return [{"planned s per branch": b, "speed-up": u}
                for b, u in zip(per_branch, speedup, strict=True)]  # fmt: skip

    res = full_results()
    res["20_path_planning"]["tiles"] = tiles([30, 30, 31, 29, 32, 28], [9, 9, 4, 4, 3, 3])
    f = next(r for r in report.findings(res) if r["id"] == "planning_speed")
    assert f["verdict"] == "reproduced" and f["interval"]["method"] == "t over 6 tiles"
    assert len(f["components"]) == 3
    res["20_path_planning"]["tiles"] = tiles([30, 45, 20, 50, 30, 25], [9, 2, 4, 1.5, 3, 3])
    assert next(r for r in report.findings(res) if r["id"] == "planning_speed")["verdict"] == (
        "undecided")  # fmt: skip
    res["20_path_planning"]["tiles"] = tiles([60, 61, 59, 62], [9, 9, 9, 9])
    assert next(r for r in report.findings(res) if r["id"] == "planning_speed")["verdict"] == (
        "not reproduced")  # fmt: skip


def test_planning_rule():
    res = full_results()
    res["20_path_planning"]["summary"]["planned_s_per_branch_mean"] = 60.0
    assert verdicts(res)["planning_speed"] is False


def test_occluded_finding_names_each_occluder():
    res = full_results()
    assert "(recall" not in _measured(res, "occluded_found")  # no split: nothing added
    res["60_online_experiment"]["occluded_by_cover"] = [
        {"cover": c, "model": m, "sensors": "D1,2,3+P", "recall": r}
        for c, r in (("screws", 100.0), ("textile", 82.4)) for m in ("RF", "CNN")
    ]  # fmt: skip
    assert _measured(res, "occluded_found").endswith("(recall: screws 100.0, textile 82.4)")


def _measured(results, finding):
    return next(f["measured"] for f in report.findings(results) if f["id"] == finding)


def test_summary_and_read_run(tmp_path):
    for name, res in full_results().items():
        io.write_results(tmp_path, name, res)
    io.write_results(tmp_path, "summary", {"stale": True})  # never read back as a notebook
    (tmp_path / "suite.json").write_text(
        '{"run": "r1", "notebooks": [{"name": "20_path_planning", "status": "ok", '
        '"seconds": 3.5, "parameters": {"seed": 0}}, {"name": "50_model_training", '
        '"status": "failed", "seconds": 1.0}]}'
    )
    run = io.read_run(tmp_path)
    assert sorted(run["results"]) == sorted(full_results())
    s = report.summary(run, profile="quick", seed=0)
    assert s["n_reproduced"] == s["n_findings"] == len(report.FINDING_IDS)
    assert report.timings(run["suite"]) == {"notebooks": {"20_path_planning": 3.5}, "total": 3.5,
                                            "started": {}, "wall": None}  # fmt: skip
    assert "timings" not in s and "run" not in s  # results only: the same run twice, one summary
    assert s["parameters"]["20_path_planning"] == {"seed": 0}
    assert "numpy" in s["versions"]
    io.write_results(tmp_path, "summary", s)  # JSON-safe
    frame = report.findings_frame(s["findings"])
    assert set(frame["verdict"]) == {"reproduced"}


def test_read_run_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="run folder not found"):
        io.read_run(tmp_path / "missing")
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "10_x.json").write_text("{not json")
    with pytest.raises(ValueError, match=r"10_x.json is not valid JSON"):
        io.read_run(tmp_path)


def test_findings_rejects_non_mapping():
    with pytest.raises(TypeError, match="'results' must be a mapping"):
        report.findings([1, 2])


def _old_online_comparison(all_scores, online_modalities):
    """Notebook 60's paper comparison before it moved into the library (c5f0b82)."""
    import pandas as pd

    scores = {m: g.reset_index(drop=True) for m, g in all_scores.groupby("modality")}
    paper = io.paper_results()["online"]
    m1 = scores.get("1 single and multiple")
    summary = {"nodes": {m: int(sum(x == m for x in online_modalities)) for m in scores}}
    rows = []
    if m1 is not None:
        best_f1 = m1.loc[m1["f1"].idxmax()]
        best_rec = m1.sort_values(["recall", "f1"], ascending=False).iloc[0]
        rf_d12p = m1[(m1.model == "RF") & (m1.sensors == "D1,2+P")].iloc[0]
        mcnn = m1[(m1.model == "M-CNN") & (m1.sensors == "D1,2,3+P")].iloc[0]
        rows += [
            {"quantity": "modality 1: nodes explored", "paper": paper["modality1"]["nodes"],
             "here": summary["nodes"]["1 single and multiple"]},
            {"quantity": "modality 1: RF D1,2+P F1", "paper": paper["modality1"]["best_f1"]["f1"],
             "here": round(float(rf_d12p.f1), 2)},
            {"quantity": "modality 1: M-CNN D1,2,3+P recall",
             "paper": paper["modality1"]["best_recall"]["recall"],
             "here": round(float(mcnn.recall), 2)},
            {"quantity": "modality 1: best F1 here", "paper": "RF D1,2+P",
             "here": f"{best_f1.model} {best_f1.sensors}: {best_f1.f1:.2f}"},
            {"quantity": "modality 1: best recall here", "paper": "M-CNN D1,2,3+P",
             "here": f"{best_rec.model} {best_rec.sensors}: {best_rec.recall:.2f}"},
        ]  # fmt: skip
    m2 = scores.get("2 occluded")
    if m2 is not None:
        r = m2[(m2.model == "RF") & (m2.sensors == "D1,2,3+P")].iloc[0]
        rows.append({"quantity": "modality 2: RF D1,2,3+P accuracy / F1", "paper": "100 / 100",
                     "here": f"{r.accuracy:.1f} / {r.f1:.1f}"})  # fmt: skip
    m3 = scores.get("3 painted")
    if m3 is not None:
        d_only = m3[m3.sensors == "D1,2,3"]["accuracy"].mean()
        with_p = m3[m3.sensors.str.contains("P")]["accuracy"].mean()
        rows.append({"quantity": "modality 3: accuracy, D-only models", "paper": 100,
                     "here": round(float(d_only), 1)})  # fmt: skip
        rows.append({"quantity": "modality 3: accuracy, models with P",
                     "paper": "< 100 (false positives)",
                     "here": round(float(with_p), 1)})  # fmt: skip
    return pd.DataFrame(rows), summary["nodes"]


@pytest.mark.parametrize("seed", [None, 0, 1, 2])
@pytest.mark.parametrize("modalities", [("1", "2", "3"), ("1",), ("2", "3"), ()])
def test_online_comparison_equals_notebook_60s_table(seed, modalities):
    import numpy as np
    import pandas as pd

    rows = online_scores()
    if seed is not None:  # random scores (ties broken as before too: seed None has only ties)
        rng = np.random.default_rng(seed)
        for r in rows:
            r.update({k: float(rng.choice([rng.uniform(0, 100), 100.0])) for k in
                      ("f1", "recall", "accuracy")})  # fmt: skip
    scores = pd.DataFrame([r for r in rows if r["modality"][0] in modalities],
                          columns=list(rows[0]))  # fmt: skip
    visited = [*(m for m in scores["modality"] for _ in range(3)), "1 single and multiple"]
    old, n_nodes = _old_online_comparison(scores, visited)
    new = report.online_comparison(scores, n_nodes=n_nodes)
    pd.testing.assert_frame_equal(new, old, check_exact=True)
    assert new.to_dict("records") == old.to_dict("records")
    assert [type(v) for v in new.get("here", [])] == [type(v) for v in old.get("here", [])]


def test_online_comparison_and_findings_agree():
    import pandas as pd

    scores = online_scores(m1_f1=91.25, painted=(97.5, 42.5))
    table = report.online_comparison(scores, n_nodes={m["modality"]: 7 for m in scores})
    here = dict(zip(table["quantity"], table["here"], strict=True))
    assert here["modality 1: RF D1,2+P F1"] == 91.25
    assert here["modality 3: accuracy, D-only models"] == 97.5
    assert here["modality 3: accuracy, models with P"] == 42.5
    found = {f["id"]: f for f in report.findings({"60_online_experiment": {"scores": scores}})}
    assert found["online_f1"]["measured"].startswith("F1 91.2")
    assert found["painted_fool_p"]["measured"].startswith("accuracy: D-only 97.5, with P 42.5")
    assert report.online_comparison(pd.DataFrame(), n_nodes={}).empty
    # a model beyond the paper's three (the level forest) is shown, not counted in its claims
    beyond = [{**r, "model": "RF-level", "accuracy": 0.0 if "P" not in r["sensors"] else 100.0}
              for r in scores if r["modality"] == "3 painted" and r["model"] == "RF"]  # fmt: skip
    table = report.online_comparison(scores + beyond, n_nodes={m["modality"]: 7 for m in scores})
    assert dict(zip(table["quantity"], table["here"], strict=True)) == here
    results = {"60_online_experiment": {"scores": scores + beyond}}
    found = {f["id"]: f for f in report.findings(results)}
    assert found["painted_fool_p"]["measured"].startswith("accuracy: D-only 97.5, with P 42.5")


def test_online_and_geometry_findings_are_judged_on_their_intervals():
    """A point above the criterion, an interval across it: undecided, not reproduced."""
    res = full_results()
    assert verdicts(res)["online_f1"] is True and verdicts(res)["mre_length_physical"] is True
    res["60_online_experiment"]["intervals"] = [
        {"finding": "online_f1", "statistic": "RF D1,2+P F1", "mean": 95.0, "low": 80.0,
         "high": 99.0, "method": "bootstrap over 10 explorations (1000 resamples)", "n_units": 10},
    ]  # fmt: skip
    res["70_geometry_mre"]["mre_intervals"] = [
        {"quantity": "length", "mean": 17.0, "low": 30.0, "high": 40.0, "method": "bootstrap",
         "n_units": 9},
    ]  # fmt: skip
    got = {f["id"]: f for f in report.findings(res)}
    assert got["online_f1"]["verdict"] == "undecided" and got["online_f1"]["reproduced"] is None
    iv = got["online_f1"]["interval"]
    assert (iv["low"], iv["high"]) == (80.0 - 88.5, 99.0 - 88.5)
    assert iv["method"].startswith("bootstrap over 10 explorations")
    # An MRE interval wholly above its limit (23 %): not reproduced, whatever the point says.
    assert got["mre_length_physical"]["verdict"] == "not reproduced"
    assert got["mre_length_physical"]["interval"]["high"] == 23.0 - 30.0
    # The findings without intervals in the file keep their point verdicts.
    assert got["online_recall"]["verdict"] == "reproduced"
    assert got["online_recall"]["interval"]["method"] == "point"
