"""Batch runs: one notebook (or the whole suite) over a parameter grid.

``python -m cracklib batch grid.yaml`` reads a grid file::

    name: wavelets-by-seed          # optional; the output folder is reports/batch-<name>/
    notebook: 40_feature_extraction # a notebook name, or "suite" for every notebook in order
    profile: quick                  # the base parameters (cracklib/pipeline/profiles.yaml)
    parameters:                     # optional: fixed for every point
      cv_folds: 3
    grid:                           # every combination of these lists is one point
      seed: [0, 1, 2]
      sweep_sensors: ["D1,2,3", "D1,2+P"]

and executes every point with papermill (:func:`cracklib.pipeline.suite.run_suite`)
into its own folder ``reports/batch-<name>/<point>/``, then writes

- ``table.csv``: one row per point: its parameters, status, seconds and every
  scalar of its results files (``<notebook>.<key>`` columns);
- ``tables/<notebook>.<key>.csv``: each list-of-records result (e.g. notebook
  50's ``cross_setup``) over all points, with the point's parameters as
  columns, ready for a group-by;
- ``batch.json``: the grid and every point's parameters, status and error.

Points run on a local process pool (``workers``) or, with ``scheduler``, on
an existing Dask distributed cluster (its workers must see this project at
the same path). A point that fails is recorded and the others go on; a point
already done with the same identity is reused when the batch runs again, so a
batch killed half-way resumes where it stopped. A point's identity
(``<point>/point.json``) is its notebook (name and content), the profile, every
parameter each notebook receives (the profile's, the fixed ones and the
point's) and the project version: change any of them and the point re-runs.
"""

from __future__ import annotations

import itertools
import json
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from cracklib.check import check_int
from cracklib.pipeline import paths
from cracklib.pipeline.io import atomic_write_text

__all__ = ["BatchResult", "expand_grid", "load_grid", "run_batch"]

SUITE = "suite"
_GRID_KEYS = {"name", "notebook", "profile", "parameters", "grid"}


@dataclass
class BatchResult:
    """What a batch did.

    Attributes
    ----------
    folder : Path
        ``reports/batch-<name>``.
    points : list of dict
        Per point: ``id``, ``parameters``, ``status`` (``'ok'`` or
        ``'failed'``), ``seconds``, ``error`` and ``reused`` (True when the
        point was already done with the same identity and did not run again;
        its status and seconds are those of the run that made it).
    table : pandas.DataFrame
        The combined table (also ``table.csv``).
    """

    folder: Path
    points: list = field(default_factory=list)
    table: object = None

    @property
    def n_failed(self) -> int:
        """Number of points that failed."""
        return sum(p["status"] == "failed" for p in self.points)


def load_grid(path: str | os.PathLike, *, notebooks_dir=paths.NOTEBOOKS) -> dict:
    """Read and check a grid file.

    Returns
    -------
    dict
        ``name``, ``notebook``, ``profile``, ``parameters``, ``grid``.

    Raises
    ------
    FileNotFoundError, ValueError
        Naming the file and the key that is wrong.
    """
    import yaml

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"grid file not found: {path}")
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({exc})") from None
    spec = check_grid(doc, where=str(path), default_name=path.stem, notebooks_dir=notebooks_dir)
    # A relative data_source folder is relative to the grid file.
    base = path.resolve().parent

    def resolve(v):
        if isinstance(v, str) and v != "emulator" and not Path(v).is_absolute():
            return str((base / v).resolve())
        return v

    if "data_source" in spec["parameters"]:
        spec["parameters"]["data_source"] = resolve(spec["parameters"]["data_source"])
    if "data_source" in spec["grid"]:
        spec["grid"]["data_source"] = [resolve(v) for v in spec["grid"]["data_source"]]
    return spec


def check_grid(
    doc, *, where: str = "grid", default_name: str = "grid", notebooks_dir=paths.NOTEBOOKS
) -> dict:
    """Check a grid mapping (the content of a grid file); see the module docstring.

    Examples
    --------
    >>> g = check_grid({"notebook": "40_feature_extraction", "grid": {"seed": [0, 1]}})
    >>> g["profile"], g["name"], len(expand_grid(g["grid"]))
    ('quick', 'grid', 2)
    """
    from cracklib.pipeline.suite import PROFILES, list_notebooks

    if not isinstance(doc, Mapping):
        raise ValueError(f"{where}: a grid file must be a mapping with 'notebook' and 'grid'.")
    unknown = sorted(set(doc) - _GRID_KEYS)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed are "
                         f"{', '.join(sorted(_GRID_KEYS))}.")  # fmt: skip
    names = [p.stem for p in list_notebooks(notebooks_dir)]
    notebook = doc.get("notebook")
    if notebook not in (*names, SUITE):
        raise ValueError(f"{where}: 'notebook' must be one of {', '.join(names)} or {SUITE!r}, "
                         f"got {notebook!r}.")  # fmt: skip
    profile = doc.get("profile", "quick")
    if profile not in PROFILES:
        raise ValueError(f"{where}: 'profile' must be one of {', '.join(PROFILES)}, "
                         f"got {profile!r}.")  # fmt: skip
    fixed = doc.get("parameters") or {}
    grid = doc.get("grid")
    if not isinstance(fixed, Mapping):
        raise ValueError(f"{where}: 'parameters' must be a mapping of name -> value.")
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError(f"{where}: 'grid' must be a non-empty mapping of name -> list of values.")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"{where}: grid[{key!r}] must be a non-empty list, got {values!r}.")
    both = sorted(set(fixed) & set(grid))
    if both:
        raise ValueError(f"{where}: {', '.join(both)} set both in 'parameters' and in 'grid'.")
    name = str(doc.get("name") or default_name)
    if not name.replace("-", "").replace("_", "").isalnum():
        raise ValueError(f"{where}: 'name' must be letters, digits, - and _, got {name!r}.")
    declared = _declared(notebook, notebooks_dir)
    undeclared = sorted((set(fixed) | set(grid)) - declared)
    if undeclared:
        raise ValueError(
            f"{where}: {', '.join(undeclared)} is not a parameter of {notebook!r} "
            f"(its parameters: {', '.join(sorted(declared))})."
        )
    if "run_dir" in fixed or "run_dir" in grid:
        raise ValueError(f"{where}: 'run_dir' is set by the batch runner, one folder per point.")
    return {"name": name, "notebook": notebook, "profile": profile,
            "parameters": dict(fixed), "grid": {k: list(v) for k, v in grid.items()}}  # fmt: skip


def _declared(notebook: str, notebooks_dir) -> set[str]:
    import papermill as pm

    from cracklib.pipeline.suite import list_notebooks

    nbs = [p for p in list_notebooks(notebooks_dir) if notebook == SUITE or p.stem == notebook]
    out: set[str] = set()
    for nb in nbs:
        out |= set(pm.inspect_notebook(str(nb)))
    return out


def expand_grid(grid: Mapping) -> list[dict]:
    """Every combination of the grid's values, in order (the last key varies fastest).

    Examples
    --------
    >>> expand_grid({"seed": [0, 1], "wavelet": ["db11", "sym4"]})[:2]
    [{'seed': 0, 'wavelet': 'db11'}, {'seed': 0, 'wavelet': 'sym4'}]
    """
    keys = list(grid)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*grid.values())]


def _point_id(k: int, params: Mapping) -> str:
    """A folder name: the point's number and its parameters, filesystem-safe."""
    text = "_".join(f"{k2}-{v}" for k2, v in params.items())
    safe = "".join(c if c.isalnum() or c in "-_." else "" for c in text.replace(",", "."))
    return f"p{k:03d}_{safe}"[:80]


#: A point's identity and record, written when it has run to the end.
POINT_FILE = "point.json"


def _identity(task: dict, profiles: Mapping | None = None) -> dict:
    """What makes a point the same point: notebook(s), profile, parameters, version.

    ``profiles`` is :func:`cracklib.pipeline.suite.load_profiles`, read once per batch
    by the caller (read here when omitted).
    """
    import hashlib

    from cracklib import __version__
    from cracklib.pipeline.suite import list_notebooks, notebook_parameters

    nbs = [p for p in list_notebooks(task["notebooks_dir"])
           if task["notebook"] == SUITE or p.stem == task["notebook"]]  # fmt: skip
    overrides = {**task["fixed"], **task["parameters"]}
    return {
        "notebook": task["notebook"],
        "profile": task["profile"],
        "version": __version__,
        "notebooks": {
            p.stem: {
                "sha256": hashlib.sha256(p.read_bytes()).hexdigest(),
                "parameters": notebook_parameters(
                    task["profile"], p.stem, overrides=overrides, profiles=profiles
                ),
            }
            for p in nbs
        },
    }


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, default=str)


def _run_point(task: dict) -> dict:
    """Execute one point (in a worker process): returns its record."""
    from cracklib.pipeline.suite import NotebookFailed, run_suite

    t0 = time.perf_counter()
    out = {"id": task["id"], "parameters": task["parameters"], "status": "ok", "error": None}
    (Path(task["folder"]) / task["id"] / POINT_FILE).unlink(missing_ok=True)
    try:
        run_suite(
            task["profile"],
            run_name=task["id"],
            only=None if task["notebook"] == SUITE else [task["notebook"]],
            overrides={**task["fixed"], **task["parameters"]},
            reports_dir=task["folder"],
            notebooks_dir=task["notebooks_dir"],
            progress=False,
            link_latest=False,
        )
    except NotebookFailed as exc:
        out.update(status="failed", error=str(exc).splitlines()[0])
    except Exception as exc:  # noqa: BLE001 - one bad point must not stop the batch
        out.update(status="failed", error=f"{type(exc).__name__}: {exc}")
    out["seconds"] = round(time.perf_counter() - t0, 2)
    if out["status"] == "ok":
        doc = {"identity": task["identity"], "seconds": out["seconds"]}
        text = json.dumps(doc, indent=2, sort_keys=True, default=str) + "\n"
        atomic_write_text(Path(task["folder"]) / task["id"] / POINT_FILE, text)
    return out


def _done(folder: Path, task: dict) -> dict | None:
    """The earlier record of this point if it ran to the end with the same identity."""
    point = folder / task["id"] / POINT_FILE
    record = folder / task["id"] / "suite.json"
    if not (point.is_file() and record.is_file()):
        return None
    try:
        doc = json.loads(point.read_text(encoding="utf-8"))
        entries = json.loads(record.read_text(encoding="utf-8"))["notebooks"]
    except (json.JSONDecodeError, KeyError, TypeError):
        return None
    if not isinstance(doc, Mapping) or _canonical(doc.get("identity")) != _canonical(
        task["identity"]
    ):
        return None
    if not entries or not all(e.get("status") == "ok" for e in entries):
        return None
    return {"status": "ok", "seconds": doc.get("seconds"), "error": None, "reused": True}


def run_batch(
    grid: str | os.PathLike | Mapping,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    reports_dir: str | os.PathLike = paths.REPORTS,
    notebooks_dir: str | os.PathLike = paths.NOTEBOOKS,
    force: bool = False,
    progress: bool = True,
) -> BatchResult:
    """Run a notebook (or the suite) over every point of a parameter grid.

    Parameters
    ----------
    grid : path-like or mapping
        A grid file (see the module docstring) or its content.
    workers : int, optional
        Local processes running points at once; default half the CPU cores
        (each point's kernel uses its own threads), at least 1.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``): the
        points are submitted there instead of the local pool.
    reports_dir : path-like
        The batch folder is ``<reports_dir>/batch-<name>``.
    notebooks_dir : path-like
        Where the notebooks are.
    force : bool
        Re-run points that are already done.
    progress : bool
        Show a progress bar over the points.

    Returns
    -------
    BatchResult
    """
    from tqdm import tqdm

    if isinstance(grid, Mapping):
        spec = check_grid(grid, notebooks_dir=notebooks_dir)
    else:
        spec = load_grid(grid, notebooks_dir=notebooks_dir)
    if workers is not None:
        workers = check_int("workers", workers, low=1)
    folder = Path(reports_dir) / f"batch-{spec['name']}"
    folder.mkdir(parents=True, exist_ok=True)
    tasks = [
        {"id": _point_id(k, p), "parameters": p, "fixed": spec["parameters"],
         "notebook": spec["notebook"], "profile": spec["profile"], "folder": str(folder),
         "notebooks_dir": str(notebooks_dir)}
        for k, p in enumerate(expand_grid(spec["grid"]))
    ]  # fmt: skip
    from cracklib.pipeline.suite import load_profiles

    profiles = load_profiles()
    for t in tasks:
        t["identity"] = _identity(t, profiles)
    records = {t["id"]: {"id": t["id"], "parameters": t["parameters"], "status": "pending",
                         "seconds": None, "error": None, "reused": False}
               for t in tasks}  # fmt: skip
    todo = []
    for t in tasks:
        earlier = None if force else _done(folder, t)
        if earlier is not None:
            records[t["id"]].update(earlier)
        else:
            todo.append(t)

    def save():
        doc = {"grid": spec, "scheduler": scheduler, "points": list(records.values())}
        atomic_write_text(folder / "batch.json", json.dumps(doc, indent=2, default=str) + "\n")

    save()
    bar = tqdm(total=len(todo), desc=f"batch {spec['name']}", unit="point", disable=not progress)
    for rec in _execute(todo, workers=workers, scheduler=scheduler):
        records[rec["id"]].update(rec)
        bar.update()
        bar.set_postfix_str(f"{rec['id']}: {rec['status']}")
        save()
    bar.close()
    result = BatchResult(folder=folder, points=list(records.values()))
    result.table = _write_tables(folder, spec, result.points)
    return result


def _execute(tasks: list[dict], *, workers, scheduler):
    """Yield each point's record as it finishes, on the local pool or on Dask."""
    if not tasks:
        return
    if scheduler is not None:
        from distributed import Client, as_completed

        with Client(scheduler) as client:
            futures = client.map(_run_point, tasks, pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    n = workers or max(1, (os.cpu_count() or 2) // 2)
    if n == 1:
        for t in tasks:
            yield _run_point(t)
        return
    with ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn")) as pool:
        for fut in as_completed([pool.submit(_run_point, t) for t in tasks]):
            yield fut.result()


def _scalars(obj, prefix: str, out: dict, depth: int = 0) -> None:
    if isinstance(obj, Mapping) and depth < 3:
        for k, v in obj.items():
            _scalars(v, f"{prefix}.{k}", out, depth + 1)
    elif obj is None or isinstance(obj, bool | int | float | str):
        out[prefix] = obj


def _write_tables(folder: Path, spec: dict, points: list[dict]):
    """``table.csv`` (a row per point) and ``tables/<notebook>.<key>.csv`` (long tables)."""
    import pandas as pd

    from cracklib.pipeline.io import read_run

    rows, long = [], {}
    for p in points:
        row = {"point": p["id"], **p["parameters"], "status": p["status"],
               "reused": p.get("reused", False), "seconds": p["seconds"],
               "error": p["error"]}  # fmt: skip
        run_dir = folder / p["id"]
        results = read_run(run_dir)["results"] if (run_dir / "results").is_dir() else {}
        for nb, res in results.items():
            for key, value in res.items():
                if key == "parameters":
                    continue
                if (
                    isinstance(value, list)
                    and value
                    and all(isinstance(v, Mapping) for v in value)
                ):
                    frame = pd.DataFrame(value)
                    for k, v in reversed(list(p["parameters"].items())):
                        frame.insert(0, k if k not in frame else f"point {k}", v)
                    frame.insert(0, "point", p["id"])
                    long.setdefault(f"{nb}.{key}", []).append(frame)
                else:
                    _scalars(value, f"{nb}.{key}", row)
        rows.append(row)
    table = pd.DataFrame(rows)
    atomic_write_text(folder / "table.csv", table.to_csv(index=False))
    for key, frames in long.items():
        atomic_write_text(folder / "tables" / f"{key}.csv",
                          pd.concat(frames, ignore_index=True).to_csv(index=False))  # fmt: skip
    return table
