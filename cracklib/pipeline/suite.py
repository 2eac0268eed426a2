"""The notebook suite runner: every notebook, in order, through papermill.

``python -m cracklib suite --profile quick|paper`` executes
``notebooks/NN_*.ipynb`` in name order with the profile's parameters
(``cracklib/pipeline/profiles.yaml``) and writes the executed copies to
``reports/<run>/``. It stops at the first failing notebook, naming it and
its cell, and keeps everything that already ran. ``reports/<run>/suite.json``
records each notebook's status and time as it goes, and ``reports/latest``
points to the newest run. When the report notebook (``90_report``) has run,
its executed copy is rendered without code to ``reports/<run>/report.html``.

With ``jobs`` > 1 the notebooks that do not read each other's products
(:data:`NEEDS`) run side by side, each in its own kernel: a notebook starts
once every notebook it needs has finished. The results files are the same
for any ``jobs`` (each notebook computes from its parameters and the caches
its needs filled); the seconds recorded per notebook are wall-clock and
include the time it shared the cores.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import platform
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from cracklib.check import check_int, check_option
from cracklib.pipeline import paths
from cracklib.pipeline.io import atomic_write_text
from cracklib.progress import ENV as PROGRESS_ENV

__all__ = [
    "EMULATED_ACQUISITION",
    "FEATURE_EXTRACTION",
    "GEOMETRY_MRE",
    "IMAGE_PROCESSING",
    "MODEL_TRAINING",
    "NEEDS",
    "NOTEBOOK_NAMES",
    "ONLINE_EXPERIMENT",
    "PATH_PLANNING",
    "PROFILES",
    "REPORT_NOTEBOOK",
    "NotebookFailed",
    "SuiteResult",
    "list_notebooks",
    "load_profiles",
    "notebook_parameters",
    "package_versions",
    "render_html",
    "run_suite",
]

PROFILES = ("quick", "paper")
# The suite's notebooks, by stage. Each name is a notebook's file stem
# (``notebooks/<name>.ipynb``) and the name of its results file
# (``reports/<run>/results/<name>.json``); the library spells them only here.
IMAGE_PROCESSING = "10_image_processing"
PATH_PLANNING = "20_path_planning"
EMULATED_ACQUISITION = "30_emulated_acquisition"
FEATURE_EXTRACTION = "40_feature_extraction"
MODEL_TRAINING = "50_model_training"
ONLINE_EXPERIMENT = "60_online_experiment"
GEOMETRY_MRE = "70_geometry_mre"
REPORT_NOTEBOOK = "90_report"
#: Every notebook of the suite, in execution order (as :func:`list_notebooks` finds them).
NOTEBOOK_NAMES = (IMAGE_PROCESSING, PATH_PLANNING, EMULATED_ACQUISITION, FEATURE_EXTRACTION,
                  MODEL_TRAINING, ONLINE_EXPERIMENT, GEOMETRY_MRE, REPORT_NOTEBOOK)  # fmt: skip
#: The notebooks each one reads the products of (data sets, models and scans
#: through the caches, results files): it starts only after they finished.
#: A notebook not named here needs every notebook before it (the safe order).
NEEDS = {
    IMAGE_PROCESSING: (),
    PATH_PLANNING: (),
    EMULATED_ACQUISITION: (),
    FEATURE_EXTRACTION: (EMULATED_ACQUISITION,),  # its data sets
    MODEL_TRAINING: (EMULATED_ACQUISITION,),
    ONLINE_EXPERIMENT: (MODEL_TRAINING,),  # the classifiers 50 trained
    GEOMETRY_MRE: (MODEL_TRAINING, ONLINE_EXPERIMENT),  # 60's scans
    REPORT_NOTEBOOK: NOTEBOOK_NAMES[:-1],  # every results file
}
_NOTEBOOK_RE = re.compile(r"^\d{2}_[a-z0-9_]+\.ipynb$")
_VERSIONED = (
    "numpy", "scipy", "opencv-python-headless", "plantcv", "sknw", "networkx",
    "scikit-image", "scikit-learn", "pywavelets", "torch", "torchvision",
    "pybullet", "papermill", "pandas",
)  # fmt: skip


class NotebookFailed(RuntimeError):
    """A notebook of the suite raised; names the notebook and its cell."""

    def __init__(self, notebook: str, cell: int | None, error: str, output: Path):
        self.notebook, self.cell, self.error, self.output = notebook, cell, error, output
        where = f"code cell {cell}" if cell is not None else "start-up"
        super().__init__(
            f"notebook {notebook!r} failed in {where}: {error}\n"
            f"The executed copy (with the traceback) is {output}; the notebooks "
            f"before it completed and are kept."
        )


@dataclass
class SuiteResult:
    """What a suite run did.

    Attributes
    ----------
    run_dir : Path
        ``reports/<run>``.
    timings_s : dict of str to float
        Seconds per executed notebook, in order.
    """

    run_dir: Path
    profile: str
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def total_s(self) -> float:
        """Total seconds over all notebooks."""
        return float(sum(self.timings_s.values()))


def load_profiles() -> dict:
    """Read ``cracklib/pipeline/profiles.yaml``.

    Examples
    --------
    >>> sorted(load_profiles())
    ['paper', 'quick']
    """
    import yaml

    with open(Path(__file__).with_name("profiles.yaml"), encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def list_notebooks(notebooks_dir: str | os.PathLike = paths.NOTEBOOKS) -> list[Path]:
    """The suite's notebooks (``NN_verb_noun.ipynb``) in execution order.

    Examples
    --------
    >>> [p.stem for p in list_notebooks()] == list(NOTEBOOK_NAMES)
    True
    """
    folder = Path(notebooks_dir)
    if not folder.is_dir():
        raise FileNotFoundError(f"notebook folder not found: {folder}")
    return sorted(p for p in folder.iterdir() if _NOTEBOOK_RE.match(p.name))


def notebook_parameters(
    profile: str,
    notebook: str,
    *,
    overrides: dict | None = None,
    profiles: Mapping | None = None,
) -> dict:
    """The parameters ``profile`` gives ``notebook`` (before filtering).

    ``overrides`` win over the profile; ``profiles`` is the content of
    ``profiles.yaml`` (:func:`load_profiles`) for a caller that asks for many
    notebooks, read from the file when omitted.

    Examples
    --------
    >>> notebook_parameters("quick", IMAGE_PROCESSING)["profile"]
    'quick'
    """
    check_option("profile", profile, PROFILES)
    prof = (load_profiles() if profiles is None else profiles)[profile]
    params = dict(prof.get("all", {}))
    params.update(prof.get(notebook, {}) or {})
    params.update(overrides or {})
    return params


def package_versions() -> dict[str, str]:
    """Versions of Python and of the suite's main packages."""
    out = {"python": platform.python_version()}
    for name in _VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def machine() -> str:
    """The CPU's model line, core count and the vector units that matter for torch.

    Every timing the suite prints names its machine (a CPU without AVX-512 runs the CNNs
    ~2.3x slower).

    Examples
    --------
    >>> "CPUs" in machine()
    True
    """
    model, flags = "unknown CPU", set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and model == "unknown CPU":
                model = value.strip()
            elif key.strip() == "flags" and not flags:
                flags = set(value.split())
    except OSError:
        pass
    units = [f for f in ("avx2", "avx512f", "avx512_bf16", "amx_bf16") if f in flags]
    kind = "AVX-512" if "avx512f" in flags else ("AVX2" if "avx2" in flags else "no AVX2")
    return f"{model}, {os.cpu_count()} CPUs, {kind} ({' '.join(units) or 'none of avx2/avx512'})"


def _link_latest(reports_dir: Path, run_dir: Path) -> None:
    latest = reports_dir / "latest"
    tmp = reports_dir / f".latest.{os.getpid()}"
    tmp.unlink(missing_ok=True)
    tmp.symlink_to(run_dir.name)
    os.replace(tmp, latest)


def run_suite(
    profile: str = "paper",
    *,
    run_name: str | None = None,
    only: list[str] | None = None,
    overrides: dict | None = None,
    notebooks_dir: str | os.PathLike = paths.NOTEBOOKS,
    reports_dir: str | os.PathLike = paths.REPORTS,
    kernel_name: str = "python3",
    progress: bool = True,
    link_latest: bool = True,
    jobs: int = 1,
) -> SuiteResult:
    """Execute the notebook suite with papermill.

    Parameters
    ----------
    profile : {'quick', 'paper'}
        Parameter set from ``cracklib/pipeline/profiles.yaml``.
    run_name : str, optional
        Folder name under ``reports_dir``; default ``<UTC time>-<profile>``.
    only : list of str, optional
        Notebook names (without ``.ipynb``) to run, in suite order.
    overrides : dict, optional
        Parameters given to every notebook that declares them; a name that
        no notebook of the run declares is refused (a typo would run silently).
    notebooks_dir, reports_dir : path-like
        Where the notebooks are and where runs go.
    kernel_name : str
        Jupyter kernel.
    progress : bool
        Show a progress bar over the notebooks, and one over each notebook's
        cells (the bars inside the notebooks go to the executed copies).
    link_latest : bool
        Point ``<reports_dir>/latest`` to this run.
    jobs : int
        Notebooks run at once, each in its own kernel, in the order
        :data:`NEEDS` allows (1: one after the other). The results files do
        not depend on it; ``suite.json`` records it and the run's wall-clock
        ``wall_seconds`` beside the per-notebook seconds.

    Returns
    -------
    SuiteResult

    Raises
    ------
    NotebookFailed
        At the first failing notebook, naming it and its cell (the notebooks
        running beside it finish first and are recorded; no other one starts).
    ValueError
        Before anything runs: an unknown profile, notebook in ``only``,
        parameter in ``overrides`` (with the nearest declared name) or a
        ``run_name`` that is not a plain folder name.
    """
    check_option("profile", profile, PROFILES)
    jobs = check_int("jobs", jobs, low=1)
    notebooks = list_notebooks(notebooks_dir)
    order = [p.stem for p in notebooks]
    if only is not None:
        names = {p.stem for p in notebooks}
        unknown = sorted(set(only) - names)
        if unknown:
            raise ValueError(
                f"Invalid value for the 'only' parameter: no notebook named "
                f"{', '.join(unknown)}. Allowed values are {', '.join(sorted(names))}."
            )
        notebooks = [p for p in notebooks if p.stem in set(only)]
    declared_by = {nb.stem: _declared_names(nb) for nb in notebooks}
    _check_overrides(overrides or {}, declared_by)
    reports_dir = Path(reports_dir)
    if run_name is None:
        stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%d-%H%M%S")
        run_name = f"{stamp}-{profile}"
    if not run_name or "/" in run_name or run_name in (".", "..", "latest"):
        raise ValueError(f"'run_name' must be a plain folder name, got {run_name!r}.")
    run_dir = reports_dir / run_name
    run_dir.mkdir(parents=True, exist_ok=True)
    if link_latest:
        _link_latest(reports_dir, run_dir)

    result = SuiteResult(run_dir=run_dir, profile=profile)
    record = {
        "profile": profile,
        "run": run_name,
        "started_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "versions": package_versions(),
        "notebooks": [],
    }
    # Re-running part of an existing run (``only``) keeps the other notebooks' entries.
    previous = _read_record(run_dir)
    record["kept"] = {
        n["name"]: n for n in previous.get("notebooks", []) if n.get("name") in order
    }
    _write_record(run_dir, record, order)

    profiles = load_profiles()
    planned = {}  # name -> the parameters it runs with, all checked before anything runs
    for nb in notebooks:
        declared = declared_by[nb.stem]
        specific = profiles[profile].get(nb.stem) or {}
        unknown = sorted(set(specific) - declared)
        if unknown:
            raise ValueError(
                f"profile {profile!r} sets {', '.join(unknown)} for notebook {nb.stem!r}, "
                f"which declares only {', '.join(sorted(declared))} (a typo, or a parameter "
                f"papermill could not parse in its parameters cell?)"
            )
        params = notebook_parameters(profile, nb.stem, overrides=overrides, profiles=profiles)
        params = {k: v for k, v in params.items() if k in declared}
        if "run_dir" in declared:
            params["run_dir"] = str(run_dir.resolve())
        planned[nb.stem] = params
    needs = _needs([nb.stem for nb in notebooks])
    record["jobs"] = jobs
    # Of the notebooks free to start, the one with the longest chain of notebooks waiting
    # on it first (30 before 10 and 20), then suite order.
    depth = _depths(needs)

    from tqdm import tqdm

    bar = tqdm(total=len(notebooks), desc=f"suite ({profile})", unit="notebook",
               disable=not progress)  # fmt: skip
    # A notebook's own cell bar only when one runs at a time (side by side they interleave).
    cell_bars = progress and jobs == 1
    waiting = sorted(notebooks, key=lambda nb: -depth[nb.stem])  # stable: suite order
    running = {}  # future -> (notebook, entry, start time)
    failed = None  # the first failure: (notebook, cell, error, output, exception)
    done: set[str] = set()
    t_start = time.perf_counter()
    # The notebooks' own progress bars stay out of the executed copies and the report;
    # side by side, an idle OpenMP thread sleeps instead of spinning on a shared core
    # (the arithmetic and the thread counts are unchanged).
    env = {PROGRESS_ENV: "0"}
    if jobs > 1:
        env["OMP_WAIT_POLICY"] = os.environ.get("OMP_WAIT_POLICY", "PASSIVE")
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    # One at a time: in this thread, as a plain loop (an interrupt stops it at once).
    # Side by side: a thread per running notebook, each driving its own kernel (Ctrl-C
    # in a terminal reaches the kernels too, which stop their cells).
    if jobs == 1:
        executor, execute = _InlineExecutor(), _execute
    else:
        executor, execute = ThreadPoolExecutor(max_workers=jobs), _execute_in_thread
    try:
        with _environment(env), executor as pool:
            while waiting or running:
                # Start what may start: nothing new once a notebook has failed.
                for nb in list(waiting):
                    if failed is not None or len(running) >= jobs:
                        break
                    if not set(needs[nb.stem]) <= done:
                        continue
                    waiting.remove(nb)
                    entry = {"name": nb.stem, "status": "running", "seconds": None,
                             "started_s": round(time.perf_counter() - t_start, 2),
                             "parameters": planned[nb.stem]}  # fmt: skip
                    record["notebooks"].append(entry)
                    _write_record(run_dir, record, order)
                    names = [n.stem for n, _, _ in running.values()] + [nb.stem]
                    bar.set_postfix_str(", ".join(names))
                    t0 = time.perf_counter()
                    future = pool.submit(execute, nb, run_dir / nb.name, planned[nb.stem],
                                         kernel_name, cwd=Path(notebooks_dir),
                                         progress=cell_bars)  # fmt: skip
                    running[future] = (nb, entry, t0)
                if not running:
                    break  # a failure left the rest waiting
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in sorted(finished, key=lambda f: running[f][0].stem):
                    nb, entry, t0 = running.pop(future)
                    seconds = time.perf_counter() - t0
                    output = run_dir / nb.name
                    exc = future.exception()
                    if exc is not None:
                        entry.update(status="failed", seconds=round(seconds, 2))
                        cell, error = _describe_failure(exc, output)
                        entry["error"] = error
                        entry["cell"] = cell
                        if failed is None:
                            failed = (nb.stem, cell, error, output, exc)
                    else:
                        entry.update(status="ok", seconds=round(seconds, 2))
                        if nb.stem == REPORT_NOTEBOOK:
                            entry["html"] = render_html(output, run_dir / "report.html").name
                        result.timings_s[nb.stem] = seconds
                        done.add(nb.stem)
                    bar.update(1)
                    _write_record(run_dir, record, order)
    except KeyboardInterrupt:
        # What ran is kept; what was running when the interrupt came is marked so.
        for entry in record["notebooks"]:
            if entry["status"] == "running":
                entry["status"] = "interrupted"
        _write_record(run_dir, record, order)
        raise
    bar.close()
    result.timings_s = {name: result.timings_s[name] for name in order
                        if name in result.timings_s}  # fmt: skip
    record["wall_seconds"] = round(time.perf_counter() - t_start, 2)
    if failed is not None:
        _write_record(run_dir, record, order)
        name, cell, error, output, exc = failed
        raise NotebookFailed(name, cell, error, output) from exc
    record["total_seconds"] = round(
        sum(n["seconds"] or 0 for n in _merged(record, order) if n["status"] == "ok"), 2
    )
    _write_record(run_dir, record, order)
    return result


def _depths(needs: Mapping[str, tuple]) -> dict[str, int]:
    """The length of the longest chain of notebooks that wait on each one.

    Examples
    --------
    >>> _depths({"10": (), "30": (), "50": ("30",), "60": ("50",)})
    {'10': 0, '30': 2, '50': 1, '60': 0}
    """
    out = {}
    for name in reversed(list(needs)):  # a notebook needs only earlier ones
        waiting_on_it = [n for n, ns in needs.items() if name in ns]
        out[name] = max((out[n] + 1 for n in waiting_on_it), default=0)
    return {name: out[name] for name in needs}


class _InlineExecutor:
    """``submit`` runs the call at once in this thread and returns its finished future."""

    def submit(self, fn, *args, **kwargs):
        from concurrent.futures import Future

        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - handed to the caller through the future
            future.set_exception(exc)
        return future

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        return False


def _needs(names: list[str]) -> dict[str, tuple[str, ...]]:
    """Each notebook's needs among ``names`` (suite order): :data:`NEEDS`, else all before it.

    Examples
    --------
    >>> _needs(["10_first", "20_second", "30_third"])["30_third"]
    ('10_first', '20_second')
    >>> _needs([PATH_PLANNING, EMULATED_ACQUISITION, MODEL_TRAINING])[MODEL_TRAINING]
    ('30_emulated_acquisition',)
    """
    out = {}
    for k, name in enumerate(names):
        before = names[:k]
        if name in NEEDS and all(n in NEEDS for n in before):
            out[name] = tuple(n for n in before if n in NEEDS[name])
        else:
            out[name] = tuple(before)
    return out


@contextlib.contextmanager
def _environment(values: Mapping[str, str]):
    """Set environment variables for the block (the kernels it starts inherit them)."""
    before = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _check_overrides(overrides: Mapping, declared_by: Mapping[str, set]) -> None:
    """Refuse a parameter that no notebook of the run declares (a typo runs silently)."""
    import difflib

    every = set().union(*declared_by.values()) if declared_by else set()
    unknown = sorted(set(overrides) - every)
    if not unknown:
        return
    hints = []
    for name in unknown:
        close = difflib.get_close_matches(name, sorted(every), n=1)
        hints.append(f"{name!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
    raise ValueError(
        f"Invalid parameter {', '.join(hints)}: no notebook of this run "
        f"({', '.join(declared_by)}) declares it. Their parameters: {', '.join(sorted(every))}."
    )


def _declared_names(nb: Path) -> set[str]:
    import papermill as pm

    return set(pm.inspect_notebook(str(nb)))


def _execute(
    nb: Path, output: Path, params: dict, kernel_name: str, *, cwd: Path, progress: bool = False
) -> None:
    import papermill as pm

    pm.execute_notebook(
        str(nb),
        str(output),
        parameters=params,
        kernel_name=kernel_name,
        progress_bar={"desc": f"  {nb.stem}", "leave": False} if progress else False,
        cwd=str(cwd),
    )


def _execute_in_thread(*args, **kwargs) -> None:
    """:func:`_execute` in a worker thread, closing the event loop papermill ran it on.

    nbclient drives the kernel on an event loop that jupyter_core makes for
    each thread and leaves open (a ResourceWarning when the thread ends).
    """
    import asyncio

    from jupyter_core.utils import ensure_event_loop

    try:
        _execute(*args, **kwargs)
    finally:
        ensure_event_loop().close()  # this thread's loop (a new one if none was made)
        asyncio.set_event_loop(None)


def render_html(executed: str | os.PathLike, html_path: str | os.PathLike) -> Path:
    """Render an executed notebook to a standalone HTML page without its code cells.

    Markdown, tables and figures stay; input cells and prompts go. Written
    atomically.

    Parameters
    ----------
    executed : path-like
        An executed notebook (``.ipynb``).
    html_path : path-like
        The page to write.

    Returns
    -------
    Path
        ``html_path``.
    """
    import nbformat
    from nbconvert import HTMLExporter

    executed = Path(executed)
    if not executed.is_file():
        raise FileNotFoundError(f"executed notebook not found: {executed}")
    nb = nbformat.read(executed, as_version=4)
    exporter = HTMLExporter(
        exclude_input=True, exclude_input_prompt=True, exclude_output_prompt=True
    )
    body, _ = exporter.from_notebook_node(nb)
    return atomic_write_text(html_path, body)


def _describe_failure(exc: Exception, output: Path) -> tuple[int | None, str]:
    """The failing cell as the n-th code cell of the source notebook, and the error.

    Papermill inserts an ``injected-parameters`` cell, so the execution count
    in the executed copy is one more than the cell's place in the source.
    """
    from papermill.exceptions import PapermillExecutionError

    if not isinstance(exc, PapermillExecutionError):
        return None, f"{type(exc).__name__}: {exc}"
    first = next((ln for ln in (exc.source or "").splitlines() if ln.strip()), "")
    error = f"{exc.ename}: {exc.evalue} (cell starts: {first.strip()!r})"
    try:
        import nbformat

        n = 0
        for cell in nbformat.read(output, as_version=4).cells:
            if cell.cell_type != "code":
                continue
            if "injected-parameters" not in cell.metadata.get("tags", []):
                n += 1
            if any(o.get("output_type") == "error" for o in cell.get("outputs", [])):
                break
    except Exception:  # noqa: BLE001 - the executed copy may be unreadable
        n = exc.exec_count
    return n, error


def _read_record(run_dir: Path) -> dict:
    path = run_dir / "suite.json"
    try:
        return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    except json.JSONDecodeError:
        return {}


def _merged(record: dict, order: list[str]) -> list[dict]:
    """The entries of this call and the kept ones of earlier calls, in suite order."""
    new = {n["name"]: n for n in record["notebooks"]}
    return [new.get(name) or record["kept"][name] for name in order
            if name in new or name in record["kept"]]  # fmt: skip


def _write_record(run_dir: Path, record: dict, order: list[str]) -> None:
    out = {k: v for k, v in record.items() if k != "kept"}
    out["notebooks"] = _merged(record, order)
    atomic_write_text(run_dir / "suite.json", json.dumps(out, indent=2) + "\n")
