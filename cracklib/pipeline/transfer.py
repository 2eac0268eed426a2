"""The cross-setup test on real recordings as a transfer matrix.

Which training data make a model that classifies the authors' real 2020
recordings? :func:`transfer_matrix` scores, on one real test set, models
trained on

- ``panda``: the emulated Panda (the paper's protocol: the models of notebook
  50's offline experiment, from the cache);
- ``rig2020``: the emulated 2020 rig itself (the emulator's own version of the
  test setup: what is left of the gap once the setups' geometry is the same);
- ``real``: the other real repetitions (leave one repetition out: the ceiling
  the paper's features reach on real data).

Each row reports the metrics over the real slides (means over seeds), the
balanced accuracy (which carries over between class balances, unlike F1), the
F1 the same recall and specificity would give at the paper's class balance,
and the share of slides called a crack per surface kind (flat, crack, bump,
wavy): what the model mistakes for a crack.

Examples
--------
>>> round(f1_at_balance(recall=99.2, specificity=75.2, prevalence=0.5564), 1)  # the paper's row
90.6
>>> balance = paper_balance(accuracy=88.56, precision=83.39, recall=99.2)
>>> round(balance["prevalence"], 2), round(balance["balanced_accuracy"], 1)
(0.56, 87.2)
"""

from __future__ import annotations

import numpy as np

__all__ = ["PAPER_REAL_ROW", "TRAINS", "f1_at_balance", "paper_balance", "transfer_matrix"]

#: Where the models of a transfer-matrix row learned.
TRAINS = ("panda", "rig2020", "real")
#: The paper's row on its real 2020 test set (RF, DB-11 + FFT, D2,3+P, trained on the real
#: Panda data): accuracy, precision, recall, percent (PAPER.md, table "tb:offline_true").
PAPER_REAL_ROW = {"accuracy": 88.56, "precision": 83.39, "recall": 99.2}


def paper_balance(*, accuracy: float, precision: float, recall: float) -> dict:
    """Class balance and specificity implied by an accuracy, precision and recall (percent).

    From ``acc = pi R + (1 - pi) S`` and ``P = pi R / (pi R + (1 - pi)(1 - S))``:
    the crack share ``pi`` of the test set and the specificity ``S``.

    Returns
    -------
    dict
        ``prevalence`` (0-1), ``specificity`` and ``balanced_accuracy`` (percent).
    """
    acc, p, r = accuracy / 100.0, precision / 100.0, recall / 100.0
    if not (0 < p <= 1 and 0 < r <= 1 and 0 < acc <= 1):
        raise ValueError("accuracy, precision and recall must lie in (0, 100].")
    fp_per_pi = r * (1 - p) / p  # (1 - pi)(1 - S) / pi
    prevalence = (1 - acc) / (1 - r + fp_per_pi)
    specificity = 1 - prevalence * fp_per_pi / (1 - prevalence)
    return {"prevalence": float(prevalence), "specificity": 100.0 * float(specificity),
            "balanced_accuracy": 50.0 * float(r + specificity)}  # fmt: skip


def f1_at_balance(*, recall: float, specificity: float, prevalence: float) -> float:
    """The F1 (percent) a classifier of this recall and specificity (percent) has at a crack share.

    Precision depends on the class balance; recall and specificity do not:
    ``P = pi R / (pi R + (1 - pi)(1 - S))``. NaN when nothing would be called a crack.
    """
    r, s = recall / 100.0, specificity / 100.0
    called = prevalence * r + (1 - prevalence) * (1 - s)
    if called <= 0 or r <= 0:
        return float("nan") if called <= 0 else 0.0
    p = prevalence * r / called
    return 100.0 * 2 * p * r / (p + r)


def _row(train, model, sensors, preds, y, kinds, keys=None) -> dict:
    """Metrics of one (train, model, sensors) over its runs' predictions (one array each).

    ``keys``: each run's (data seed, model seed); the balanced accuracy's and
    F1's means and intervals are over data seeds
    (:func:`cracklib.pipeline.intervals.nested_interval`).
    """
    import pandas as pd

    from cracklib.metrics import classification_metrics
    from cracklib.pipeline.intervals import nested_interval

    keys = [(0, k) for k in range(len(preds))] if keys is None else list(keys)
    balance = paper_balance(**PAPER_REAL_ROW)
    per_seed = []
    for pred in preds:
        m = classification_metrics(y, pred.astype(float))
        spec = 100.0 * float(np.mean(pred[y == 0] == 0)) if np.any(y == 0) else np.nan
        m["specificity"] = spec
        m["balanced_accuracy"] = 0.5 * (m["recall"] + spec)
        m["f1_paper_balance"] = f1_at_balance(recall=m["recall"], specificity=spec,
                                              prevalence=balance["prevalence"])  # fmt: skip
        m["called"] = {str(k): 100.0 * float(np.mean(pred[kinds == k]))
                       for k in sorted(set(kinds))}  # fmt: skip
        per_seed.append(m)
    metrics = ("accuracy", "balanced_accuracy", "precision", "recall", "specificity", "f1",
               "f1_paper_balance")  # fmt: skip
    out = {"train": train, "model": model, "sensors": sensors,
           "n_seeds": len({k[1] for k in keys}), "n_data_seeds": len({k[0] for k in keys}),
           "n_runs": len(preds)}  # fmt: skip
    for k in metrics:
        vals = np.array([m[k] for m in per_seed], float)
        out[k] = float(np.nanmean(vals)) if np.isfinite(vals).any() else float("nan")
    runs = pd.DataFrame([{"data_seed": d, "seed": s, "f1": m["f1"],
                          "balanced_accuracy": m["balanced_accuracy"]}
                         for (d, s), m in zip(keys, per_seed, strict=True)])  # fmt: skip
    for k in ("f1", "balanced_accuracy"):
        iv = nested_interval(runs, k)
        out[k] = iv["mean"]
        out[f"{k}_std"] = iv["std"] if iv["std"] is not None else 0.0
        out[f"{k}_low"] = None if iv["low"] is None else max(0.0, iv["low"])  # within 0-100
        out[f"{k}_high"] = None if iv["high"] is None else min(100.0, iv["high"])
        if k == "balanced_accuracy":
            out["interval"] = iv["method"]
    out["called_crack"] = {k: float(np.mean([m["called"][k] for m in per_seed]))
                           for k in per_seed[0]["called"]}  # fmt: skip
    return out


def _realisations(name, value):
    """A ``trains`` value -> [(data_seed, SetupData)]."""
    from cracklib.pipeline.experiments import SetupData

    if isinstance(value, SetupData):
        return [(0, value)]
    out = [(int(d), v) for d, v in value]
    if not out or not all(isinstance(v, SetupData) for _, v in out):
        raise TypeError(f"'trains[{name!r}]' must be a SetupData or a sequence of "
                        f"(data_seed, SetupData).")  # fmt: skip
    return out


def _real_forest(test, X, y, out, sensors, seed):
    """The ``real`` row's forest trained on the recordings outside ``out``, from the cache."""
    from cracklib import tactile
    from cracklib.pipeline import experiments
    from cracklib.pipeline.cache import cached_fit, model_params

    keep = np.flatnonzero(~out)
    name = "rf_real_" + experiments._sensor_stem(sensors)
    ids = [test.ids[i] for i in keep]
    params = model_params(name, train_ids=ids, train_labels=y[keep], model="RF", sensors=sensors,
                          seed=seed, data=test.fingerprint)  # fmt: skip
    fit = lambda: tactile.fit_rf(X[keep], y[keep], seed=seed)  # noqa: E731
    return experiments._remember(cached_fit(params, fit), params)


def transfer_matrix(test, kinds, *, trains=None, groups=None, models=("RF",), subsets=None,
                    seeds=(0,), real_seeds=None, epochs: int = 50, batch_size: int = 16,
                    threshold: float = 0.5, paired: bool = False,
                    progress: bool = False):  # fmt: skip
    """Score models trained on each of several sources on one real test set.

    Parameters
    ----------
    test : cracklib.pipeline.experiments.SetupData
        The real recordings (labelled; :func:`~cracklib.pipeline.experiments.prepare_setup`).
    kinds : (N,) array_like of str
        Each test recording's surface kind (``flat``, ``crack``, ``bump``, ``wavy``).
    trains : mapping of str to SetupData or to a sequence of (int, SetupData), optional
        Emulated training setups by row name (``{'panda': ..., 'rig2020': ...}``): each
        model is the one :func:`~cracklib.pipeline.experiments.offline_experiment`
        trains on that setup for (model, sensors, seed), from the cache (trained
        and stored when missing). A sequence of ``(data_seed, setup)``: one data
        realisation each, the row's mean and interval over them.
    groups : (N,) array_like, optional
        The real recordings' repetition: adds the ``real`` rows, Random Forests
        trained on the other groups' recordings and scored on each group in turn
        (leave one group out; the predictions of all groups pooled). None: no
        ``real`` rows.
    models : sequence of str
        Models of the emulated rows (RF, CNN, M-CNN, RF-time); the ``real`` rows
        train RF only.
    subsets : sequence of str, optional
        Sensor subsets (default: the paper's six).
    seeds : sequence of int
        Model seeds of the emulated rows (each on every realisation).
    paired : bool
        Model seed k on realisation k only (the networks of
        :func:`~cracklib.pipeline.experiments.offline_experiments`).
    real_seeds : sequence of int, optional
        Forest seeds of the ``real`` rows (default: ``seeds``).
    epochs, batch_size : int
        The CNNs' training settings (part of their cache keys).
    threshold : float
        Decision threshold on P(crack).
    progress : bool
        A progress bar over the rows.

    Returns
    -------
    list of dict
        One per (train, model, sensors): ``train``, ``model``, ``sensors``,
        ``n_seeds``, ``n_data_seeds``, ``n_runs``, ``accuracy``, ``balanced_accuracy``
        (+ ``_std`` over runs, ``_low`` / ``_high``: its 95 % interval, t over data
        seeds, or over model seeds for one realisation; ``interval`` says which),
        ``precision``, ``recall``, ``specificity``, ``f1`` (+ ``f1_std``),
        ``f1_paper_balance`` (at the paper's crack share,
        :func:`paper_balance`), ``called_crack`` ``{kind: percent of its slides
        called crack}``; percent, means over seeds.

    Raises
    ------
    ValueError
        ``kinds`` or ``groups`` not one per test recording, an unlabelled test
        set, fewer than two groups, or an unknown model (named).
    """
    from cracklib.check import check_option
    from cracklib.pipeline import experiments
    from cracklib.progress import progress_bar
    from cracklib.tactile.features import SENSOR_SUBSETS

    y = np.asarray(test.y)
    if np.any(y < 0):
        raise ValueError("the test set holds unlabelled recordings: nothing to score.")
    kinds = np.asarray(kinds, str)
    if kinds.shape != y.shape:
        raise ValueError(
            f"'kinds' must hold one kind per test recording ({len(y)}), got {kinds.shape}."
        )
    for m in models:
        check_option("models", m, experiments.MODELS)
    subsets = list(SENSOR_SUBSETS) if subsets is None else list(subsets)
    trains = dict(trains or {})
    for name in trains:
        check_option("trains", name, TRAINS)
    trains = {name: _realisations(name, v) for name, v in trains.items()}
    real_seeds = list(seeds if real_seeds is None else real_seeds)
    jobs = [(name, m, s) for name in trains for m in models for s in subsets]
    if groups is not None:
        groups = np.asarray(groups)
        if groups.shape != y.shape:
            raise ValueError(
                f"'groups' must hold one group per test recording ({len(y)}), got {groups.shape}."
            )
        if len(np.unique(groups)) < 2:
            raise ValueError("'groups' must hold at least two groups to leave one out.")
        jobs += [("real", "RF", s) for s in subsets]
    for realisations in trains.values():  # the models missing from the cache, in parallel
        for k, (_, setup) in enumerate(realisations):
            run = list(seeds)[k : k + 1] if paired else list(seeds)
            experiments.pretrain([(m, s, seed) for m in models for s in subsets for seed in run],
                                 setup, epochs=epochs, batch_size=batch_size)  # fmt: skip
    rows = []
    for name, model, sensors in progress_bar(jobs, desc="transfer matrix", disable=not progress):
        preds, keys = [], []
        if name == "real":
            X = experiments._xy(test.table, sensors, slice(None))
            for seed in real_seeds:
                pred = np.zeros(len(y), int)
                for g in np.unique(groups):
                    out = groups == g
                    rf = _real_forest(test, X, y, out, sensors, int(seed))
                    pred[out] = experiments.predict("RF", rf, sensors, test,
                                                    np.flatnonzero(out)) >= threshold  # fmt: skip
                preds.append(pred)
                keys.append((0, int(seed)))
        else:
            for k, (data_seed, setup) in enumerate(trains[name]):
                for seed in list(seeds)[k : k + 1] if paired else seeds:
                    net, _ = experiments.trained_model(
                        model, sensors, seed, setup, epochs=epochs, batch_size=batch_size
                    )
                    proba = experiments.predict(model, net, sensors, test)
                    preds.append((proba >= threshold).astype(int))
                    keys.append((data_seed, int(seed)))
        rows.append(_row(name, model, sensors, preds, y, kinds, keys))
    return rows
