"""The two-sample test of feature tables and the transfer matrix on real recordings."""

import numpy as np
import pandas as pd
import pytest

from cracklib.metrics import two_sample_test
from cracklib.pipeline import experiments, transfer
from cracklib.types import CHANNELS, Recording


def table(rng, n, shift=0.0, cols=("a", "b", "c")):
    return pd.DataFrame({c: rng.normal(shift if c == "a" else 0.0, 1.0, n) for c in cols})


def test_two_samples_of_one_distribution_are_not_told_apart():
    rng = np.random.default_rng(0)
    aucs = [two_sample_test(table(rng, 40), table(rng, 40), seed=s)["auc"] for s in range(3)]
    assert 0.3 < np.mean(aucs) < 0.7
    res = two_sample_test(table(rng, 40), table(rng, 40, shift=2.5), n_permutations=9)
    assert res["auc"] > 0.9 and res["p_value"] == pytest.approx(0.1)
    assert res["null_q95"] < 0.8 and res["features"]["feature"].iloc[0] == "a"
    assert res["features"].loc[0, "median_b"] > res["features"].loc[0, "median_a"]


def test_the_two_sample_test_is_seeded_and_checks_its_input():
    rng = np.random.default_rng(1)
    a, b = table(rng, 30), table(rng, 30, shift=1.0)
    first, again = two_sample_test(a, b, seed=4), two_sample_test(a, b, seed=4)
    assert first["auc"] == again["auc"] and first["p_value"] == again["p_value"]
    pd.testing.assert_frame_equal(first["features"], again["features"])
    with pytest.raises(ValueError, match="same feature columns"):
        two_sample_test(a, b[["a", "b"]])
    with pytest.raises(ValueError, match="fewer than n_splits"):
        two_sample_test(a.iloc[:3], b)
    with pytest.raises(ValueError, match="NaN or inf"):
        two_sample_test(a.assign(a=np.nan), b)
    with pytest.raises(TypeError, match="DataFrame"):
        two_sample_test(a.to_numpy(), b)


def test_the_papers_row_implies_its_balance():
    b = transfer.paper_balance(**transfer.PAPER_REAL_ROW)
    assert b["prevalence"] == pytest.approx(0.556, abs=0.002)
    assert b["balanced_accuracy"] == pytest.approx(87.2, abs=0.05)
    # The same recall and specificity give the paper's F1 at its balance, and less at 25 %.
    f_paper = transfer.f1_at_balance(recall=99.2, specificity=b["specificity"],
                                     prevalence=b["prevalence"])  # fmt: skip
    assert f_paper == pytest.approx(90.6, abs=2.5)
    assert transfer.f1_at_balance(recall=99.2, specificity=b["specificity"], prevalence=0.25) < 75
    assert np.isnan(transfer.f1_at_balance(recall=0.0, specificity=100.0, prevalence=0.5))
    with pytest.raises(ValueError):
        transfer.paper_balance(accuracy=0.0, precision=50.0, recall=50.0)


def slides(rng, n_per_kind=12, reps=(1, 2, 3)):
    """Synthetic 'real' slides: a crack is a P dip; the other kinds are not."""
    out = []
    t = np.arange(1200) / 400.0
    for kind in ("flat", "crack", "bump", "wavy"):
        for k in range(n_per_kind):
            p = 500 + rng.normal(0, 2, t.size)
            if kind == "crack":
                p -= 200 * ((t > 1.0) & (t < 1.6))
            if kind == "bump":
                p += 20 * np.exp(-((t - 1.5) ** 2) / 0.1)
            chans = {c: (p if c == "P" else 600 + rng.normal(0, 2, t.size)) for c in CHANNELS}
            out.append(
                Recording(
                    t,
                    chans,
                    {
                        "acquisition_id": f"{kind}-{k}",
                        "surface_kind": kind,
                        "repetition": reps[k % len(reps)],
                        "label": "crack" if kind == "crack" else "no_crack",
                    },
                )
            )
    return out


def test_the_real_rows_leave_one_repetition_out(tmp_path, monkeypatch):
    from cracklib import tactile
    from cracklib.pipeline import paths

    monkeypatch.setattr(paths, "PROCESSED", tmp_path)  # the real rows' forests are cached
    recs = slides(np.random.default_rng(0))
    data = experiments.prepare_setup("real", recs, with_images=False)
    kinds = [r.meta["surface_kind"] for r in recs]
    reps = [r.meta["repetition"] for r in recs]
    rows = transfer.transfer_matrix(data, kinds, groups=reps, subsets=["P", "D1,2,3"],
                                    seeds=(0, 1))  # fmt: skip
    by = {r["sensors"]: r for r in rows}
    assert {r["train"] for r in rows} == {"real"} and by["P"]["n_seeds"] == 2
    assert by["P"]["balanced_accuracy"] > 95 and by["P"]["called_crack"]["crack"] > 95
    assert by["P"]["called_crack"]["flat"] < 5
    assert by["D1,2,3"]["balanced_accuracy"] < 75  # D carries no crack here
    assert set(by["P"]["called_crack"]) == {"flat", "crack", "bump", "wavy"}
    assert by["P"]["f1_paper_balance"] > 90
    # 2 subsets x 2 seeds x one forest per left-out repetition, stored; a rerun reads them
    n_reps = len(set(reps))
    assert len(list((tmp_path / "models").glob("rf_real_*.pkl"))) == 4 * n_reps
    monkeypatch.setattr(tactile, "fit_rf", lambda *a, **k: 1 / 0)
    again = transfer.transfer_matrix(data, kinds, groups=reps, subsets=["P", "D1,2,3"],
                                     seeds=(0, 1))  # fmt: skip
    assert again == rows
    with pytest.raises(ValueError, match="one kind per test recording"):
        transfer.transfer_matrix(data, kinds[:-1], groups=reps)
    with pytest.raises(ValueError, match="at least two groups"):
        transfer.transfer_matrix(data, kinds, groups=[1] * len(kinds))
    with pytest.raises(ValueError, match="trains"):
        transfer.transfer_matrix(data, kinds, trains={"lab": data})


def test_rows_over_data_realisations(tmp_path, monkeypatch):
    """Emulated rows over realisations: n_data_seeds, an interval, networks paired k on k."""
    from cracklib.pipeline import paths

    monkeypatch.setattr(paths, "PROCESSED", tmp_path)  # the models' cache
    test_recs = slides(np.random.default_rng(0))
    test = experiments.prepare_setup("real", test_recs, with_images=False)
    kinds = [r.meta["surface_kind"] for r in test_recs]
    realisations = [(d, experiments.prepare_setup("panda", slides(np.random.default_rng(d + 1)),
                                                  with_images=False))
                    for d in (0, 1000, 2000)]  # fmt: skip
    rows = transfer.transfer_matrix(test, kinds, trains={"panda": realisations},
                                    subsets=["P"], seeds=(0, 1))  # fmt: skip
    (row,) = rows
    assert (row["n_data_seeds"], row["n_seeds"], row["n_runs"]) == (3, 2, 6)
    low, high = row["balanced_accuracy_low"], row["balanced_accuracy_high"]
    assert low <= row["balanced_accuracy"] <= high
    assert row["interval"].startswith("t over 3 data seeds")
    paired = transfer.transfer_matrix(test, kinds, trains={"panda": realisations[:2]},
                                      subsets=["P"], seeds=(0, 1), paired=True)  # fmt: skip
    assert (paired[0]["n_data_seeds"], paired[0]["n_runs"]) == (2, 2)
    with pytest.raises(TypeError, match="trains\\['panda'\\]"):
        transfer.transfer_matrix(test, kinds, trains={"panda": [(0, "not a setup")]})
