"""Do the paper's findings hold over the emulator's plausible physics? The sensitivity sweep.

Many of the emulator's constants (``emulator/finger.yaml``) are estimates
that no real recording pins down. The sweep ``notebooks/grids/sensitivity.yaml``
(``make sensitivity``) re-runs notebook 50 with one constant at a time moved
over its plausible range, the others as documented, through the notebook
parameter ``emulator_physics`` (:func:`emulator.finger.apply_overrides`
strings such as ``'panda.rest_gap_sd_m=1.5e-3'``; empty: the nominal point).
Training CNNs at every point would cost hours, so the sweep trains Random
Forests only (``n_seeds_cnn = 0``) and judges the findings that the RF rows
decide on their own:

- :func:`rf_verdicts`: those verdicts from one run's tables (notebook 50
  writes them to its results file, so ``python -m cracklib batch`` puts them
  in the batch table's ``50_model_training.rf_verdicts.<finding>`` columns);
- :func:`sweep_points`: the grid's points as (parameter, value);
- :func:`summarise_sweep`: per finding and swept parameter, the verdict at
  each value and whether it holds over the whole range (``over_range``);
- :func:`load_sweep`: that summary for ``reports/batch-sensitivity/``, or
  None when the sweep has not run (the report, notebook 90, shows it beside
  each finding: :func:`cracklib.pipeline.report.findings`'s ``over_range``).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping
from pathlib import Path

from cracklib.pipeline import paths
from cracklib.pipeline.suite import MODEL_TRAINING

__all__ = [
    "FOLDER",
    "GRID",
    "HOLDS",
    "NOTEBOOK",
    "PARAMETER",
    "VERDICTS",
    "load_sweep",
    "rf_verdicts",
    "summarise_sweep",
    "sweep_points",
]

#: The findings the Random Forest rows decide alone
#: (ids of :data:`cracklib.pipeline.report.FINDING_IDS`).
VERDICTS = ("d_only_generalise_worst", "p_fixes_d_only", "time_features_degrade", "sim_to_real")
#: The notebook the sweep runs, and its parameter that carries a point's physics overrides.
NOTEBOOK = MODEL_TRAINING
PARAMETER = "emulator_physics"
#: ``over_range`` of a finding whose verdict is the nominal one at every swept value.
HOLDS = "holds over the emulator's plausible range"
#: The sweep's grid file and the folder ``python -m cracklib batch`` writes it to.
GRID = paths.NOTEBOOKS / "grids" / "sensitivity.yaml"
FOLDER = paths.REPORTS / "batch-sensitivity"
_NOT_RUN = "not run"  # a point that failed: no verdict


def rf_verdicts(cross, real=None, *, runs=None) -> dict:
    """The paper's findings that the Random Forest rows decide alone.

    The criteria of :mod:`cracklib.pipeline.report`, with "every model" meaning RF
    only (:func:`~cracklib.pipeline.report.offline_findings` with ``models=('RF',)``,
    :func:`~cracklib.pipeline.report.sim_to_real_finding` on the RF rows):

    - ``d_only_generalise_worst``: RF's D1,2,3 F1 <= its lowest F1 with P
      (:data:`~cracklib.pipeline.report.WITH_P`);
    - ``p_fixes_d_only``: RF's lowest D+P F1 (:data:`~cracklib.pipeline.report.D_PLUS_P`)
      > its D1,2,3 F1 + 10;
    - ``time_features_degrade``: RF-time's mean F1 over the subsets with P <
      RF's - 5;
    - ``sim_to_real``: RF D2,3+P, trained on emulated Panda data, reaches on the
      real 2020 recordings the balanced accuracy the paper's row implies (87.2).

    Parameters
    ----------
    cross : pandas.DataFrame or list of dict
        Notebook 50's ``cross_setup`` (:func:`cracklib.pipeline.experiments.summarise`:
        ``model``, ``sensors``, ``f1_mean``, ``f1_std``); rows of other
        models are ignored.
    real : pandas.DataFrame, list of dict or None
        Notebook 50's ``sim_to_real`` rows (the transfer matrix: ``train``,
        ``model``, ``sensors``, ``balanced_accuracy``...); None: no real test.
    runs : pandas.DataFrame, optional
        Notebook 50's ``cross_runs`` (the per-run F1 behind ``cross``): the
        verdicts are judged on intervals. None: on the means.

    Returns
    -------
    dict of str to str or None
        :data:`VERDICTS` -> the three-way verdict (``'reproduced'``, ``'not
        reproduced'``, ``'undecided'``: :mod:`cracklib.pipeline.intervals`), or
        None where the rows needed are missing (no RF-time rows, no real test).

    Examples
    --------
    >>> subsets = ("P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P")
    >>> cross = [{"model": m, "sensors": s, "f1_std": 1.0,
    ...           "f1_mean": 40.0 if s == "D1,2,3" else (86.0 if m == "RF" else 60.0)}
    ...          for m in ("RF", "RF-time") for s in subsets]
    >>> v = rf_verdicts(cross)
    >>> v["d_only_generalise_worst"], v["p_fixes_d_only"], v["time_features_degrade"]
    ('reproduced', 'reproduced', 'reproduced')
    >>> v["sim_to_real"] is None  # no real test given
    True
    >>> real = [{"train": "panda", "model": "RF", "sensors": "D2,3+P", "balanced_accuracy": 70.0,
    ...          "f1": 70.0, "recall": 99.0}]
    >>> rf_verdicts(cross, real)["sim_to_real"]
    'not reproduced'
    """
    import pandas as pd

    from cracklib.pipeline import report

    findings = report.offline_findings(cross, models=("RF",), runs=runs)
    out = {f["id"]: f["verdict"] for f in findings if f["id"] in VERDICTS}
    rf_real = None
    if real is not None:
        frame = real if isinstance(real, pd.DataFrame) else pd.DataFrame(list(real))
        rf_real = frame[frame["model"] == "RF"] if "model" in frame else frame.iloc[0:0]
    out["sim_to_real"] = report.sim_to_real_finding(rf_real)["verdict"]
    return {k: out[k] for k in VERDICTS}


def _split(text) -> tuple:
    """A point's ``emulator_physics`` -> (parameter, value as written); nominal: (None, None)."""
    from emulator.finger import parse_overrides

    text = "" if text is None else str(text).strip()
    keys = list(parse_overrides(text))
    if not keys:
        return None, None
    if len(keys) > 1:
        raise ValueError(
            f"{PARAMETER!r} point {text!r}: a one-at-a-time sweep moves one constant per point, "
            f"got {len(keys)} ({', '.join(keys)})."
        )
    return keys[0], text.partition("=")[2].strip().rstrip(";,").strip()


def sweep_points(grid: str | os.PathLike | Mapping = GRID) -> list[dict]:
    """The points of a sensitivity grid, each as the constant it moves and its value.

    Parameters
    ----------
    grid : path-like or mapping
        A grid file (:mod:`cracklib.pipeline.batch`'s format) or its content, whose
        ``grid`` has the one list :data:`PARAMETER`; default :data:`GRID`.

    Returns
    -------
    list of dict
        In the grid's order: ``emulator_physics`` (the point's string),
        ``parameter`` and ``value`` (as written; both None at the nominal
        point, the empty string).

    Raises
    ------
    FileNotFoundError, ValueError
        No such file; a grid without the :data:`PARAMETER` list, or with
        other lists (not one at a time), or a point that moves two constants.

    Examples
    --------
    >>> pts = sweep_points({"grid": {"emulator_physics": ["", "finger.tip_radius_m=5e-3"]}})
    >>> [(p["parameter"], p["value"]) for p in pts]
    [(None, None), ('finger.tip_radius_m', '5e-3')]
    >>> nominal = [p for p in sweep_points() if p["parameter"] is None]
    >>> len(nominal)
    1
    """
    import yaml

    where = "grid"
    if not isinstance(grid, Mapping):
        path = Path(grid)
        if not path.is_file():
            raise FileNotFoundError(f"grid file not found: {path}")
        where = str(path)
        grid = yaml.safe_load(path.read_text(encoding="utf-8"))
    lists = (grid or {}).get("grid") if isinstance(grid, Mapping) else None
    if not isinstance(lists, Mapping) or not isinstance(lists.get(PARAMETER), list):
        raise ValueError(f"{where}: 'grid' must have the list {PARAMETER!r}.")
    others = sorted(set(lists) - {PARAMETER})
    if others:
        raise ValueError(f"{where}: a one-at-a-time sweep varies {PARAMETER!r} only; "
                         f"'grid' also varies {', '.join(others)}.")  # fmt: skip
    out = []
    for text in lists[PARAMETER]:
        parameter, value = _split(text)
        out.append({PARAMETER: "" if text is None else str(text), "parameter": parameter,
                    "value": value})  # fmt: skip
    return out


_WORDS = ("reproduced", "not reproduced", "undecided")


def _verdict(value):
    """A verdict cell of the batch table -> 'reproduced', 'not reproduced', 'undecided' or None.

    Tables of earlier sweeps hold booleans (``True`` / ``'True'``: reproduced).
    """
    if isinstance(value, str):
        word = value.strip().lower()
        return {"true": "reproduced", "false": "not reproduced"}.get(
            word, word if word in _WORDS else None
        )
    if value is None or value != value:  # None, NaN
        return None
    return "reproduced" if bool(value) else "not reproduced"


def _label(verdict) -> str:
    return "not judged" if verdict is None else str(verdict)


def _read_table(table_or_folder):
    import pandas as pd

    if isinstance(table_or_folder, pd.DataFrame):
        return table_or_folder.copy(), "table"
    path = Path(table_or_folder)
    if path.is_dir():
        path = path / "table.csv"
    if not path.is_file():
        raise FileNotFoundError(f"no batch table: {path} (run `make sensitivity` first)")
    return pd.read_csv(path), str(path)


def summarise_sweep(table_or_folder) -> object:
    """Per finding and swept constant: the RF verdict at each value, and over the whole range.

    Parameters
    ----------
    table_or_folder : pandas.DataFrame or path-like
        The batch table (``table.csv``, a row per point: its
        :data:`PARAMETER`, ``status`` and the
        ``50_model_training.rf_verdicts.<finding>`` columns), or the batch
        folder that holds it (``reports/batch-sensitivity``).

    Returns
    -------
    pandas.DataFrame
        One row per (finding, parameter), findings in :data:`VERDICTS` order
        and parameters in the grid's: ``finding``, ``parameter``, ``nominal``
        (the three-way verdict as documented: reproduced, not reproduced,
        undecided, or None), ``verdicts``
        (``'<value>: <verdict>; ...'``, verdicts in the report's words, or
        ``'not run'`` for a point that failed), ``flips_at`` (the values whose
        verdict differs from the nominal one, undecided included,
        comma-separated; ``''`` none)
        and ``over_range``, the same on each row of a finding:
        :data:`HOLDS` when the verdict equals the nominal one at every value
        of every parameter; ``'depends on <param> (flips at <values>), ...'``
        naming each parameter that flips it; ``'holds where measured (not
        measured: ...)'`` when no value flips it but some points gave no
        verdict; ``'not judged: ...'`` when the nominal point gave none.

    Raises
    ------
    FileNotFoundError
        No ``table.csv``.
    ValueError
        No :data:`PARAMETER` column, no verdict columns (the points ran
        before notebook 50 wrote them: re-run with ``--force``), no nominal
        point, a value that appears twice, or a point moving two constants.

    Examples
    --------
    >>> import pandas as pd
    >>> col = "50_model_training.rf_verdicts.p_fixes_d_only"
    >>> table = pd.DataFrame({
    ...     "emulator_physics": ["", "panda.rest_gap_sd_m=0", "panda.rest_gap_sd_m=1.5e-3",
    ...                          "finger.tip_radius_m=5e-3"],
    ...     "status": ["ok"] * 4, col: [True, True, False, True]})
    >>> s = summarise_sweep(table)
    >>> s[["parameter", "verdicts", "flips_at"]].to_dict("records")[0]
    {'parameter': 'panda.rest_gap_sd_m',
     'verdicts': '0: reproduced; 1.5e-3: not reproduced', 'flips_at': '1.5e-3'}
    >>> s["over_range"].iloc[0]
    'depends on panda.rest_gap_sd_m (flips at 1.5e-3)'
    """
    import pandas as pd

    table, where = _read_table(table_or_folder)
    if PARAMETER not in table:
        raise ValueError(f"{where}: no column {PARAMETER!r}; not a sensitivity sweep's table.")
    columns = {v: f"{NOTEBOOK}.rf_verdicts.{v}" for v in VERDICTS}
    present = [v for v in VERDICTS if columns[v] in table]
    if not present:
        raise ValueError(
            f"{where}: no column {NOTEBOOK}.rf_verdicts.<finding> (expected "
            f"{', '.join(columns.values())}); its points ran before notebook 50 wrote its RF "
            f"verdicts: re-run the sweep with --force."
        )
    points = [("" if p != p or p is None else str(p).strip()) for p in table[PARAMETER]]
    seen = set()
    for p in points:
        if p in seen:
            raise ValueError(f"{where}: {PARAMETER} {p!r} appears twice; a one-at-a-time sweep "
                             f"has one point per value (vary nothing else).")  # fmt: skip
        seen.add(p)
    if "" not in seen:
        raise ValueError(f"{where}: no nominal point ({PARAMETER} ''): nothing to compare with.")
    ran = (
        table["status"].isin(("ok", "skipped")).tolist()
        if "status" in table
        else [True] * len(table)
    )
    where_of = [_split(p) for p in points]
    nominal_at = points.index("")
    rows = []
    for finding in present:
        verdicts = [
            _verdict(v) if ok else _NOT_RUN
            for v, ok in zip(table[columns[finding]], ran, strict=True)
        ]
        nominal = verdicts[nominal_at]
        swept: dict[str, list] = {}
        for (parameter, value), verdict in zip(where_of, verdicts, strict=True):
            if parameter is not None:
                swept.setdefault(parameter, []).append((value, verdict))
        judged = nominal in _WORDS
        flips = {
            p: [v for v, got in vals if judged and got in _WORDS and got != nominal]
            for p, vals in swept.items()
        }
        unmeasured = [f"{p} {v}" for p, vals in swept.items() for v, got in vals
                      if got not in _WORDS]  # fmt: skip
        text = _over_range(nominal, swept, flips, unmeasured)
        for parameter, vals in swept.items() or [(None, [])]:
            rows.append({
                "finding": finding, "parameter": parameter, "nominal": nominal,
                "verdicts": "; ".join(f"{v}: {_label(got)}" for v, got in vals),
                "flips_at": ", ".join(flips.get(parameter, [])), "over_range": text,
            })  # fmt: skip
    return pd.DataFrame(
        rows,
        columns=["finding", "parameter", "nominal", "verdicts", "flips_at", "over_range"],
    )


def _over_range(nominal, swept, flips, unmeasured) -> str:
    if nominal not in _WORDS:
        why = "the nominal point did not run" if nominal == _NOT_RUN else "no nominal verdict"
        return f"not judged: {why}"
    if not swept:
        return "not judged: the sweep moves no constant"
    flipped = [f"{p} (flips at {', '.join(v)})" for p, v in flips.items() if v]
    missing = f" (not measured: {', '.join(unmeasured)})" if unmeasured else ""
    if flipped:
        return "depends on " + ", ".join(flipped) + missing
    return f"holds where measured{missing}" if unmeasured else HOLDS


def load_sweep(folder: str | os.PathLike = FOLDER):
    """The sensitivity sweep's summary, if the sweep has run.

    Parameters
    ----------
    folder : path-like
        The batch folder (default :data:`FOLDER`, ``reports/batch-sensitivity``).

    Returns
    -------
    pandas.DataFrame or None
        :func:`summarise_sweep` of the folder; None when it has no
        ``table.csv`` yet, or (with a warning saying why) when its table is
        not a sweep's that can be summarised.

    Examples
    --------
    >>> import tempfile
    >>> load_sweep(tempfile.mkdtemp()) is None
    True
    """
    folder = Path(folder)
    if not (folder / "table.csv").is_file():
        return None
    try:
        return summarise_sweep(folder)
    except ValueError as exc:
        warnings.warn(f"sensitivity sweep not shown: {exc}", stacklevel=2)
        return None
