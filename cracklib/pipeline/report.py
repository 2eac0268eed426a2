"""The report: the paper's findings, checked against a run's results files.

Notebook ``90_report`` calls this module. It reads nothing but the results
files the notebooks wrote (``reports/<run>/results/<notebook>.json``, read by
:func:`cracklib.pipeline.io.read_run`) and the runner's record (``suite.json``), and
turns them into

- :func:`findings`: one row per claim of the paper, with the paper's figure,
  the measured one, the rule that decides ``reproduced`` and the verdict
  (and, when the sensitivity sweep ran, ``over_range``: whether that verdict
  holds over the emulator's plausible physics, :mod:`cracklib.pipeline.sensitivity`);
- :func:`summary`: the findings, profile, seed and
  package versions, for ``reports/<run>/results/summary.json``;
- :func:`comparison_tables`: every reproduced table beside the paper's numbers;
- :func:`online_comparison`: the online experiment's figures beside the
  paper's (notebook ``60_online_experiment`` shows and stores it).

A finding whose notebook did not run has ``measured``, ``verdict`` and
``reproduced`` set to ``None``: the report says "not run" rather than guessing.

Verdicts
--------
A finding joins comparisons (its ``components``), each a *margin* that is
above 0 where the comparison holds, with a 95 % interval
(:mod:`cracklib.pipeline.intervals`): differences of notebook 50's rows paired
by data realisation, a bootstrap over explorations for the online figures
(:func:`online_intervals`) and over cracks for the MREs
(:func:`geometry_intervals`). The ``verdict`` is ``'reproduced'`` when every
comparison holds over its whole interval, ``'not reproduced'`` when one fails
over its whole interval, else ``'undecided'``; ``interval`` is the deciding
comparison and ``reproduced`` is True / False only where the verdict is
decided. A results file without the runs or intervals (an older run) is
judged on its means, and says so (``method`` ``'point'``).

Tolerances
----------
Where the paper gives a level ("F1 ~93.5", "length MRE ~18 %"), a finding is
*reproduced* when the emulator does at least as well within a tolerance:
scores at least the paper's minus :data:`SCORE_TOLERANCE` points, errors at
most the paper's plus :data:`ERROR_TOLERANCE` points. Both are stated in
each finding's ``criterion``. Doing much better than the paper counts as
reproduced (the method works at least as claimed) but the report shows both
numbers, so an emulator that is easier than the real rig is visible.

Examples
--------
>>> rows = findings({})  # nothing ran yet
>>> rows[0]["id"], rows[0]["reproduced"]
('planning_speed', None)
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cracklib.pipeline.intervals import difference_interval
from cracklib.pipeline.suite import (
    FEATURE_EXTRACTION,
    GEOMETRY_MRE,
    IMAGE_PROCESSING,
    MODEL_TRAINING,
    ONLINE_EXPERIMENT,
    PATH_PLANNING,
)

__all__ = [
    "ERROR_TOLERANCE",
    "FINDING_IDS",
    "SCORE_TOLERANCE",
    "comparison_tables",
    "compare_runs",
    "findings",
    "findings_frame",
    "findings_markdown",
    "geometry_intervals",
    "interval_text",
    "offline_findings",
    "online_comparison",
    "online_intervals",
    "parameters_table",
    "sim_to_real_finding",
    "summary",
    "table_style",
    "timings",
    "verdict_flips",
]

#: How a table shows a score that is undefined (recall over scans with no crack).
UNDEFINED = "undefined: no crack"
SCORE_TOLERANCE = 5.0  # percentage points below the paper's F1 / recall still reproduce it
ERROR_TOLERANCE = 5.0  # percentage points above the paper's MRE still reproduce it
WITH_P = ("P", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P")
D_PLUS_P = ("D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P")
_MODELS = ("RF", "CNN", "M-CNN")
_ONLINE = ("RF", "D1,2+P")  # the paper's online classifier (and notebook 60's default)

FINDING_IDS = (
    "planning_speed",
    "rf_most_balanced",
    "d_only_generalise_worst",
    "p_fixes_d_only",
    "time_features_degrade",
    "sim_to_real",
    "online_f1",
    "online_recall",
    "occluded_found",
    "painted_fool_p",
    "mre_length",
    "mre_width",
    "mre_orientation",
    "mre_branches",
    "mre_length_physical",
    "mre_width_physical",
    "mre_orientation_physical",
    "mre_branches_physical",
)


def _frame(records):
    import pandas as pd

    if isinstance(records, pd.DataFrame):
        return records
    return pd.DataFrame(records if records is not None else [])


def _finding(id_, claim, source, paper, criterion, measured=None, reproduced=None, *,
             components=None):  # fmt: skip
    """A finding's record; its verdict from ``components`` (the comparisons it joins).

    Without components the verdict is the boolean ``reproduced`` (a point
    judgement: figures without a draw, or a table without its runs).
    """
    from cracklib.pipeline import intervals as iv

    if components is not None and measured is not None:
        verdict = iv.all_of(c["verdict"] for c in components)
        interval = _deciding(components)
    else:
        verdict = (None if reproduced is None
                   else iv.REPRODUCED if reproduced else iv.NOT_REPRODUCED)  # fmt: skip
        interval = None
        components = None
    return {
        "id": id_,
        "claim": claim,
        "source": source,
        "paper": paper,
        "measured": measured,
        "criterion": criterion,
        "verdict": verdict,
        "reproduced": iv.as_bool(verdict),
        "interval": interval,
        "components": components,
    }


def _component(what: str, interval: dict, op: str = ">=") -> dict:
    """One comparison of a finding: ``interval <op> 0`` (a margin), judged three ways."""
    from cracklib.pipeline.intervals import compare

    keep = ("mean", "low", "high", "level", "method")
    out = {"what": what, "op": op, **{k: interval.get(k) for k in keep}}
    out["verdict"] = compare(interval, op, 0.0)
    return out


def _deciding(components) -> dict | None:
    """The component that decides the joined verdict: the one with the least margin."""
    if not components:
        return None

    def margin(c):
        lo = c.get("low")
        v = lo if lo is not None and np.isfinite(lo) else c.get("mean")
        return float(v) if v is not None and np.isfinite(v) else np.inf

    failing = [c for c in components if c["verdict"] == "not reproduced"]
    pool = failing or [c for c in components if c["verdict"] == "undecided"] or components
    return dict(min(pool, key=margin))


def _point(value: float) -> dict:
    """A margin without runs behind it: judged on its value (``method`` 'point')."""
    return {"mean": float(value), "low": None, "high": None, "method": "point"}


# ---------------------------------------------------------------------------
# The offline table's findings (notebook 50): shared with that notebook
# ---------------------------------------------------------------------------
def offline_findings(cross, *, models=_MODELS, runs=None) -> list[dict]:
    """The four findings of the cross-setup table (train panda, test rig 2020).

    Parameters
    ----------
    cross : pandas.DataFrame or list of dict
        :func:`cracklib.pipeline.experiments.summarise` of the cross-setup evaluation:
        columns ``model``, ``sensors``, ``f1_mean``, ``f1_std``; rows for
        RF, CNN and M-CNN over the six subsets and RF-time over the subsets
        with P.
    models : sequence of str
        The models "every model" means (default RF, CNN and M-CNN: the
        paper's). With fewer, the findings are judged on those alone
        (``('RF',)``: :func:`cracklib.pipeline.sensitivity.rf_verdicts`);
        ``rf_most_balanced``, a comparison, then needs RF and another model,
        else its verdict is None. Missing rows of one of them: every verdict
        None.

    Returns
    -------
    list of dict
        Findings ``rf_most_balanced``, ``d_only_generalise_worst``,
        ``p_fixes_d_only``, ``time_features_degrade`` (see :func:`findings`).

    Examples
    --------
    >>> rows = []
    >>> for m, base in (("RF", 86), ("CNN", 75), ("M-CNN", 80), ("RF-time", 60)):
    ...     for s in ("P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P"):
    ...         rows.append({"model": m, "sensors": s, "f1_std": 1.0 if m == "RF" else 4.0,
    ...                      "f1_mean": 10.0 if s == "D1,2,3" else float(base)})
    >>> [f["reproduced"] for f in offline_findings(rows)]
    [True, True, True, True]
    >>> rf_only = [r for r in rows if r["model"] in ("RF", "RF-time")]
    >>> [f["reproduced"] for f in offline_findings(rf_only)]
    [None, None, None, None]
    >>> [f["reproduced"] for f in offline_findings(rf_only, models=("RF",))]
    [None, True, True, True]
    """
    cross = _frame(cross)
    runs = None if runs is None else _frame(runs)
    out = []
    claim = {
        "rf_most_balanced": "RF with DWT + FFT features is the most balanced model across setups "
        "(highest mean F1 and lowest spread over seeds, subsets with P)",
        "d_only_generalise_worst": "deformation-only sensors (D1,2,3) generalise worst across "
        "setups, for every model",
        "p_fixes_d_only": "adding P fixes it: every D+P subset beats D1,2,3 by more than 10 F1 "
        "points, for every model",
        "time_features_degrade": "time-domain features degrade across setups where the frequency "
        "features hold (RF, mean F1 over subsets with P, at least 5 points lower)",
    }
    paper = {
        "rf_most_balanced": "RF F1 88.0-88.3 (std <= 1.0); CNN 68.7-77.2; M-CNN 62.0-80.3",
        "d_only_generalise_worst": "D1,2,3 F1: RF 39.8, CNN 44.7, M-CNN 47.0",
        "p_fixes_d_only": "D+P F1: RF >= 88.0, CNN >= 68.7, M-CNN >= 73.2",
        "time_features_degrade": "the authors' earlier time-domain features did not transfer",
    }
    criterion = {
        "rf_most_balanced": "RF's mean F1 over subsets with P is the highest and its spread over "
        "seeds the lowest of the three models (each difference's interval; the spreads by an F "
        "interval of their ratio)",
        "d_only_generalise_worst": "each model's D1,2,3 F1 is at most its F1 on every subset with "
        "P (each paired difference's interval)",
        "p_fixes_d_only": "each model's F1 on every D+P subset > its D1,2,3 F1 + 10 (each paired "
        "difference's interval)",
        "time_features_degrade": "RF-time mean F1 (subsets with P) < RF mean F1 - 5 (the paired "
        "difference's interval)",
    }
    models = tuple(models)
    for m in models:
        if m not in _MODELS:
            raise ValueError(f"'models' must be among {', '.join(_MODELS)}, got {m!r}.")
    if not models:
        raise ValueError("'models' must name at least one model.")
    needed = {"model", "sensors", "f1_mean", "f1_std"}
    have = set(cross["model"]) if "model" in cross else set()
    if not needed <= set(cross.columns) or not set(models) <= have:
        return [_finding(k, claim[k], MODEL_TRAINING, paper[k], criterion[k]) for k in claim]
    f1 = cross.set_index(["model", "sensors"])["f1_mean"]
    std = cross.set_index(["model", "sensors"])["f1_std"]
    if runs is not None and not {"model", "sensors", "seed", "f1"} <= set(runs.columns):
        raise ValueError("'runs' needs the columns model, sensors, seed and f1 "
                         "(cracklib.pipeline.experiments.runs_table).")  # fmt: skip

    def subset(series, model, sensors):
        return series[model].reindex(list(sensors)).dropna()

    def per_run(model, sensors):
        """The model's runs, F1 averaged over ``sensors`` per (data seed, model seed)."""
        sel = runs[(runs["model"] == model) & runs["sensors"].isin(list(sensors))]
        if "data_seed" not in sel:
            sel = sel.assign(data_seed=0)
        return sel.groupby(["data_seed", "seed"], as_index=False)["f1"].mean()

    def difference(a, sa, b, sb, offset=0.0):
        """Interval of mean F1 of (a over sa) - (b over sb) - offset."""
        if runs is None:
            return _point(float(subset(f1, a, sa).mean()) - float(subset(f1, b, sb).mean())
                          - offset)  # fmt: skip
        return difference_interval(per_run(a, sa), per_run(b, sb), "f1", offset=offset)

    balance = {
        m: (float(subset(f1, m, WITH_P).mean()), float(subset(std, m, WITH_P).mean()))
        for m in dict.fromkeys(("RF", *models))
        if m in have
    }
    comps = None
    if "RF" in models and len(models) > 1:
        comps = []
        for m in models:
            if m == "RF":
                continue
            comps.append(_component(f"mean F1 with P: RF - {m}",
                                    difference("RF", WITH_P, m, WITH_P)))  # fmt: skip
            comps.append(_component(f"spread: 1 - var(RF) / var({m}) (seeds, subsets with P)",
                                    _spread_margin(cross, runs, "RF", m)))  # fmt: skip
    out.append(
        _finding(
            "rf_most_balanced",
            claim["rf_most_balanced"],
            MODEL_TRAINING,
            paper["rf_most_balanced"],
            criterion["rf_most_balanced"],
            "; ".join(f"{m}: F1 {b[0]:.1f}, seed std {b[1]:.1f}" for m, b in balance.items()),
            components=comps,
        )  # fmt: skip
    )
    d_only = {m: float(f1.get((m, "D1,2,3"), np.nan)) for m in models}
    comps = [_component(f"{m}: F1 {s} - D1,2,3", difference(m, [s], m, ["D1,2,3"]))
             for m in models for s in WITH_P if (m, s) in f1.index]  # fmt: skip
    out.append(
        _finding(
            "d_only_generalise_worst",
            claim["d_only_generalise_worst"],
            MODEL_TRAINING,
            paper["d_only_generalise_worst"],
            criterion["d_only_generalise_worst"],
            "D1,2,3 F1: " + ", ".join(f"{m} {d_only[m]:.1f}" for m in models),
            components=comps,
        )  # fmt: skip
    )
    dp_min = {m: float(subset(f1, m, D_PLUS_P).min()) for m in models}
    comps = [_component(f"{m}: F1 {s} - D1,2,3 - 10", difference(m, [s], m, ["D1,2,3"], 10.0), ">")
             for m in models for s in D_PLUS_P if (m, s) in f1.index]  # fmt: skip
    out.append(
        _finding(
            "p_fixes_d_only",
            claim["p_fixes_d_only"],
            MODEL_TRAINING,
            paper["p_fixes_d_only"],
            criterion["p_fixes_d_only"],
            "lowest D+P F1: " + ", ".join(f"{m} {dp_min[m]:.1f}" for m in models),
            components=comps,
        )  # fmt: skip
    )
    if "RF-time" in have and "RF" in balance:
        t_mean = float(subset(f1, "RF-time", WITH_P).mean())
        measured = f"RF-time {t_mean:.1f} vs RF {balance['RF'][0]:.1f}"
        comps = [_component("mean F1 with P: RF - RF-time - 5",
                            difference("RF", WITH_P, "RF-time", WITH_P, 5.0), ">")]  # fmt: skip
    else:
        measured = comps = None
    out.append(
        _finding(
            "time_features_degrade",
            claim["time_features_degrade"],
            MODEL_TRAINING,
            paper["time_features_degrade"],
            criterion["time_features_degrade"],
            measured,
            components=comps,
        )  # fmt: skip
    )
    return out


def _spread_margin(cross, runs, a: str, b: str) -> dict:
    """``1 - var(a) / var(b)``: the variance over seeds averaged over the subsets with P."""
    from cracklib.pipeline.intervals import ratio_interval

    if runs is None:
        sa = cross[(cross["model"] == a) & cross["sensors"].isin(WITH_P)]["f1_std"]
        sb = cross[(cross["model"] == b) & cross["sensors"].isin(WITH_P)]["f1_std"]
        return _point(float(sb.mean()) - float(sa.mean()))

    def var_n(model):
        sel = runs[(runs["model"] == model) & runs["sensors"].isin(WITH_P)]
        g = sel.groupby("sensors")["f1"]
        return float(g.var(ddof=1).mean()), int(g.size().min())

    (va, na), (vb, nb) = var_n(a), var_n(b)
    r = ratio_interval(va, na, vb, nb)
    low = None if r["high"] is None else 1.0 - r["high"]
    high = None if r["low"] is None else 1.0 - r["low"]
    return {"mean": 1.0 - r["mean"], "low": low, "high": high, "method": r["method"]}


# ---------------------------------------------------------------------------
# Every finding
# ---------------------------------------------------------------------------
def sim_to_real_finding(rows) -> dict:
    """The paper's cross-setup result, tested on the authors' real 2020 recordings.

    Parameters
    ----------
    rows : pandas.DataFrame, list of dict or None
        Notebook 50's ``sim_to_real`` rows, the transfer matrix of
        :func:`cracklib.pipeline.transfer.transfer_matrix` (``train``, ``model``,
        ``sensors``, ``balanced_accuracy``, ``f1``, ``recall``...; percent, means
        over seeds). Rows without ``train`` count as trained on the Panda.

    Returns
    -------
    dict
        The finding ``sim_to_real``: reproduced when RF D2,3+P, trained on
        emulated Panda data, reaches on the real slides the balanced accuracy
        the paper's row implies (87.2: :func:`~cracklib.pipeline.transfer.paper_balance`
        of its accuracy, precision and recall). Balanced accuracy, not F1: the
        public files hold 25 % cracks where the paper's set holds ~56 %, and F1
        moves with the balance.

    Examples
    --------
    >>> row = {"train": "panda", "model": "RF", "sensors": "D2,3+P", "balanced_accuracy": 90.0,
    ...        "f1": 85.0, "recall": 99.0, "specificity": 81.0, "f1_paper_balance": 89.0}
    >>> sim_to_real_finding([row])["reproduced"]
    True
    >>> sim_to_real_finding([{**row, "balanced_accuracy": 80.0}])["reproduced"]
    False
    >>> sim_to_real_finding(None)["reproduced"] is None
    True
    """
    from cracklib.pipeline.transfer import PAPER_REAL_ROW, paper_balance

    target = paper_balance(**PAPER_REAL_ROW)["balanced_accuracy"]
    claim = ("a model trained on the Panda's data classifies the 2020 rig's real recordings "
             "(RF, DWT + FFT, D2,3+P)")  # fmt: skip
    paper = (f"F1 88.27, recall 99.2, accuracy 88.56: balanced accuracy {target:.1f} "
             "(trained on the real Panda data)")  # fmt: skip
    criterion = (f"balanced accuracy of RF D2,3+P, trained on emulated Panda data only, on the "
                 f"real slides >= {target:.1f}")  # fmt: skip
    frame = _frame(rows) if rows is not None else None
    if frame is None or frame.empty or "balanced_accuracy" not in frame:
        return _finding("sim_to_real", claim, MODEL_TRAINING, paper, criterion)
    if "train" in frame:
        frame = frame[frame["train"] == "panda"]
    best = frame[(frame["model"] == "RF") & (frame["sensors"] == "D2,3+P")]
    if best.empty:
        return _finding("sim_to_real", claim, MODEL_TRAINING, paper, criterion)
    r = best.iloc[0]
    top = frame.sort_values("balanced_accuracy", ascending=False).iloc[0]
    measured = (f"RF D2,3+P balanced accuracy {r['balanced_accuracy']:.1f} (recall "
                f"{r['recall']:.1f}, F1 {r['f1']:.1f}, F1 at the paper's balance "
                f"{r.get('f1_paper_balance', float('nan')):.1f}); best row {top['model']} "
                f"{top['sensors']} {top['balanced_accuracy']:.1f}")  # fmt: skip
    low, high = r.get("balanced_accuracy_low"), r.get("balanced_accuracy_high")
    if "balanced_accuracy_low" in r:
        ok = low is not None and np.isfinite(low) and high is not None and np.isfinite(high)
        margin = {"mean": float(r["balanced_accuracy"]) - target,
                  "low": float(low) - target if ok else None,
                  "high": float(high) - target if ok else None,
                  "method": r.get("interval") or "no interval"}  # fmt: skip
    else:
        margin = _point(float(r["balanced_accuracy"]) - target)
    comps = [_component(f"RF D2,3+P balanced accuracy - {target:.1f}", margin)]
    return _finding("sim_to_real", claim, MODEL_TRAINING, paper, criterion, measured,
                    components=comps)  # fmt: skip


def _planning(results, paper):
    claim = (
        "planned exploration is much faster than the raster scan (~30 s per branch against "
        "~5 min per tile)"
    )
    p = paper.get("timing", {})
    paper_text = (
        f"raster {p.get('raster_scan_s', 300)} s; planned "
        f"{p.get('planned_per_branch_s', 30)} s per branch"
    )
    crit = "planned time per branch within 30 % of 30 s and at least 2x faster than the raster"
    s = results.get(PATH_PLANNING, {}).get("summary")
    if not s:
        return _finding("planning_speed", claim, PATH_PLANNING, paper_text, crit)
    per_branch = float(s["planned_s_per_branch_mean"])
    ref = float(p.get("planned_per_branch_s", 30))
    measured = (
        f"raster {s['raster_s']:.0f} s; planned {per_branch:.1f} s per branch, "
        f"{s['planned_s_mean']:.0f} s per tile (x{s['speedup_mean']:.1f} faster)"
    )
    tiles = results.get(PATH_PLANNING, {}).get("tiles") or []
    if len(tiles) < 2:  # a results file without its tiles: judged on the means
        ok = abs(per_branch - ref) / ref <= 0.3 and float(s["speedup_mean"]) >= 2
        return _finding("planning_speed", claim, PATH_PLANNING, paper_text, crit, measured, ok)
    from cracklib.pipeline.intervals import mean_interval

    # The robot's time is a deterministic function of a tile's plan; the tiles are the draw.
    pb = mean_interval([t["planned s per branch"] for t in tiles], unit="tiles")
    up = mean_interval([t["speed-up"] for t in tiles], unit="tiles")

    lo, hi = 0.7 * ref, 1.3 * ref
    comps = [_component(f"planned s per branch - {lo:.0f}", _shifted(pb, lo, "")),
             _component(f"{hi:.0f} - planned s per branch", _shifted(pb, hi, "", below=True)),
             _component("speed-up over the raster - 2", _shifted(up, 2.0, ""))]  # fmt: skip
    return _finding("planning_speed", claim, PATH_PLANNING, paper_text, crit, measured,
                    components=comps)  # fmt: skip


def _online_row(scores, modality, model, sensors):
    if scores.empty or "modality" not in scores:
        return None
    sel = scores[
        (scores["modality"].str.startswith(modality))
        & (scores["model"] == model)
        & (scores["sensors"] == sensors)
    ]
    return None if sel.empty else sel.iloc[0]


def _painted_accuracy(m3):
    """Mean accuracy of the paper's D1,2,3 models and of its models with P on the painted nodes.

    The paper's three models only: the intervals' classifiers (:data:`ONLINE_CLASSIFIERS`).
    """
    m3 = m3[m3["model"].isin(_MODELS)]
    d_only = m3[m3["sensors"] == "D1,2,3"]["accuracy"].mean()
    with_p = m3[m3["sensors"].str.contains("P")]["accuracy"].mean()
    return d_only, with_p


def _modality(scores, prefix: str):
    """The rows of the modality whose name starts with ``prefix`` (index 0..), or None."""
    if scores.empty or "modality" not in scores:
        return None
    for name, rows in scores.groupby("modality"):
        if str(name).startswith(prefix):
            return rows.reset_index(drop=True)
    return None


def online_comparison(scores, *, n_nodes: Mapping[str, int], paper: Mapping | None = None):
    """The online experiment's figures beside the paper's, one row per quantity.

    The table notebook ``60_online_experiment`` shows and stores as
    ``comparison`` (and :func:`comparison_tables` shows as ``online``); the
    findings ``online_f1``, ``online_recall``, ``occluded_found`` and
    ``painted_fool_p`` judge the same rows.

    Parameters
    ----------
    scores : pandas.DataFrame or list of dict
        :func:`cracklib.pipeline.experiments.score_groups` of the scanned nodes grouped
        by ``modality`` (names starting ``1``, ``2``, ``3``): columns
        ``modality``, ``model``, ``sensors``, ``f1``, ``recall``, ``accuracy``.
    n_nodes : mapping of str to int
        Nodes explored per modality name.
    paper : mapping, optional
        :func:`cracklib.pipeline.io.paper_results` (read when not given).

    Returns
    -------
    pandas.DataFrame
        Columns ``quantity``, ``paper``, ``here``; rows for the modalities
        present in ``scores``: modality 1 (nodes, RF D1,2+P F1, M-CNN
        D1,2,3+P recall, the best F1 and recall here), modality 2 (RF D1,2,3+P
        accuracy / F1), modality 3 (mean accuracy of the D-only models and of
        the models with P).

    Examples
    --------
    >>> rows = [{"modality": "3 painted", "model": "RF", "sensors": s, "f1": 0.0,
    ...          "recall": float("nan"), "accuracy": a}
    ...         for s, a in (("D1,2,3", 100.0), ("P", 40.0), ("D1,2+P", 60.0))]
    >>> online_comparison(rows, n_nodes={"3 painted": 5})["here"].tolist()
    [100.0, 50.0]
    """
    import pandas as pd

    if paper is None:
        from cracklib.pipeline.io import paper_results

        paper = paper_results()
    paper = paper["online"]
    scores = _frame(scores)
    rows = []
    m1 = _modality(scores, "1")
    if m1 is not None:
        best_f1 = m1.loc[m1["f1"].idxmax()]
        best_rec = m1.sort_values(["recall", "f1"], ascending=False).iloc[0]
        rf_d12p = m1[(m1.model == "RF") & (m1.sensors == "D1,2+P")].iloc[0]
        mcnn = m1[(m1.model == "M-CNN") & (m1.sensors == "D1,2,3+P")].iloc[0]
        rows += [
            {"quantity": "modality 1: nodes explored", "paper": paper["modality1"]["nodes"],
             "here": n_nodes[m1["modality"].iloc[0]]},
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
    m2 = _modality(scores, "2")
    if m2 is not None:
        r = m2[(m2.model == "RF") & (m2.sensors == "D1,2,3+P")].iloc[0]
        rows.append({"quantity": "modality 2: RF D1,2,3+P accuracy / F1", "paper": "100 / 100",
                     "here": f"{r.accuracy:.1f} / {r.f1:.1f}"})  # fmt: skip
    m3 = _modality(scores, "3")
    if m3 is not None:
        d_only, with_p = _painted_accuracy(m3)
        rows.append({"quantity": "modality 3: accuracy, D-only models", "paper": 100,
                     "here": round(float(d_only), 1)})  # fmt: skip
        rows.append({"quantity": "modality 3: accuracy, models with P",
                     "paper": "< 100 (false positives)",
                     "here": round(float(with_p), 1)})  # fmt: skip
    return pd.DataFrame(rows)


def _by_cover(table) -> str:
    """'' or ' (recall: screws 100.0, textile 82.4)' for RF D1,2,3+P per occluder."""
    if table.empty or "cover" not in table:
        return ""
    sel = table[(table["model"] == "RF") & (table["sensors"] == "D1,2,3+P")]
    parts = [f"{c} {float(v):.1f}" for c, v in zip(sel["cover"], sel["recall"], strict=True)]
    return f" (recall: {', '.join(parts)})" if parts else ""


def _shifted(iv, by: float, what: str, *, below: bool = False) -> dict:
    """An interval of a statistic -> the margin ``statistic - by`` (a component's input).

    ``below``: the margin ``by - statistic`` (its bounds swap).
    """
    sign = -1.0 if below else 1.0

    def sub(v):
        return None if v is None or not np.isfinite(v) else sign * (float(v) - by)

    low, high = sub(iv.get("low")), sub(iv.get("high"))
    if below:
        low, high = high, low
    return {"what": what, "mean": sub(iv.get("mean")), "low": low, "high": high,
            "method": iv.get("method", "")}  # fmt: skip


def _stat_margin(stats, finding, statistic, value, by, what):
    """The margin of one statistic from 60's bootstrap intervals, or its point without them."""
    for row in stats:
        if row.get("finding") == finding and row.get("statistic") == statistic:
            return _shifted(row, by, what)
    return {**_point(float(value) - by), "what": what}


def _online(results, paper):
    res = results.get(ONLINE_EXPERIMENT, {})
    scores = _frame(res.get("scores"))
    stats = list(res.get("intervals") or [])
    p = paper.get("online", {})
    m1 = p.get("modality1", {})
    out = []
    for id_, claim, model, sensors, metric, ref in (
        ("online_f1", "online, on single and multiple cracks (modality 1), RF on D1,2+P "
         "reaches F1 ~93.5", "RF", "D1,2+P", "f1", m1.get("best_f1", {}).get("f1", 93.5)),
        ("online_recall", "online (modality 1), the M-CNN on D1,2,3+P reaches recall ~99.3",
         "M-CNN", "D1,2,3+P", "recall", m1.get("best_recall", {}).get("recall", 99.3)),
    ):  # fmt: skip
        r = _online_row(scores, "1", model, sensors)
        name = "F1" if metric == "f1" else metric
        measured = comps = None
        limit = float(ref) - SCORE_TOLERANCE
        if r is not None:
            measured = (f"F1 {r['f1']:.1f}, recall {r['recall']:.1f}, precision "
                        f"{r['precision']:.1f} on {int(r['n'])} nodes")  # fmt: skip
            m = _stat_margin(stats, id_, f"{model} {sensors} {name}", r[metric], limit,
                             f"{model} {sensors} {name} - {limit:g}")  # fmt: skip
            comps = [_component(m["what"], m)]
        out.append(
            _finding(
                id_,
                claim,
                ONLINE_EXPERIMENT,
                f"{name} {float(ref):.1f}",
                f"{name} >= {limit:.1f} (paper - {SCORE_TOLERANCE:g}; the interval: bootstrap "
                f"over explorations)",
                measured,
                components=comps,
            )  # fmt: skip
        )
    r = _online_row(scores, "2", "RF", "D1,2,3+P")
    comps = None
    if r is not None:
        m = _stat_margin(stats, "occluded_found", "RF D1,2,3+P recall", r["recall"], 90.0,
                         "RF D1,2,3+P recall - 90")  # fmt: skip
        comps = [_component(m["what"], m)]
    out.append(
        _finding(
            "occluded_found",
            "occluded cracks (screws, textile over the crack) are still found (modality 2)",
            ONLINE_EXPERIMENT,
            "RF D1,2,3+P: accuracy 100, F1 100 on 54 nodes",
            "RF D1,2,3+P recall >= 90 on the occluded tiles' nodes (bootstrap over explorations)",
            None
            if r is None
            else (
                f"RF D1,2,3+P recall {r['recall']:.1f}, F1 {r['f1']:.1f} on {int(r['n'])} nodes"
                + _by_cover(_frame(res.get("occluded_by_cover")))
            ),
            components=comps,
        )  # fmt: skip
    )
    m3 = scores[scores["modality"].str.startswith("3")] if "modality" in scores else scores
    crit = ("D1,2,3 models' mean accuracy >= 90 and at least 10 points above the models with P "
            "(bootstrap over explorations)")  # fmt: skip
    claim = "painted cracks (no groove) fool the models with P but not the deformation-only models"
    paper_text = "D-only models 100 % accuracy; models with P give false positives"
    if m3.empty:
        out.append(_finding("painted_fool_p", claim, ONLINE_EXPERIMENT, paper_text, crit))
    else:
        n_nodes = int(m3["n"].iloc[0])
        d_only, with_p = (float(a) for a in _painted_accuracy(m3))
        a = _stat_margin(stats, "painted_fool_p", "accuracy of the D1,2,3 models", d_only, 90.0,
                         "D1,2,3 models' accuracy - 90")  # fmt: skip
        b = _stat_margin(stats, "painted_fool_p", "accuracy: D1,2,3 models - models with P",
                         d_only - with_p, 10.0, "accuracy: D1,2,3 - with P - 10")  # fmt: skip
        out.append(
            _finding(
                "painted_fool_p",
                claim,
                ONLINE_EXPERIMENT,
                paper_text,
                crit,
                f"accuracy: D-only {d_only:.1f}, with P {with_p:.1f} ({n_nodes} nodes)",
                components=[_component(a["what"], a), _component(b["what"], b)],
            )  # fmt: skip
        )
    return out


_SUBSETS = ("P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P")
#: The classifiers whose node decisions the online findings' intervals resample.
ONLINE_CLASSIFIERS = tuple((m, s) for m in _MODELS for s in _SUBSETS)


def _counts(frame, column):
    """(tp, fp, fn, tn) of one classifier's decisions per exploration: an (E, 4) array."""
    pred = frame[column].to_numpy(bool)
    truth = frame["crack"].to_numpy(bool)
    cells = np.stack([pred & truth, pred & ~truth, ~pred & truth, ~pred & ~truth], axis=1)
    groups = frame["exploration"].to_numpy()
    keys, inverse = np.unique(groups, return_inverse=True)
    out = np.zeros((len(keys), 4))
    np.add.at(out, inverse, cells.astype(float))
    return out


def _rate(c, what):
    tp, fp, fn, tn = c
    if what == "f1":
        return 100 * 2 * tp / (2 * tp + fp + fn) if 2 * tp + fp + fn > 0 else np.nan
    if what == "recall":
        return 100 * tp / (tp + fn) if tp + fn > 0 else np.nan
    return 100 * (tp + tn) / (tp + fp + fn + tn) if tp + fp + fn + tn > 0 else np.nan


def online_intervals(decisions, *, n_boot: int = 1000, seed: int = 0) -> list[dict]:
    """The online findings' figures with bootstrap intervals over explorations.

    The nodes of one exploration share its scene, its detection and its
    mounting, so they are not independent: the bootstrap resamples whole
    explorations and pools their nodes.

    Parameters
    ----------
    decisions : pandas.DataFrame
        :func:`cracklib.pipeline.experiments.node_decisions` with the columns of
        :data:`ONLINE_CLASSIFIERS` (``exploration``, ``modality`` starting ``1``,
        ``2``, ``3``, ``crack``).
    n_boot, seed : int
        Resamples and their seed.

    Returns
    -------
    list of dict
        ``finding``, ``statistic`` (``'RF D1,2+P F1'``...), ``mean``, ``low``,
        ``high``, ``method``, ``n_units``: modality 1's RF D1,2+P F1 and
        M-CNN D1,2,3+P recall, modality 2's RF D1,2,3+P recall, modality 3's
        mean accuracy of the D1,2,3 models and its difference to the models
        with P (percent). A modality without nodes gives no rows.

    Examples
    --------
    >>> import pandas as pd
    >>> rows = [{"exploration": f"e{i // 4}", "modality": "2 occluded", "crack": i % 2 == 0,
    ...          "RF D1,2,3+P": i % 2 == 0 or i == 5} for i in range(24)]
    >>> out = online_intervals(pd.DataFrame(rows), n_boot=200)
    >>> [(r["statistic"], r["mean"], r["low"], r["high"]) for r in out]
    [('RF D1,2,3+P recall', 100.0, 100.0, 100.0)]
    """
    from cracklib.pipeline.intervals import bootstrap_interval

    frame = decisions
    out = []

    def add(finding, statistic, rows, stat):
        units = list(range(rows.shape[0]))
        iv = bootstrap_interval(units, lambda idx: stat(rows[idx].sum(axis=0)), n_boot=n_boot,
                                seed=seed, what="explorations")  # fmt: skip
        keep = ("mean", "low", "high", "method", "n_units")
        out.append({"finding": finding, "statistic": statistic, **{k: iv[k] for k in keep}})

    mod = frame["modality"].astype(str)
    m1, m2, m3 = (frame[mod.str.startswith(k)] for k in ("1", "2", "3"))
    if len(m1):
        for finding, column, what in (("online_f1", "RF D1,2+P", "f1"),
                                      ("online_recall", "M-CNN D1,2,3+P", "recall")):  # fmt: skip
            if column in m1:
                add(finding, f"{column} {'F1' if what == 'f1' else what}", _counts(m1, column),
                    lambda c, w=what: _rate(c, w))  # fmt: skip
    if len(m2) and "RF D1,2,3+P" in m2:
        add("occluded_found", "RF D1,2,3+P recall", _counts(m2, "RF D1,2,3+P"),
            lambda c: _rate(c, "recall"))  # fmt: skip
    if len(m3):
        d_only = [f"{m} D1,2,3" for m in _MODELS if f"{m} D1,2,3" in m3]
        with_p = [f"{m} {s}" for m in _MODELS for s in WITH_P if f"{m} {s}" in m3]
        if d_only and with_p:
            stack = np.stack([_counts(m3, c) for c in d_only + with_p])  # (C, E, 4)
            k = len(d_only)

            def painted(c, diff):
                acc = np.array([_rate(ci, "accuracy") for ci in c])
                return acc[:k].mean() - (acc[k:].mean() if diff else 0.0)

            rows = np.transpose(stack, (1, 0, 2))  # (E, C, 4)
            add("painted_fool_p", "accuracy of the D1,2,3 models", rows,
                lambda c: painted(c, False))  # fmt: skip
            add("painted_fool_p", "accuracy: D1,2,3 models - models with P", rows,
                lambda c: painted(c, True))  # fmt: skip
    return out


#: The MRE columns of the four geometry findings, both protocols.
_MRE_COLUMNS = ("length", "width (paper)", "orientation", "branches", "length [paper protocol]",
                "width (paper) [paper protocol]", "orientation [paper protocol]",
                "branches [paper protocol]")  # fmt: skip


#: The width estimators beyond the paper's rule, bootstrapped where the nodes have them.
_WIDTH_COLUMNS = ("width (half level)", "width (calibrated)")


def geometry_intervals(nodes, is_crack, *, true_branches=None, n_boot: int = 500,
                       seed: int = 0) -> list[dict]:  # fmt: skip
    """The four MREs of one classifier, both protocols, with bootstrap intervals over cracks.

    Besides the findings' columns, the half-level and calibrated widths where
    the nodes have them (:data:`_WIDTH_COLUMNS`).

    The nodes of one detection (one crack: its branches, its graph) share
    its errors, so the bootstrap resamples whole detections (a crack drawn
    twice counts twice, its branch count too).

    Parameters
    ----------
    nodes : pandas.DataFrame
        :func:`cracklib.tactile.characterise_nodes` (``detection``, the error columns).
    is_crack : (N,) array_like of bool
        The classifier's decisions.
    true_branches : mapping, optional
        As for :func:`cracklib.metrics.geometry_mre`.
    n_boot, seed : int
        Resamples and their seed.

    Returns
    -------
    list of dict
        ``quantity`` (a :func:`~cracklib.metrics.geometry_mre` column), ``mean``,
        ``low``, ``high`` (percent), ``method``, ``n_units`` (cracks).
    """
    import pandas as pd

    from cracklib.metrics import geometry_mre

    decided = np.asarray(is_crack, bool)
    if decided.shape != (len(nodes),):
        raise ValueError(f"'is_crack' must hold one decision per node ({len(nodes)}), got "
                         f"{decided.shape}.")  # fmt: skip
    frame = nodes.reset_index(drop=True)
    labels = frame["detection"].astype(str).to_numpy()
    names, inverse = np.unique(labels, return_inverse=True)
    members = [np.flatnonzero(inverse == g) for g in range(len(names))]

    def stat_all(picked):
        # a crack drawn twice counts twice: each draw its own detection name
        idx = np.concatenate([members[g] for g in picked])
        tag = np.repeat(np.arange(len(picked)), [len(members[g]) for g in picked])
        sample = frame.iloc[idx].assign(detection=pd.Series(labels[idx]).str.cat(
            tag.astype(str), sep="#").to_numpy())  # fmt: skip
        return geometry_mre(sample, decided[idx], true_branches=true_branches)

    full = stat_all(np.arange(len(names)))
    columns = _MRE_COLUMNS + tuple(q for q in _WIDTH_COLUMNS if q in full)
    rng = np.random.default_rng(seed)
    draws = {q: [] for q in columns}
    if len(names) >= 2:
        for _ in range(n_boot):
            got = stat_all(rng.integers(0, len(names), len(names)))
            for q in columns:
                draws[q].append(got.get(q, np.nan))
    out = []
    for q in columns:
        v = np.asarray(draws[q], float)
        v = v[np.isfinite(v)]
        ok = len(v) >= max(2, n_boot // 2)
        lo, hi = np.quantile(v, [0.025, 0.975]) if ok else (None, None)
        method = (f"bootstrap over {len(names)} cracks ({n_boot} resamples)" if ok
                  else f"{len(names)} cracks: no interval")  # fmt: skip
        out.append({"quantity": q, "mean": float(full.get(q, np.nan)),
                    "low": None if lo is None else float(lo),
                    "high": None if hi is None else float(hi), "method": method,
                    "n_units": len(names)})  # fmt: skip
    return out


def _geometry(results, paper):
    """The four MRE claims, under the paper's protocol and under the physical one.

    The paper's protocol (truth from the same vision on a plain render) is
    the one its figures were measured with; the physical protocol (the
    emulator's true graph, one-to-one matching) says how well the method
    measures the geometry itself. Notebook 70 explains both.
    """
    mre = _frame(results.get(GEOMETRY_MRE, {}).get("mre_percent"))
    stats = {r["quantity"]: r for r in results.get(GEOMETRY_MRE, {}).get("mre_intervals") or []}
    p = paper.get("geometry_mre_percent", {"length": 18, "width": [20, 30], "orientation": 15,
                                            "branches": 9})  # fmt: skip
    row = None
    if not mre.empty:
        sel = mre[(mre["model"] == _ONLINE[0]) & (mre["sensors"] == _ONLINE[1])]
        row = None if sel.empty else sel.iloc[0]
    out = []
    for suffix, column_suffix, protocol in (
        ("", " [paper protocol]", "the paper's protocol: truth from vision on a plain render"),
        ("_physical", "", "physical protocol: the true graph, one-to-one matching"),
    ):
        for key, column, what in (
            ("length", "length", "branch length"),
            ("width", "width (paper)", "crack width (the paper's P-derivative rule)"),
            ("orientation", "orientation", "branch orientation"),
            ("branches", "branches", "number of branches"),
        ):
            ref = p[key]
            top = float(max(ref) if isinstance(ref, list) else ref)
            paper_text = f"{ref[0]}-{ref[1]} %" if isinstance(ref, list) else f"{ref} %"
            value = None if row is None else row.get(column + column_suffix)
            measured = None if value is None or value != value else f"{value:.1f} % (RF D1,2+P)"
            limit = top + ERROR_TOLERANCE
            comps = None
            if measured is not None:
                # the margin limit - MRE: > 0 where the error is within the limit
                iv = stats.get(column + column_suffix)
                name = f"{limit:g} - MRE {column + column_suffix}"
                m = (_shifted(iv, limit, name, below=True) if iv is not None
                     else _point(limit - float(value)))  # fmt: skip
                comps = [_component(name, m)]
            out.append(
                _finding(
                    f"mre_{key}{suffix}",
                    f"the {what} is measured with a mean relative error of ~{paper_text} "
                    f"({protocol})",
                    GEOMETRY_MRE,
                    paper_text,
                    f"MRE of RF D1,2+P <= {limit:g} % (paper + {ERROR_TOLERANCE:g}; the interval: "
                    f"bootstrap over cracks)",
                    measured,
                    components=comps,
                )  # fmt: skip
            )
    return out


def findings(results: Mapping, paper: Mapping | None = None, *, sweep=None) -> list[dict]:
    """Every finding of the paper, measured from a run's results.

    Parameters
    ----------
    results : mapping of str to dict
        Notebook name -> its results (:func:`cracklib.pipeline.io.read_run`'s
        ``results``). Missing notebooks give findings with ``measured`` and
        ``reproduced`` set to None.
    paper : mapping, optional
        The paper's figures; default :func:`cracklib.pipeline.io.paper_results`.
    sweep : pandas.DataFrame, optional
        The sensitivity sweep's summary (:func:`cracklib.pipeline.sensitivity.summarise_sweep`
        or :func:`~cracklib.pipeline.sensitivity.load_sweep`): columns ``finding`` and
        ``over_range``. None: no sweep ran.

    Returns
    -------
    list of dict
        In :data:`FINDING_IDS` order, each with ``id``, ``claim``, ``source``
        (the notebook that measured it), ``paper``, ``measured``,
        ``criterion``, ``reproduced`` (True, False or None) and
        ``over_range``: whether the verdict holds over the emulator's
        plausible physics (the sweep's words), None without a sweep or for a
        finding the sweep does not judge.

    Examples
    --------
    >>> res = {"20_path_planning": {"summary": {"planned_s_per_branch_mean": 30.2,
    ...        "planned_s_mean": 70.6, "raster_s": 290.5, "speedup_mean": 5.4}}}
    >>> f = findings(res)[0]
    >>> f["measured"], f["reproduced"], f["over_range"]
    ('raster 290 s; planned 30.2 s per branch, 71 s per tile (x5.4 faster)', True, None)
    >>> import pandas as pd
    >>> sweep = pd.DataFrame([{"finding": "p_fixes_d_only", "over_range": "depends on x"}])
    >>> {f["id"]: f["over_range"] for f in findings(res, sweep=sweep)}["p_fixes_d_only"]
    'depends on x'
    """
    if not isinstance(results, Mapping):
        raise TypeError(f"'results' must be a mapping of notebook -> results, got "
                        f"{type(results).__name__}.")  # fmt: skip
    if paper is None:
        from cracklib.pipeline.io import paper_results

        paper = paper_results()
    cross = results.get(MODEL_TRAINING, {}).get("cross_setup")
    real = results.get(MODEL_TRAINING, {}).get("sim_to_real")
    runs = results.get(MODEL_TRAINING, {}).get("cross_runs")
    out = [_planning(results, paper), *offline_findings(cross, runs=runs),
           sim_to_real_finding(real), *_online(results, paper)]  # fmt: skip
    out += _geometry(results, paper)
    assert tuple(f["id"] for f in out) == FINDING_IDS
    ranges = _over_range(sweep)
    for f in out:
        f["over_range"] = ranges.get(f["id"])
    return out


def _over_range(sweep) -> dict:
    """Finding id -> the sweep's ``over_range`` words ({} without a sweep)."""
    if sweep is None:
        return {}
    frame = _frame(sweep)
    if frame.empty:
        return {}
    missing = {"finding", "over_range"} - set(frame.columns)
    if missing:
        raise ValueError(f"'sweep' needs the columns finding and over_range; missing "
                         f"{', '.join(sorted(missing))}.")  # fmt: skip
    return {
        str(k): v for k, v in frame.groupby("finding", sort=False)["over_range"].first().items()
    }


def interval_text(interval) -> str:
    """A finding's deciding comparison in words: ``'what: mean [low, high]'``, or a dash.

    Examples
    --------
    >>> interval_text({"what": "RF - CNN", "mean": 4.0, "low": -1.0, "high": 9.04,
    ...                "method": "paired t over 5 data seeds"})
    'RF - CNN: 4.0 [-1.0, 9.0]; paired t over 5 data seeds'
    >>> interval_text(None)
    '-'
    """
    if not interval or interval.get("mean") is None or not np.isfinite(interval["mean"]):
        return "-"
    lo, hi = interval.get("low"), interval.get("high")
    what = f"{interval['what']}: " if interval.get("what") else ""
    if lo is None or hi is None or not (np.isfinite(lo) and np.isfinite(hi)):
        why = interval.get("method") or "no interval"
        why = "a point: no runs behind it" if why == "point" else why
        return f"{what}{interval['mean']:.1f}; {why}"
    return f"{what}{interval['mean']:.1f} [{lo:.1f}, {hi:.1f}]; {interval.get('method', '')}"


def findings_frame(rows):
    """Findings as a table for display: the verdict in words, the deciding interval as text.

    Examples
    --------
    >>> findings_frame(findings({}))["verdict"].unique().tolist()
    ['not run']
    """
    import pandas as pd

    frame = pd.DataFrame(rows)
    words = {True: "reproduced", False: "not reproduced", None: "not run"}
    if "verdict" in frame:
        frame["verdict"] = [v if isinstance(v, str) else "not run" for v in frame["verdict"]]
    else:  # an older summary: booleans only
        frame["verdict"] = [words[v] for v in frame["reproduced"]]
    frame["interval"] = [interval_text(v) for v in frame.get("interval", [None] * len(frame))]
    frame["measured"] = frame["measured"].where(frame["measured"].notna(), "not run")
    columns = ["id", "claim", "paper", "measured", "interval", "verdict", "criterion", "source"]
    if "over_range" in frame:  # the sensitivity sweep's words, beside the verdict
        frame["over_range"] = frame["over_range"].where(frame["over_range"].notna(), "-")
        columns.insert(6, "over_range")
    return frame[columns]


def verdict_flips(runs) -> list[str]:
    """The findings one run says ``reproduced`` and another ``not reproduced``.

    A verdict decided on an interval moves between runs (other seeds) only
    through ``undecided``; a direct flip means an interval too narrow for
    the draws behind it.

    Parameters
    ----------
    runs : mapping of str to list of dict
        Run label -> its ``summary.json`` ``findings``.

    Returns
    -------
    list of str
        Finding ids, in the first run's order.

    Examples
    --------
    >>> a = [{"id": "x", "verdict": "reproduced"}, {"id": "y", "verdict": "undecided"}]
    >>> b = [{"id": "x", "verdict": "not reproduced"}, {"id": "y", "verdict": "reproduced"}]
    >>> verdict_flips({"seed 0": a, "seed 1": b})
    ['x']
    """
    seen: dict[str, set] = {}
    for rows in dict(runs).values():
        for f in rows:
            seen.setdefault(f["id"], set()).add(f.get("verdict"))
    return [i for i, v in seen.items() if {"reproduced", "not reproduced"} <= v]


def compare_runs(runs, *, measured: bool = True) -> str:
    """Several runs' findings side by side, as Markdown: each run's measured value and verdict.

    Parameters
    ----------
    runs : mapping of str to list of dict
        Run label (a base seed, a version) -> its ``summary.json`` ``findings``;
        the paper's column and the claims come from the first.
    measured : bool
        Each run's measured value beside its verdict (False: the verdicts alone).

    Returns
    -------
    str
        One row per finding, then a line naming the direct flips
        (:func:`verdict_flips`), or saying there are none.

    Examples
    --------
    >>> rows = [{"id": "x", "claim": "a claim", "paper": "1", "measured": "2",
    ...          "verdict": "undecided"}]
    >>> print(compare_runs({"seed 0": rows, "seed 1": rows}).splitlines()[-1])
    No finding is reproduced in one run and not reproduced in another.
    """
    runs = dict(runs)
    if not runs:
        raise ValueError("'runs' is empty: nothing to compare.")

    def cell(v):
        return str(v).replace("|", "\\|").replace("\n", " ")

    labels = list(runs)
    by_id = {label: {f["id"]: f for f in rows} for label, rows in runs.items()}
    what = ": measured, verdict" if measured else ""
    head = ["finding", "paper", *[f"{label}{what}" for label in labels]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for f in runs[labels[0]]:
        vals = [f["claim"], f["paper"]]
        for label in labels:
            g = by_id[label].get(f["id"]) or {}
            value, verdict = g.get("measured") or "not run", g.get("verdict") or "not run"
            vals.append(f"{value}: **{verdict}**" if measured else verdict)
        lines.append("| " + " | ".join(cell(v) for v in vals) + " |")
    flips = verdict_flips(runs)
    lines.append("")
    lines.append(
        f"Reproduced in one run and not reproduced in another: {', '.join(flips)}."
        if flips else "No finding is reproduced in one run and not reproduced in another."
    )  # fmt: skip
    return "\n".join(lines)


def findings_markdown(rows, *, other=None, other_label: str = "other run") -> str:
    """The findings as a Markdown table (for a README or a paper's supplement), from a summary.

    Parameters
    ----------
    rows : list of dict
        ``summary.json``'s ``findings`` (:func:`findings`).
    other : list of dict, optional
        Another run's findings (another base seed): its verdict in a last column.
    other_label : str
        That column's heading.

    Returns
    -------
    str
        One row per finding: claim, paper, measured, the deciding comparison's margin and
        95 % interval, the verdict (and ``other``'s verdict).

    Examples
    --------
    >>> print(findings_markdown(findings({}))[:46])
    | finding | paper | measured | deciding compar
    """

    def cell(v):
        return str(v).replace("|", "\\|").replace("\n", " ")

    head = ["finding", "paper", "measured", "deciding comparison: margin [95 % interval]",
            "verdict"]  # fmt: skip
    others = {}
    if other is not None:
        head.append(other_label)
        others = {f["id"]: f.get("verdict") for f in other}
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for f in rows:
        vals = [f["claim"], f["paper"], f["measured"] or "not run",
                interval_text(f.get("interval")), f.get("verdict") or "not run"]  # fmt: skip
        if other is not None:
            vals.append(others.get(f["id"]) or "not run")
        lines.append("| " + " | ".join(cell(v) for v in vals) + " |")
    return "\n".join(lines)


def table_style(frame, *, precision: int = 1, na: str = "-"):
    """A table as a paper prints it: no bare 0..N row index, a dash where there is no number.

    Parameters
    ----------
    frame : pandas.DataFrame
    precision : int
        Decimals of the floats.
    na : str
        What a missing value shows (say once, beside the table, why it is missing).

    Returns
    -------
    pandas.io.formats.style.Styler

    Examples
    --------
    >>> import pandas as pd
    >>> html = table_style(pd.DataFrame({"a": [1.234, float("nan")]})).to_html()
    >>> "1.2" in html and ">-<" in html and ">0<" not in html
    True
    """
    import pandas as pd

    styler = frame.style.format(precision=precision, na_rep=na)
    if isinstance(frame.index, pd.RangeIndex):
        styler = styler.hide(axis="index")
    return styler


def parameters_table(parameters: Mapping):
    """The run's parameters as a long table: one row per notebook and parameter.

    Values are shown as typed (``0``, not ``0.0``); paths inside the project
    are shown relative to it and other absolute paths by their last two
    parts, so the table carries no machine's folder layout.

    Parameters
    ----------
    parameters : mapping
        Notebook name -> {parameter: value} (``summary(...)["parameters"]``).

    Returns
    -------
    pandas.DataFrame
        Columns ``notebook``, ``parameter``, ``value`` (text).

    Examples
    --------
    >>> parameters_table({"10_a": {"seed": 0, "scale": 1.5, "run_dir": "/x/y"},
    ...                   "40_b": {"data_source": "/home/me/scans/lab"}}).values.tolist()
    [['10_a', 'scale', '1.5'], ['10_a', 'seed', '0'], ['40_b', 'data_source', '.../scans/lab']]
    """
    import pandas as pd

    from cracklib.pipeline import paths

    def show(v):
        if isinstance(v, str) and v.startswith("/"):
            path = Path(v)
            if path.is_relative_to(paths.ROOT):
                return str(path.relative_to(paths.ROOT)) or "."
            return ".../" + "/".join(path.parts[-2:])
        return json.dumps(v) if not isinstance(v, str) else v

    rows = [{"notebook": nb, "parameter": k, "value": show(v)}
            for nb, params in parameters.items() for k, v in sorted(params.items())
            if k != "run_dir"]  # fmt: skip
    return pd.DataFrame(rows, columns=["notebook", "parameter", "value"])


def timings(suite_record: Mapping | None) -> dict:
    """Seconds per notebook (those that finished), their sum and the wall-clock (``suite.json``).

    ``started`` holds when each finished notebook started (seconds after the
    run's start, where the runner recorded it) and ``wall`` the wall-clock
    seconds from the run's start to the last finished notebook's end: less than
    ``total`` when notebooks ran side by side (``run_suite(jobs=...)``); None
    without start times.

    Examples
    --------
    >>> timings({"notebooks": [{"name": "10_a", "status": "ok", "seconds": 2.0},
    ...                        {"name": "20_b", "status": "running", "seconds": None}]})
    {'notebooks': {'10_a': 2.0}, 'total': 2.0, 'started': {}, 'wall': None}
    >>> timings({"notebooks": [
    ...     {"name": "10_a", "status": "ok", "seconds": 2.0, "started_s": 0.0},
    ...     {"name": "20_b", "status": "ok", "seconds": 3.0, "started_s": 0.5}]})["wall"]
    3.5
    """
    finished = [
        n for n in (suite_record or {}).get("notebooks", [])
        if n.get("status") == "ok" and n.get("seconds") is not None
    ]  # fmt: skip
    per = {n["name"]: float(n["seconds"]) for n in finished}
    started = {
        n["name"]: float(n["started_s"]) for n in finished if n.get("started_s") is not None
    }
    wall = (
        round(max(started[k] + per[k] for k in started), 2)
        if started and len(started) == len(per)
        else None
    )
    return {"notebooks": per, "total": round(sum(per.values()), 2), "started": started,
            "wall": wall}  # fmt: skip


def summary(run: Mapping, *, profile: str, seed: int, sweep=None) -> dict:
    """The contents of ``results/summary.json`` for a run.

    Parameters
    ----------
    run : mapping
        :func:`cracklib.pipeline.io.read_run`'s output: ``results`` and ``suite``.
    profile : str
        The suite profile the report was made for.
    seed : int
        The run's seed.
    sweep : pandas.DataFrame, optional
        The sensitivity sweep's summary (:func:`cracklib.pipeline.sensitivity.load_sweep`),
        which fills the findings' ``over_range``; None: no sweep.

    Returns
    -------
    dict
        ``findings`` (each with its ``verdict``: reproduced, not reproduced,
        undecided or None, and the ``interval`` that decides it),
        ``n_reproduced``, ``n_not_reproduced``, ``n_undecided``, ``n_not_run``,
        ``n_findings``, ``profile``,
        ``seed``, ``versions``, ``parameters`` (per notebook, without the
        run folder), ``notebooks`` (those with results) and ``sensitivity``
        (the sweep's rows, or None). Results only, so the same run twice
        gives the same summary: the timings are :func:`timings` of the
        runner's record.
    """
    from cracklib.pipeline.suite import package_versions

    record = run.get("suite") or {}
    rows = findings(run["results"], sweep=sweep)
    return {
        "findings": rows,
        "n_findings": len(rows),
        "n_reproduced": sum(f["verdict"] == "reproduced" for f in rows),
        "n_not_reproduced": sum(f["verdict"] == "not reproduced" for f in rows),
        "n_undecided": sum(f["verdict"] == "undecided" for f in rows),
        "n_not_run": sum(f["verdict"] is None for f in rows),
        "profile": profile,
        "seed": seed,
        "versions": record.get("versions") or package_versions(),
        "parameters": {
            n["name"]: {k: v for k, v in n.get("parameters", {}).items() if k != "run_dir"}
            for n in record.get("notebooks", [])
        },
        "notebooks": sorted(run["results"]),
        "sensitivity": None if sweep is None else _frame(sweep).to_dict("records"),
    }


# ---------------------------------------------------------------------------
# Tables beside the paper's
# ---------------------------------------------------------------------------
def comparison_tables(results: Mapping, paper: Mapping | None = None) -> dict:
    """Each notebook's reproduced tables, with the paper's figures beside them.

    Returns
    -------
    dict of str to pandas.DataFrame
        Keys present only for the notebooks that ran: ``vision``,
        ``planning``, ``wavelets``, ``features_cross_setup``,
        ``cross_setup``, ``online``, ``online_scores``, ``detector``,
        ``geometry``, ``geometry_goals``.

    Examples
    --------
    >>> comparison_tables({})
    {}
    """
    import pandas as pd

    if paper is None:
        from cracklib.pipeline.io import paper_results

        paper = paper_results()
    out = {}
    r10 = results.get(IMAGE_PROCESSING)
    if r10:
        out["vision"] = _frame(r10["real_images"]["mean"]).rename(columns={"ms": "ms per image"})
        if r10.get("held_out"):
            import pandas as pd

            held = pd.DataFrame(r10["held_out"]["f1"]).T
            if r10["held_out"].get("crops_pooled_f1"):  # the crop sets' goal is on the pooled mean
                held.loc["crops pooled"] = pd.Series(r10["held_out"]["crops_pooled_f1"])
            held.index.name = "held-out source"
            out["vision_held_out"] = held
    r20 = results.get(PATH_PLANNING)
    if r20:
        t = _frame(r20["tiles"])
        t["paper raster s"] = paper["timing"]["raster_scan_s"]
        t["paper planned s"] = t["branches"] * paper["timing"]["planned_per_branch_s"]
        out["planning"] = t
    r40 = results.get(FEATURE_EXTRACTION)
    if r40:
        out["wavelets"] = pd.DataFrame([
            {"kind": "discrete", "paper's choice": "db11", "its rank": r40["db11_rank"],
             "of": r40["n_discrete"], "best here": r40["best_discrete"]},
            {"kind": "continuous", "paper's choice": "cgau1", "its rank": r40["cgau1_rank"],
             "of": r40["n_continuous"], "best here": r40["best_continuous"]},
        ])  # fmt: skip
        out["features_cross_setup"] = _frame(r40["cross_setup_f1"])
    r50 = results.get(MODEL_TRAINING)
    if r50:
        t = _frame(r50["table"])
        out["cross_setup"] = t[t["model"] != "RF-time"].reset_index(drop=True)
        if r50.get("sim_to_real_table") is not None:
            out["sim_to_real"] = _frame(r50["sim_to_real_table"])
    r60 = results.get(ONLINE_EXPERIMENT)
    if r60:
        out["online"] = _frame(r60["comparison"]).astype({"paper": str, "here": str})
        s = _frame(r60["scores"])
        scores = (s.groupby(["model", "sensors", "modality"], sort=False)[
            ["accuracy", "f1", "recall"]].mean().unstack("modality").round(1))  # fmt: skip
        # Recall (and F1 without a false alarm) is undefined on a modality with no crack.
        out["online_scores"] = scores.astype(object).where(scores.notna(), UNDEFINED)
        out["detector"] = pd.DataFrame([r60["detector_ap50"]])
    r70 = results.get(GEOMETRY_MRE)
    if r70:
        out["geometry"] = _frame(r70["mre_percent"])
        out["geometry_goals"] = _frame(r70["goals"])
    # A results file keeps a table's rows but not its columns' order (the JSON's keys are
    # sorted): the keys first, then the columns in the order the notebook showed them.
    for name, frame in out.items():
        first = [c for c in _COLUMN_ORDER.get(name, ()) if c in frame.columns]
        out[name] = frame[first + [c for c in frame.columns if c not in first]]
    return out


_COLUMN_ORDER = {
    "cross_setup": ("model", "sensors", "data seeds", "seeds", "accuracy", "paper accuracy",
                    "precision", "paper precision", "recall", "paper recall", "f1", "paper f1",
                    "F1 95 % interval", "F1 std: data / model"),
    "sim_to_real": ("train", "model", "sensors", "n_data_seeds", "n_seeds", "balanced_accuracy",
                    "balanced accuracy 95 % interval", "f1", "f1_paper_balance", "F1 paper",
                    "recall", "specificity"),
    "online": ("quantity", "paper", "here"),
    "geometry": ("model", "sensors", "confirmed"),
    "geometry_goals": ("quantity", "paper MRE %", "goal % (physical)", "best here % (physical)",
                       "best model", "RF D1,2+P % (physical)", "RF-level D1,2+P % (physical)",
                       "goal met (best)",
                       "best here % (paper protocol)"),
    "planning": ("tile", "kind", "branches"),
    "features_cross_setup": ("sensors",),
}  # fmt: skip
