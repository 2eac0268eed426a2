"""Where a suite run's time went: minutes per notebook, empty caches and warm.

``python benchmarks/bench_suite.py [RUN_DIR]`` shows one run (default
``reports/latest``, the last run of ``make report`` / ``make report-quick``):
the seconds of every notebook, its share, the run's wall-clock time (notebooks
run side by side: the sum of their seconds is more than the wall-clock), then
the stage figures each notebook wrote to ``timings/<notebook>.json``.

``python benchmarks/bench_suite.py --run PROFILE [--jobs N]`` runs the suite
in that profile twice, first with empty caches (``data/raw`` and
``data/processed`` emptied first, as ``make clean`` does: regenerable data
only), then warm, and prints the minutes per notebook of both runs side by
side with the machine's CPU model and vector units. Never asserts on time.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from cracklib.pipeline import io, paths
from cracklib.pipeline.suite import machine


def _flat(d, prefix=""):
    """(key path, number) pairs of a nested timing record."""
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _flat(v, f"{prefix}{k}.")
        elif isinstance(v, int | float) and not isinstance(v, bool):
            yield f"{prefix}{k}", float(v)


def _seconds(suite: dict) -> dict[str, float]:
    return {n["name"]: float(n["seconds"]) for n in suite["notebooks"] if n.get("seconds")}


def show(run_dir: Path) -> None:
    run = io.read_run(run_dir)
    suite = run["suite"]
    if not suite:
        print(f"{run_dir}: no suite.json (not a suite run)")
        return
    seconds = _seconds(suite)
    total = float(suite.get("total_seconds") or sum(seconds.values()))
    print(
        f"run {suite.get('run')} ({paths.relative(run_dir)}), profile {suite.get('profile')}, "
        f"started {suite.get('started_utc')}, {suite.get('jobs', 1)} notebook(s) at once; "
        f"here: {machine()}"
    )
    print(f"  {'notebook':28s} {'status':7s} {'seconds':>9s} {'share':>6s}")
    for nb in suite["notebooks"]:
        s = float(nb["seconds"] or 0.0)
        share = s / total if total else 0.0
        print(f"  {nb['name']:28s} {nb['status']:7s} {s:9.1f} {100 * share:5.1f}%")
    print(f"  {'sum':28s} {'':7s} {total:9.1f}   ({total / 60:.1f} min)")
    if suite.get("wall_seconds"):
        wall = float(suite["wall_seconds"])
        print(f"  {'wall-clock':28s} {'':7s} {wall:9.1f}   ({wall / 60:.1f} min)")
    for name, record in sorted(run["timings"].items()):
        figures = list(_flat(record))
        if figures:
            print(f"  {name}:")
            for key, value in figures:
                print(f"    {key:40s} {value:12.3f}")


def _empty_caches() -> None:
    """What ``make clean`` removes of ``data/``: regenerable data, never the samples."""
    for folder in (paths.RAW, paths.PROCESSED):
        for entry in folder.iterdir() if folder.is_dir() else ():
            if entry.name == ".gitkeep":
                continue
            shutil.rmtree(entry) if entry.is_dir() else entry.unlink()


def _run(profile: str, name: str, jobs: str | None) -> Path:
    cmd = [sys.executable, "-m", "cracklib", "suite", "--profile", profile, "--run", name,
           "--no-progress"]  # fmt: skip
    if jobs is not None:
        cmd += ["--jobs", jobs]
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return paths.REPORTS / name


def empty_and_warm(profile: str, jobs: str | None) -> None:
    _empty_caches()
    runs = {"empty": _run(profile, f"bench-{profile}-empty", jobs)}
    runs["warm"] = _run(profile, f"bench-{profile}-warm", jobs)
    suites = {k: io.read_run(v)["suite"] for k, v in runs.items()}
    minutes = {k: {n: s / 60 for n, s in _seconds(v).items()} for k, v in suites.items()}
    print(f"profile {profile}, {suites['empty'].get('jobs', 1)} notebook(s) at once; {machine()}")
    print(f"  {'notebook':28s} {'empty (min)':>12s} {'warm (min)':>11s}")
    for name in minutes["empty"]:
        print(f"  {name:28s} {minutes['empty'][name]:12.2f} "
              f"{minutes['warm'].get(name, float('nan')):11.2f}")  # fmt: skip
    for label, key in (("sum", "total_seconds"), ("wall-clock", "wall_seconds")):
        e, w = (float(suites[k].get(key) or "nan") / 60 for k in ("empty", "warm"))
        print(f"  {label:28s} {e:12.2f} {w:11.2f}")
    for k, v in runs.items():
        print(f"  {k}: {paths.relative(v)}")


def main(argv) -> int:
    if len(argv) > 2 and argv[1] == "--run":
        jobs = argv[argv.index("--jobs") + 1] if "--jobs" in argv else None
        empty_and_warm(argv[2], jobs)
        return 0
    run_dir = Path(argv[1]) if len(argv) > 1 else paths.REPORTS / "latest"
    if not run_dir.exists():
        print(f"no run at {run_dir}: `make report-quick` (or this script with --run quick) first")
        return 0
    show(run_dir.resolve())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
