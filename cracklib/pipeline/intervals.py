"""Intervals over data and model seeds, bootstrap intervals, and three-way verdicts.

A finding of the paper is a comparison ("RF's D1,2,3 F1 is at most its lowest
F1 with P"), and the figures it compares move from one draw to the next: a
new data realisation of the same physics (the emulated data sets of notebook
50 and the online scenes of notebook 60), a new model initialisation, a new
sample of explorations or cracks. This module turns the draws into intervals
and the intervals into verdicts:

- :func:`data_seeds`: the data seeds of a run, apart from the model seeds;
- :func:`nested_interval`: a mean over runs indexed by (data seed, model seed),
  its 95 % interval (Student's t over the data seeds, each the mean of its
  model seeds) and its spread split into between-data and between-model parts;
- :func:`difference_interval`: the same for a difference of two such means,
  paired by data seed (common random numbers: both rows saw the same data);
- :func:`ratio_interval`: the interval of a ratio of two spreads (F);
- :func:`bootstrap_interval`: a percentile bootstrap over units (explorations,
  cracks) where the figure is pooled over nodes;
- :func:`compare` and :func:`all_of`: a comparison judged on an interval, and
  several joined, in three words: :data:`REPRODUCED` (the whole interval meets
  the criterion), :data:`NOT_REPRODUCED` (none of it does), :data:`UNDECIDED`
  (it straddles).

Examples
--------
>>> import pandas as pd
>>> runs = pd.DataFrame({"data_seed": [0, 0, 1000, 1000, 2000, 2000],
...                      "seed": [0, 1, 0, 1, 0, 1], "f1": [80., 82., 70., 72., 90., 92.]})
>>> iv = nested_interval(runs, "f1")
>>> iv["mean"], iv["n_data_seeds"], round(iv["low"], 1), round(iv["high"], 1)
(81.0, 3, 56.2, 105.8)
>>> compare(iv, ">=", 50.0), compare(iv, ">=", 80.0), compare(iv, ">=", 110.0)
('reproduced', 'undecided', 'not reproduced')
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

__all__ = [
    "DATA_SEED_STRIDE",
    "LEVEL",
    "NOT_REPRODUCED",
    "REPRODUCED",
    "UNDECIDED",
    "VERDICTS",
    "all_of",
    "as_bool",
    "bootstrap_interval",
    "compare",
    "data_seeds",
    "difference_interval",
    "nested_interval",
    "mean_interval",
    "point_interval",
    "ratio_interval",
]

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
UNDECIDED = "undecided"
#: The three verdicts (a finding whose notebook did not run has the verdict None).
VERDICTS = (REPRODUCED, NOT_REPRODUCED, UNDECIDED)
#: Coverage of every interval.
LEVEL = 0.95
#: Data seed k of base seed s is ``s + DATA_SEED_STRIDE * k``: realisation 0 is the base
#: seed itself (a one-realisation run reads the data sets it always did) and two base
#: seeds below the stride never share a realisation.
DATA_SEED_STRIDE = 1000


def data_seeds(seed: int, n: int) -> list[int]:
    """The data seeds of ``n`` realisations for base seed ``seed``.

    Examples
    --------
    >>> data_seeds(0, 3), data_seeds(1, 3)
    ([0, 1000, 2000], [1, 1001, 2001])
    """
    from cracklib.check import check_int

    seed = check_int("seed", seed, low=0)
    n = check_int("n", n, low=1)
    if seed >= DATA_SEED_STRIDE:
        raise ValueError(f"'seed' must be below {DATA_SEED_STRIDE} (the data seeds of two base "
                         f"seeds would overlap), got {seed}.")  # fmt: skip
    return [seed + DATA_SEED_STRIDE * k for k in range(n)]


def _t(level, df):
    from scipy import stats

    return float(stats.t.ppf(0.5 + level / 2, df))


def point_interval(value, method: str = "one run: no interval") -> dict:
    """An interval of one value without a spread (``low`` and ``high`` None)."""
    v = float(value) if value is not None else float("nan")
    return {"mean": v, "low": None, "high": None, "level": LEVEL, "method": method}


def mean_interval(values, *, unit: str = "units", level: float = LEVEL) -> dict:
    """Mean and t interval of independent values (tiles, cracks, explorations).

    Parameters
    ----------
    values : sequence of float
        One value per unit (NaN ones are left out).
    unit : str
        What a value is of, for the ``method`` text (``'t over 9 tiles'``).
    level : float
        Coverage.

    Returns
    -------
    dict
        ``mean``, ``low``, ``high``, ``level``, ``method``, ``n_units``; ``low`` and
        ``high`` None with fewer than two values.

    Examples
    --------
    >>> iv = mean_interval([30.0, 30.0, 33.0, 27.0], unit="tiles")
    >>> iv["mean"], round(iv["low"], 1), round(iv["high"], 1), iv["method"]
    (30.0, 26.1, 33.9, 't over 4 tiles')
    """
    v = np.asarray([x for x in values if x is not None], float)
    v = v[np.isfinite(v)]
    out = {"mean": float(v.mean()) if len(v) else float("nan"), "low": None, "high": None,
           "level": float(level), "method": f"t over {len(v)} {unit}",
           "n_units": int(len(v))}  # fmt: skip
    if len(v) >= 2:
        half = _t(level, len(v) - 1) * float(v.std(ddof=1)) / float(np.sqrt(len(v)))
        out.update(low=out["mean"] - half, high=out["mean"] + half)
    return out


def _finite(v):
    return v is not None and np.isfinite(v)


def nested_interval(runs, value: str, *, data: str = "data_seed", model: str = "seed",
                    level: float = LEVEL) -> dict:  # fmt: skip
    """Mean, interval and split spread of a figure over (data seed, model seed) runs.

    Parameters
    ----------
    runs : pandas.DataFrame
        One row per run: the ``data`` and ``model`` seed columns and ``value``.
        Without a ``data`` column every run counts as one data realisation.
    value : str
        The figure's column.
    data, model : str
        The seed columns.
    level : float
        Coverage.

    Returns
    -------
    dict
        ``mean`` (the mean of the data seeds' means: each realisation weighs
        the same), ``low``, ``high`` (None without an interval), ``level``,
        ``method`` (in words), ``n_runs``, ``n_data_seeds``, ``n_model_seeds``
        (most per data seed), ``std`` (over all runs), ``std_between_data``
        and ``std_between_model`` (a one-way random-effects split; None where
        the design cannot separate them: one model seed per data seed, or one
        data seed).

    Notes
    -----
    With two or more data seeds the interval is Student's t over the data
    seeds' means (n - 1 degrees of freedom): it holds both sources of
    variance, the model seeds' through each mean. With one data seed it is t
    over the model seeds, and says that the data's spread is not in it. One
    run: no interval.
    """
    import pandas as pd

    frame = pd.DataFrame(runs)
    if value not in frame:
        raise ValueError(f"'runs' has no column {value!r}.")
    frame = frame[np.isfinite(frame[value].astype(float))]
    if data not in frame:
        frame = frame.assign(**{data: 0})
    vals = frame[value].astype(float)
    n = len(frame)
    out = {"mean": float("nan"), "low": None, "high": None, "level": level, "method": "",
           "n_runs": n, "n_data_seeds": 0, "n_model_seeds": 0, "std": None,
           "std_between_data": None, "std_between_model": None}  # fmt: skip
    if n == 0:
        out["method"] = "no finite run"
        return out
    groups = vals.groupby(frame[data].to_numpy())
    means = groups.mean().to_numpy(float)
    sizes = groups.size().to_numpy()
    n_data = len(means)
    out.update(mean=float(means.mean()), n_data_seeds=n_data, n_model_seeds=int(sizes.max()),
               std=float(vals.std(ddof=1)) if n > 1 else None)  # fmt: skip
    if n_data >= 2:
        half = _t(level, n_data - 1) * float(means.std(ddof=1)) / np.sqrt(n_data)
        out["method"] = f"t over {n_data} data seeds"
        if sizes.max() > 1:
            out["method"] += f" (each the mean of up to {int(sizes.max())} model seeds)"
            within = groups.var(ddof=1).dropna().to_numpy(float)
            w = float(within.mean()) if len(within) else 0.0
            b = max(0.0, float(means.var(ddof=1)) - w / float(np.mean(sizes)))
            out.update(std_between_data=float(np.sqrt(b)), std_between_model=float(np.sqrt(w)))
    elif n >= 2:
        half = _t(level, n - 1) * float(vals.std(ddof=1)) / np.sqrt(n)
        out["method"] = (
            f"t over {n} model seeds (one data realisation: the data's spread is not in it)"
        )
        out["std_between_model"] = out["std"]
    else:
        out["method"] = "one run: no interval"
        return out
    out.update(low=float(out["mean"] - half), high=float(out["mean"] + half))
    return out


def difference_interval(a, b, value: str, *, offset: float = 0.0, data: str = "data_seed",
                        model: str = "seed", level: float = LEVEL) -> dict:  # fmt: skip
    """Interval of ``mean(a) - mean(b) - offset`` over runs, paired by data seed.

    Two rows scored on the same data realisations share its draw (common
    random numbers), so their difference is taken per data seed and the
    interval is t over those differences: much narrower than the two
    intervals apart. With fewer than two shared data seeds, Welch's interval
    over the model seeds of the one realisation.

    Parameters
    ----------
    a, b : pandas.DataFrame
        Runs as for :func:`nested_interval`.
    value : str
        The figure's column.
    offset : float
        Subtracted from the difference (a criterion "a > b + 10" is
        ``difference_interval(a, b, offset=10) > 0``).

    Returns
    -------
    dict
        As :func:`nested_interval` (``mean``, ``low``, ``high``, ``method``,
        ``n_data_seeds``).

    Examples
    --------
    >>> import pandas as pd
    >>> a = pd.DataFrame({"data_seed": [0, 1, 2], "seed": 0, "f1": [80., 60., 70.]})
    >>> b = pd.DataFrame({"data_seed": [0, 1, 2], "seed": 0, "f1": [70., 51., 59.]})
    >>> d = difference_interval(a, b, "f1")
    >>> d["mean"], d["low"] > 0
    (10.0, True)
    """
    import pandas as pd

    fa, fb = pd.DataFrame(a), pd.DataFrame(b)
    for f in (fa, fb):
        if value not in f:
            raise ValueError(f"the runs have no column {value!r}.")
        if data not in f:
            f[data] = 0
    ma = fa[np.isfinite(fa[value].astype(float))].groupby(data)[value].mean()
    mb = fb[np.isfinite(fb[value].astype(float))].groupby(data)[value].mean()
    shared = ma.index.intersection(mb.index)
    out = {"mean": float("nan"), "low": None, "high": None, "level": level, "method": "",
           "n_data_seeds": len(shared)}  # fmt: skip
    if len(shared) < 2 and model in fa and model in fb:
        # one realisation: pair the runs by model seed (the same split of the same data)
        ra = fa.groupby([data, model])[value].mean()
        rb = fb.groupby([data, model])[value].mean()
        pairs = ra.index.intersection(rb.index)
        if len(pairs) >= 2:
            d = (ra[pairs] - rb[pairs] - offset).to_numpy(float)
            d = d[np.isfinite(d)]
        else:
            d = np.zeros(0)
        if len(d) >= 2:
            half = _t(level, len(d) - 1) * float(d.std(ddof=1)) / np.sqrt(len(d))
            out.update(mean=float(d.mean()), low=float(d.mean() - half),
                       high=float(d.mean() + half),
                       method=f"paired t over {len(d)} model seeds (one data realisation: the "
                              f"data's spread is not in it)")  # fmt: skip
            return out
    if len(shared) >= 2:
        d = (ma[shared] - mb[shared] - offset).to_numpy(float)
        half = _t(level, len(d) - 1) * float(d.std(ddof=1)) / np.sqrt(len(d))
        out.update(mean=float(d.mean()), low=float(d.mean() - half), high=float(d.mean() + half),
                   method=f"paired t over {len(d)} data seeds")  # fmt: skip
        return out
    va = fa[value].astype(float).dropna().to_numpy()
    vb = fb[value].astype(float).dropna().to_numpy()
    if len(va) == 0 or len(vb) == 0:
        out["method"] = "no finite run"
        return out
    out["mean"] = float(va.mean() - vb.mean() - offset)
    if len(va) < 2 or len(vb) < 2:
        out["method"] = "one run: no interval"
        return out
    sa, sb = va.var(ddof=1) / len(va), vb.var(ddof=1) / len(vb)
    se = float(np.sqrt(sa + sb))
    if se == 0:
        out.update(low=out["mean"], high=out["mean"], method="Welch t (no spread)")
        return out
    df = (sa + sb) ** 2 / (sa**2 / (len(va) - 1) + sb**2 / (len(vb) - 1))
    half = _t(level, df) * se
    out.update(low=out["mean"] - half, high=out["mean"] + half,
               method=f"Welch t over model seeds ({len(va)} and {len(vb)} runs, one data "
                      f"realisation)")  # fmt: skip
    return out


def ratio_interval(
    var_a: float, n_a: int, var_b: float, n_b: int, *, level: float = LEVEL
) -> dict:
    """Interval of the variance ratio ``var_a / var_b`` (F, runs taken as independent).

    Examples
    --------
    >>> r = ratio_interval(1.0, 30, 100.0, 3)
    >>> r["mean"], r["high"] < 1
    (0.01, True)
    """
    from scipy import stats

    out = {"mean": float("nan"), "low": None, "high": None, "level": level,
           "method": f"F interval of the variance ratio ({n_a} and {n_b} runs)"}  # fmt: skip
    if n_a < 2 or n_b < 2:
        out["method"] = "one run: no spread to compare"
        return out
    if var_b <= 0:
        out["mean"] = float("inf") if var_a > 0 else float("nan")
        out["method"] = "the other spread is 0"
        if var_a == 0:
            out.update(mean=1.0, low=1.0, high=1.0)
        return out
    ratio = float(var_a) / float(var_b)
    lo = stats.f.ppf(0.5 + level / 2, n_a - 1, n_b - 1)
    hi = stats.f.ppf(0.5 - level / 2, n_a - 1, n_b - 1)
    out.update(mean=ratio, low=ratio / float(lo), high=ratio / float(hi))
    return out


def bootstrap_interval(units: Sequence, statistic: Callable, *, n_boot: int = 1000, seed: int = 0,
                       level: float = LEVEL, what: str = "units") -> dict:  # fmt: skip
    """Percentile bootstrap of ``statistic`` over resampled units.

    Parameters
    ----------
    units : sequence
        The independent units (the explorations, the cracks): whatever
        ``statistic`` takes.
    statistic : callable
        ``statistic(list of units) -> float`` (NaN where undefined).
    n_boot : int
        Resamples (with replacement, as many units as there are).
    seed : int
        Seed of the resampling.
    what : str
        What a unit is, for the method's words.

    Returns
    -------
    dict
        ``mean`` (the statistic on all units), ``low``, ``high`` (percentiles
        of the finite resamples; None with fewer than 2 units), ``level``,
        ``method``, ``n_units``.

    Examples
    --------
    >>> units = [[1, 1], [0, 1], [1, 0], [1, 1], [0, 0]]
    >>> iv = bootstrap_interval(units, lambda u: float(np.mean(np.concatenate(u))), seed=0)
    >>> iv["mean"], iv["low"] <= 0.6 <= iv["high"], iv["n_units"]
    (0.6, True, 5)
    """
    from cracklib.check import check_int

    n_boot = check_int("n_boot", n_boot, low=10)
    units = list(units)
    out = {"mean": float(statistic(units)) if units else float("nan"), "low": None,
           "high": None, "level": level, "n_units": len(units),
           "method": f"bootstrap over {len(units)} {what} ({n_boot} resamples)"}  # fmt: skip
    if len(units) < 2:
        one = what[:-1] if len(units) == 1 and what.endswith("s") else what
        out["method"] = f"{len(units)} {one}: no interval"
        return out
    rng = np.random.default_rng(seed)
    draws = np.empty(n_boot)
    for i in range(n_boot):
        idx = rng.integers(0, len(units), len(units))
        draws[i] = statistic([units[j] for j in idx])
    draws = draws[np.isfinite(draws)]
    if len(draws) < n_boot // 2:
        out["method"] += ": undefined in most resamples"
        return out
    lo, hi = np.quantile(draws, [0.5 - level / 2, 0.5 + level / 2])
    out.update(low=float(lo), high=float(hi))
    return out


_OPS = {">=": np.greater_equal, ">": np.greater, "<=": np.less_equal, "<": np.less}


def compare(interval: dict | None, op: str, threshold: float) -> str | None:
    """The three-way verdict of ``value <op> threshold`` judged on an interval.

    :data:`REPRODUCED` when the whole interval meets it, :data:`NOT_REPRODUCED`
    when none of it does, :data:`UNDECIDED` when it straddles, when there is
    no interval (one run) or when the figure is undefined (NaN). An interval
    without bounds but with a point and the method ``'point'`` (a table with
    no runs in it) is judged on its point. None: nothing measured.

    Examples
    --------
    >>> compare({"mean": 5.0, "low": 1.0, "high": 9.0}, ">", 0)
    'reproduced'
    >>> compare({"mean": 5.0, "low": -1.0, "high": 9.0}, ">", 0)
    'undecided'
    >>> compare({"mean": 5.0, "low": None, "high": None, "method": "point"}, "<", 0)
    'not reproduced'
    """
    if op not in _OPS:
        raise ValueError(f"'op' must be one of {', '.join(_OPS)}, got {op!r}.")
    if interval is None:
        return None
    if not _finite(interval.get("mean")):  # measured, but undefined (one run of a spread...)
        return UNDECIDED
    f = _OPS[op]
    lo, hi = interval.get("low"), interval.get("high")
    if not (_finite(lo) and _finite(hi)):
        if interval.get("method") == "point":
            return REPRODUCED if f(interval["mean"], threshold) else NOT_REPRODUCED
        return UNDECIDED
    meets = [bool(f(lo, threshold)), bool(f(hi, threshold))]
    if all(meets):
        return REPRODUCED
    if not any(meets):
        return NOT_REPRODUCED
    return UNDECIDED


def all_of(verdicts) -> str | None:
    """Several comparisons joined by "and": not reproduced if one is, reproduced if all are.

    Examples
    --------
    >>> all_of(["reproduced", "undecided"]), all_of(["undecided", "not reproduced"])
    ('undecided', 'not reproduced')
    >>> all_of(["reproduced", None]) is None
    True
    """
    verdicts = list(verdicts)
    if not verdicts or any(v is None for v in verdicts):
        return None
    if NOT_REPRODUCED in verdicts:
        return NOT_REPRODUCED
    if all(v == REPRODUCED for v in verdicts):
        return REPRODUCED
    return UNDECIDED


def as_bool(verdict) -> bool | None:
    """``reproduced`` as a boolean: True / False where the verdict is decided, else None.

    Examples
    --------
    >>> as_bool("reproduced"), as_bool("not reproduced"), as_bool("undecided")
    (True, False, None)
    """
    return {REPRODUCED: True, NOT_REPRODUCED: False}.get(verdict)
