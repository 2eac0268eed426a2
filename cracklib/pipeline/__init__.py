"""The pipeline: the only layer that touches files.

Paths, results files and recordings (io), caches, data sets, experiments,
the online loop, the suite and batch runners, the report and the CLI.

Modules
-------
batch
    Batch runs: one notebook (or the whole suite) over a parameter grid.
cache
    Caches the pipeline wraps around pure functions: one key, atomic writes, clear errors.
cli
    Command line: ``python -m cracklib suite|batch|train-segmenter``.
datasets
    Emulated data sets and online explorations, run by the pipeline and cached.
evaluate
    Evaluation helpers of the pipeline: vision scores, splits, summaries.
experiments
    The offline experiments: three models x six sensor subsets, within and across setups.
intervals
    Intervals and three-way verdicts: a finding judged on how far its figure could move.
io
    File formats: results JSON and images.
online
    The online loop: camera -> detect -> analyse -> plan -> scan -> classify.
paths
    Every path of the project, computed from the package's own location.
report
    The report: the paper's findings, checked against a run's results files.
sensitivity
    Do the paper's findings hold over the emulator's plausible physics? The sensitivity sweep.
suite
    The notebook suite runner: every notebook, in order, through papermill.
training
    The learned segmenter's training data and weights on disk.
transfer
    The cross-setup test on real recordings as a transfer matrix.
"""

from __future__ import annotations

#: Submodules imported on first use (they import heavy libraries or run the
#: pipeline): ``from cracklib.pipeline import batch`` works as usual.
_LAZY = (
    "batch",
    "cache",
    "cli",
    "datasets",
    "evaluate",
    "experiments",
    "intervals",
    "io",
    "online",
    "paths",
    "report",
    "sensitivity",
    "suite",
    "training",
    "transfer",
)


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = list(_LAZY)
