"""Command line: ``python -m cracklib suite|batch|compare|train-segmenter``.

``python -m cracklib suite --profile quick|paper`` runs every notebook;
``python -m cracklib batch grid.yaml [--workers N | --scheduler ADDRESS]``
runs one notebook (or the suite) over a parameter grid;
``python -m cracklib compare RUN RUN ...`` shows runs' findings side by side
(another base seed, another version) and names any verdict that flips;
``python -m cracklib train-segmenter --data SOURCE=FOLDER ... --out FILE``
trains the learned crack segmenter (``vision.analyse(method="learned")``).
"""

from __future__ import annotations

import argparse
import os
import sys


def _parse_value(text: str):
    import yaml

    return yaml.safe_load(text)


def _resolve_data_source(params: dict) -> None:
    """A relative ``data_source`` folder is relative to where the command runs.

    (The notebooks execute in ``notebooks/``, so it is made absolute here.)
    """
    from pathlib import Path

    value = params.get("data_source")
    if isinstance(value, str) and value != "emulator" and not Path(value).is_absolute():
        params["data_source"] = str(Path(value).resolve())


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m cracklib``; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m cracklib", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("suite", help="run every notebook in order into reports/<run>/")
    p.add_argument("--profile", choices=("quick", "paper"), default="paper")
    p.add_argument("--run", dest="run_name", default=None, help="run folder name")
    p.add_argument(
        "--only", nargs="+", default=None, metavar="NOTEBOOK", help="notebook names to run"
    )
    p.add_argument(
        "-p",
        "--parameter",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter in every notebook that declares it (YAML value)",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=_default_jobs(),
        metavar="N",
        help="notebooks run side by side where they do not need each other's products "
        "(default: 2, or 1 on a one-core machine; the results files are the same for any N)",
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    b = sub.add_parser("batch", help="run a notebook (or the suite) over a parameter grid")
    b.add_argument("grid", help="grid file (YAML; see cracklib.pipeline.batch)")
    b.add_argument("--workers", type=int, default=None, help="local processes (default: cores/2)")
    b.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="submit the points to this Dask distributed scheduler (tcp://host:8786)",
    )  # fmt: skip
    b.add_argument("--force", action="store_true", help="re-run points already done")
    b.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    c = sub.add_parser(
        "compare", help="findings of several runs side by side (Markdown); exit 1 on a flip"
    )
    c.add_argument(
        "runs", nargs="+", metavar="RUN",
        help="run folders (or names under reports/) with results/summary.json",
    )  # fmt: skip
    c.add_argument("--verdicts", action="store_true", help="the verdicts alone, no values")
    t = sub.add_parser(
        "train-segmenter",
        help="train the learned crack segmenter on image/mask folders (cracklib.vision.segmenter)",
    )
    t.add_argument(
        "--data", action="append", required=True, metavar="[SOURCE=]FOLDER",
        help="a folder with image/ and mask/ subfolders (repeat; SOURCE names the data set)",
    )  # fmt: skip
    t.add_argument("--out", required=True, help="weights file to write (.pt)")
    t.add_argument(
        "--steps", type=int, default=None, help="training steps (default: TrainConfig.steps)"
    )
    t.add_argument("--seed", type=int, default=0)
    t.add_argument(
        "--test-fraction", type=float, default=0.25,
        help="share of each source's photographs held out, never trained on (0: train on all)",
    )  # fmt: skip
    t.add_argument(
        "--fold", type=int, default=0,
        help="which block of each source's photographs is held out (0: the shipped split; "
        "0-3 of --test-fraction 0.25 hold out each photograph once)",
    )  # fmt: skip
    t.add_argument("--force", action="store_true", help="retrain even if OUT matches")
    t.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    args = parser.parse_args(argv)
    if args.command == "batch":
        return _batch(args)
    if args.command == "train-segmenter":
        return _train_segmenter(args)
    if args.command == "compare":
        return _compare(args.runs, measured=not args.verdicts)

    from cracklib.pipeline.suite import REPORT_NOTEBOOK, NotebookFailed, run_suite

    overrides = {}
    for item in args.parameter:
        name, sep, value = item.partition("=")
        if not sep or not name:
            parser.error(f"--parameter must look like NAME=VALUE, got {item!r}")
        overrides[name] = _parse_value(value)
    _resolve_data_source(overrides)
    try:
        result = run_suite(
            args.profile,
            run_name=args.run_name,
            only=args.only,
            overrides=overrides,
            progress=not args.no_progress,
            jobs=args.jobs,
        )
    except NotebookFailed as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except (FileNotFoundError, ValueError) as exc:  # a bad --only, -p or --run-name
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for name, seconds in result.timings_s.items():
        print(f"{name:<32s} {seconds:8.1f} s")
    print(f"{'total':<32s} {result.total_s:8.1f} s  -> {result.run_dir}")
    html = result.run_dir / "report.html"
    if REPORT_NOTEBOOK in result.timings_s and html.is_file():
        print(f"report: {html}")
    return 0


def _compare(runs, *, measured: bool = True) -> int:
    """Print the runs' findings side by side; 1 when a verdict flips, 2 on a bad run."""
    import json
    from pathlib import Path

    from cracklib.pipeline import paths, report

    found = {}
    for run in runs:
        folder = Path(run) if Path(run).is_dir() else paths.REPORTS / run
        summary = folder / "results" / "summary.json"
        if not summary.is_file():
            print(f"error: run {run!r}: no {summary} (run the suite's report first)",
                  file=sys.stderr)  # fmt: skip
            return 2
        data = json.loads(summary.read_text(encoding="utf-8"))
        label = f"{folder.name} (seed {data.get('seed', '?')})"
        found[label] = data["findings"]
    print(report.compare_runs(found, measured=measured))
    return 1 if report.verdict_flips(found) else 0


def _default_jobs() -> int:
    """Notebooks side by side by default: 2 (1 on a one-core machine)."""
    return 2 if (os.cpu_count() or 1) > 1 else 1


def _train_segmenter(args) -> int:
    from dataclasses import replace

    from cracklib.pipeline import training
    from cracklib.vision import segmenter

    folders = []
    for item in args.data:
        source, sep, folder = item.rpartition("=")
        folders.append((folder, source if sep else None))
    config = segmenter.TrainConfig(seed=args.seed)
    if args.steps is not None:
        config = replace(config, steps=args.steps)
    try:
        path, trained = training.train_from_folders(
            folders, args.out, config=config, test_fraction=args.test_fraction,
            force=args.force, progress=not args.no_progress, fold=args.fold,
        )  # fmt: skip
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(("trained" if trained else "up to date (same data and settings; --force retrains)"),
          "->", path)  # fmt: skip
    return 0


def _batch(args) -> int:
    from cracklib.pipeline.batch import run_batch

    try:
        result = run_batch(
            args.grid, workers=args.workers, scheduler=args.scheduler, force=args.force,
            progress=not args.no_progress,
        )  # fmt: skip
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    counts = {}
    for p in result.points:
        counts[p["status"]] = counts.get(p["status"], 0) + 1
        if p["status"] == "failed":
            print(f"failed: {p['id']}: {p['error']}", file=sys.stderr)
    print(", ".join(f"{n} {s}" for s, n in counts.items()), f"-> {result.folder / 'table.csv'}")
    return 1 if result.n_failed else 0


if __name__ == "__main__":
    sys.exit(main())
