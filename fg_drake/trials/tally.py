"""Stage-by-stage tallies of trial records, in the form of the paper's tables (successes out of N per stage)."""

from __future__ import annotations

import sys
from collections import Counter

from rich.console import Console
from rich.markup import escape
from rich.table import Table
from scipy.stats import binomtest

from fg_drake.trials.records import ENDED_AFTER, STAGES, TrialRecord, failure_mode

FEASIBILITY_KEYS = ("feasible", "feasible_success", "not_found", "not_found_success")
CONFIDENCE = 0.95  # of the success rate's Wilson interval
LOG_WIDTH = 132  # characters: a table written to a log file keeps "setting/method" names and cells on one line


def success_interval(successes: int, trials: int) -> tuple[float, float]:
    """The success rate's ``CONFIDENCE`` Wilson score interval: at 100 trials a rate of 0.6 spans about 0.50 to
    0.69, so a difference of a few trials between two runs is within it (compare paired runs with
    ``fg-drake compare``, whose McNemar test uses the pairing)."""
    if trials < 1:
        return 0.0, 1.0
    interval = binomtest(successes, trials).proportion_ci(CONFIDENCE, method="wilson")
    return float(interval.low), float(interval.high)


def tally(records: list[TrialRecord]) -> dict:
    """Counts per setting: trials, passes per stage (a stage a trial never reached counts as not passed),
    successes with the success rate's Wilson interval, failure reasons by stage, how many successes ended early
    at a stage they were told to end after (``ended_after``), and (where the trials searched for one) in how
    many a task-compatible grasp exists by ground truth, with the successes among those and among the rest."""
    settings: dict[str, dict] = {}
    for record in records:
        entry = settings.setdefault(
            record.setting,
            {"trials": 0, "passed": Counter(), "success": 0, "failures": Counter(), "wall_seconds": 0.0,
             "feasibility": Counter(), "ended_after": Counter()},
        )
        entry["trials"] += 1
        entry["wall_seconds"] += record.wall_seconds
        for stage, outcome in record.stages.items():
            if outcome.passed:
                entry["passed"][stage] += 1
        entry["success"] += int(record.success)
        if record.success and ENDED_AFTER in record.details:
            entry["ended_after"][record.details[ENDED_AFTER]] += 1
        if "feasible" in record.details:
            found = "feasible" if record.details["feasible"] else "not_found"
            entry["feasibility"][found] += 1
            entry["feasibility"][f"{found}_success"] += int(record.success)
        mode = failure_mode(record)
        if mode:
            entry["failures"][mode] += 1
    summary = {}
    for setting, entry in settings.items():
        n = entry["trials"]
        stages_seen = [s for s in STAGES if any(s in r.stages for r in records if r.setting == setting)]
        summary[setting] = {
            "trials": n,
            "stages": {s: entry["passed"][s] for s in stages_seen},
            "success": entry["success"],
            "success_rate": entry["success"] / n if n else 0.0,
            "success_interval": [round(bound, 4) for bound in success_interval(entry["success"], n)],
            "mean_wall_seconds": entry["wall_seconds"] / n if n else 0.0,
            "failures": dict(entry["failures"].most_common()),
        }
        if entry["ended_after"]:
            summary[setting]["ended_after"] = dict(entry["ended_after"])
        if entry["feasibility"]:
            summary[setting]["feasibility"] = {k: entry["feasibility"][k] for k in FEASIBILITY_KEYS}
    return summary


def wide_console() -> Console:
    """A rich Console that, written to a file or pipe, is LOG_WIDTH wide instead of rich's 80."""
    return Console(width=None if sys.stdout.isatty() else LOG_WIDTH)


def print_tally(summary: dict, title: str, console: Console | None = None) -> None:
    """One row per setting, one column per stage: passes / trials (percent); the success column adds its Wilson
    interval."""
    console = console or wide_console()
    stages = [s for s in STAGES if any(s in entry["stages"] for entry in summary.values())]
    table = Table(title=title)
    table.add_column("setting", no_wrap=True)
    for stage in stages:
        table.add_column(stage.capitalize(), justify="right")
    table.add_column(f"Success ({100 * CONFIDENCE:.0f}% interval)", justify="right")
    for setting, entry in summary.items():
        n = entry["trials"]
        cells = [f"{entry['stages'].get(s, 0)}/{n} ({100 * entry['stages'].get(s, 0) / n:.0f}%)" for s in stages]
        low, high = entry["success_interval"]
        table.add_row(escape(setting), *cells,
                      f"{entry['success']}/{n} ({100 * entry['success_rate']:.0f}%, {100 * low:.0f}-{100 * high:.0f}%)")
    console.print(table)
    for setting, entry in summary.items():
        for stage, count in entry.get("ended_after", {}).items():
            console.print(f"[bold]{escape(setting)}[/bold]: {count} of the successes ended after {stage} "
                          "(tog.end_after), not after the action")
        if "feasibility" in entry:
            f = entry["feasibility"]
            console.print(f"[bold]{escape(setting)}[/bold]: a task-compatible grasp exists (ground truth) in "
                          f"{f['feasible']} of {f['feasible'] + f['not_found']} compatible trials; success among them "
                          f"{f['feasible_success']}/{f['feasible']}" + (f", among the rest {f['not_found_success']}"
                                                                       if f["not_found_success"] else ""))
        if entry["failures"]:
            console.print(f"[bold]{escape(setting)}[/bold] failures: " + "; ".join(f"{escape(k)} ×{v}" for k, v in entry["failures"].items()))
