"""`fg-drake report RUN_DIR`: failure modes by count and the worst cases of a finished (or partial) run;
`fg-drake compare RUN_DIR...`: the stage tallies of several runs in one table; `fg-drake rejection RUN_DIR...`: what
other reject thresholds (of the score or the knowledge rule) would have done in those runs' trials."""

from __future__ import annotations

import argparse
from pathlib import Path

from fg_drake.trials.tog_config import REJECTIONS


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("report", help="failure modes by count and the worst trials of a run")
    parser.add_argument("run_dir", type=Path, help="run folder holding trials.jsonl (written by `fg-drake run`)")
    parser.add_argument("--worst", type=int, default=10, help="how many worst cases to list")
    parser.set_defaults(func=_report)
    compare = subparsers.add_parser("compare", help="one stage-tally table over several runs (methods side by side), "
                                    "and each later run paired with the first on the trials they share")
    compare.add_argument("run_dirs", type=Path, nargs="+", help="run folders (e.g. the same scenario run with "
                         "`fg-drake run --method M`)")
    compare.add_argument("--out", type=Path, help="folder for the combined summary.json and summary.png")
    compare.set_defaults(func=_compare)
    rejection = subparsers.add_parser("rejection", help="what other reject thresholds would have kept and rejected "
                                      "in TOG runs' trials")
    rejection.add_argument("run_dirs", type=Path, nargs="+", help="run folders of one checkpoint (e.g. held-out "
                           "class and commonsense rejection)")
    rejection.add_argument("--threshold", type=float, action="append", default=[],
                           help="a threshold to add to the table and mark (repeatable; e.g. the calibrated one)")
    rejection.add_argument("--rule", choices=REJECTIONS, default="score",
                           help="the rejection rule to sweep: score (best task score) or knowledge (affordance score)")
    rejection.add_argument("--out", type=Path, help="JSON file for the sweep")
    rejection.set_defaults(func=_rejection)


def _report(args: argparse.Namespace) -> int:
    from fg_drake.trials.report import print_report

    print_report(args.run_dir, args.worst)
    return 0


def _compare(args: argparse.Namespace) -> int:
    from fg_drake.trials.report import side_by_side

    side_by_side(args.run_dirs, args.out)
    return 0


def _rejection(args: argparse.Namespace) -> int:
    from fg_drake.trials.rejection import print_rejection_sweep

    print_rejection_sweep(args.run_dirs, args.threshold, args.out, rule=args.rule)
    return 0
