"""Command line: ``python -m cracklib suite --profile quick|paper``."""

from __future__ import annotations

import argparse
import sys


def _parse_value(text: str):
    import yaml

    return yaml.safe_load(text)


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
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    args = parser.parse_args(argv)

    from cracklib.suite import NotebookFailed, run_suite

    overrides = {}
    for item in args.parameter:
        name, sep, value = item.partition("=")
        if not sep or not name:
            parser.error(f"--parameter must look like NAME=VALUE, got {item!r}")
        overrides[name] = _parse_value(value)
    try:
        result = run_suite(
            args.profile,
            run_name=args.run_name,
            only=args.only,
            overrides=overrides,
            progress=not args.no_progress,
        )
    except NotebookFailed as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for name, seconds in result.timings_s.items():
        print(f"{name:<32s} {seconds:8.1f} s")
    print(f"{'total':<32s} {result.total_s:8.1f} s  -> {result.run_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
