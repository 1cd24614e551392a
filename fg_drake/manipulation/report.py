"""The paper's manipulation table from trial records: per task, grasping and manipulation successes out of N.

Grasping success is the "action" stage (the task-oriented grasp lifted and held); manipulation success is the
"manipulation" stage (the primitive run and the task's physical check passed). Failure modes are counted by the
stage that failed and its reason, with numbers blanked so that "nail driven only 3.1 mm" and "... 4.0 mm" count
as one mode.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from rich.console import Console
from rich.table import Table

from fg_drake.manipulation.config import TASKS
from fg_drake.trials.records import TrialRecord, failure_mode

SUMMARY_JSON, SUMMARY_PNG = "manipulation_summary.json", "manipulation_summary.png"


def manipulation_summary(records: list[TrialRecord]) -> dict:
    """Per task (the paper's order): trials, grasping and manipulation successes, rates and failure modes;
    plus the totals over all tasks."""
    tasks: dict[str, dict] = {}
    order = {name: k for k, name in enumerate(TASKS)}
    for record in sorted(records, key=lambda r: (order.get(r.setting, len(order)), r.setting, r.trial)):
        entry = tasks.setdefault(record.setting, {"title": TASKS[record.setting].title if record.setting in TASKS
                                                  else record.setting, "trials": 0, "grasping": 0,
                                                  "manipulation": 0, "failures": Counter()})
        entry["trials"] += 1
        entry["grasping"] += int(_passed(record, "action"))
        entry["manipulation"] += int(_passed(record, "action") and _passed(record, "manipulation"))
        mode = failure_mode(record)
        if mode:
            entry["failures"][mode] += 1
    total = {"trials": 0, "grasping": 0, "manipulation": 0, "failures": Counter()}
    for entry in tasks.values():
        for key in ("trials", "grasping", "manipulation"):
            total[key] += entry[key]
        total["failures"].update(entry["failures"])
    for entry in (*tasks.values(), total):
        n = entry["trials"]
        entry["grasping_rate"] = entry["grasping"] / n if n else 0.0
        entry["manipulation_rate"] = entry["manipulation"] / n if n else 0.0
        entry["failures"] = dict(entry["failures"].most_common())
    return {"tasks": tasks, "total": total}


def _passed(record: TrialRecord, stage: str) -> bool:
    return stage in record.stages and record.stages[stage].passed


def print_manipulation_table(records: list[TrialRecord], console: Console | None = None) -> dict:
    """Print the table (one row per task and a total row) and the failure modes; return the summary."""
    console = console or Console()
    summary = manipulation_summary(records)
    table = Table(title="Task-oriented manipulation")
    for column in ("Task", "Tool", "Grasping", "Manipulation"):
        table.add_column(column, justify="left" if column in ("Task", "Tool") else "right")
    tools = {r.setting: r.object_class for r in records}
    rows = [(e["title"], tools.get(task, ""), e) for task, e in summary["tasks"].items()]
    for title, tool, entry in (*rows, ("Total", "", summary["total"])):
        n = entry["trials"]
        table.add_row(title, tool, f"{entry['grasping']}/{n} ({100 * entry['grasping_rate']:.1f}%)",
                      f"{entry['manipulation']}/{n} ({100 * entry['manipulation_rate']:.1f}%)")
    console.print(table)
    for task, entry in summary["tasks"].items():
        if entry["failures"]:
            console.print(f"[bold]{task}[/bold] failures: " + "; ".join(f"{k} ×{v}" for k, v in entry["failures"].items()))
    return summary


def save_manipulation_summary(records: list[TrialRecord], out_dir: Path) -> tuple[Path, Path]:
    """Write the summary as JSON and as a bar chart (grasping and manipulation success rate per task)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = manipulation_summary(records)
    json_path, png_path = out_dir / SUMMARY_JSON, out_dir / SUMMARY_PNG
    json_path.write_text(json.dumps(summary, indent=2))
    titles = [e["title"] for e in summary["tasks"].values()]
    x = range(len(titles))
    figure, axes = plt.subplots(figsize=(max(6.0, 1.1 * len(titles)), 4.0))
    for offset, key, colour in ((-0.2, "grasping", "#4c72b0"), (0.2, "manipulation", "#dd8452")):
        rates = [100 * e[f"{key}_rate"] for e in summary["tasks"].values()]
        bars = axes.bar([i + offset for i in x], rates, width=0.4, label=key.capitalize(), color=colour)
        for bar, entry in zip(bars, summary["tasks"].values()):
            axes.annotate(f"{entry[key]}/{entry['trials']}", (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                          ha="center", va="bottom", fontsize=7)
    axes.set_xticks(list(x), titles, rotation=30, ha="right")
    axes.set_ylabel("success (%)")
    axes.set_ylim(0, 110)
    axes.legend(loc="upper right", fontsize=8)
    axes.set_title("Grasping and manipulation success per task")
    figure.tight_layout()
    figure.savefig(png_path, dpi=120)
    plt.close(figure)
    return json_path, png_path
