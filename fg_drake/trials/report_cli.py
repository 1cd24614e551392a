"""`fg-drake report RUN_DIR`: failure modes by count and the worst cases of a finished (or partial) run."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("report", help="failure modes by count and the worst trials of a run")
    parser.add_argument("run_dir", type=Path, help="run folder holding trials.jsonl (written by `fg-drake run`)")
    parser.add_argument("--worst", type=int, default=10, help="how many worst cases to list")
    parser.set_defaults(func=_report)


def _report(args: argparse.Namespace) -> int:
    from fg_drake.trials.report import print_report

    print_report(args.run_dir, args.worst)
    return 0
