"""Where a suite run's time went: seconds per notebook and each notebook's timing record.

Run ``python benchmarks/bench_suite.py [RUN_DIR]`` (default ``reports/latest``,
the last run of ``make report`` / ``make report-quick``), or
``python benchmarks/bench_suite.py --run PROFILE`` to run the suite in that
profile first (``reports/bench-<profile>/``; with empty caches under
``data/`` that is the cold time, otherwise the warm one). It prints the
profile, the machine's CPU count, the seconds of every notebook and its
share of the total, then the stage figures each notebook wrote to
``timings/<notebook>.json`` (``io.write_results(..., timings=)``). Never
asserts on time.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from cracklib.pipeline import io, paths


def _flat(d, prefix=""):
    """(key path, number) pairs of a nested timing record."""
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _flat(v, f"{prefix}{k}.")
        elif isinstance(v, int | float) and not isinstance(v, bool):
            yield f"{prefix}{k}", float(v)


def show(run_dir: Path) -> None:
    run = io.read_run(run_dir)
    suite = run["suite"]
    if not suite:
        print(f"{run_dir}: no suite.json (not a suite run)")
        return
    total = float(suite.get("total_seconds") or sum(n["seconds"] for n in suite["notebooks"]))
    print(
        f"run {suite.get('run')} ({paths.relative(run_dir)}), profile {suite.get('profile')}, "
        f"started {suite.get('started_utc')}, {os.cpu_count()} CPUs here"
    )
    print(f"  {'notebook':28s} {'status':7s} {'seconds':>9s} {'share':>6s}")
    for nb in suite["notebooks"]:
        share = nb["seconds"] / total if total else 0.0
        print(f"  {nb['name']:28s} {nb['status']:7s} {nb['seconds']:9.1f} {100 * share:5.1f}%")
    print(f"  {'total':28s} {'':7s} {total:9.1f}   ({total / 60:.1f} min)")
    for name, record in sorted(run["timings"].items()):
        figures = list(_flat(record))
        if figures:
            print(f"  {name}:")
            for key, value in figures:
                print(f"    {key:40s} {value:12.3f}")


def main(argv) -> int:
    if len(argv) > 2 and argv[1] == "--run":
        profile = argv[2]
        name = f"bench-{profile}"
        cmd = [sys.executable, "-m", "cracklib", "suite", "--profile", profile, "--run", name]
        print("$", " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
        run_dir = paths.REPORTS / name
    else:
        run_dir = Path(argv[1]) if len(argv) > 1 else paths.REPORTS / "latest"
    if not run_dir.exists():
        print(f"no run at {run_dir}: `make report-quick` (or this script with --run quick) first")
        return 0
    show(run_dir.resolve())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
